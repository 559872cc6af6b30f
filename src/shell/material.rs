//! Shell materials: plane-stress linear elasticity, and a fabric that carries no compression.

use crate::error::{check, FieldError};

/// Elastic constants of a shell material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E [Pa].
    pub young: f64,
    /// Poisson's ratio ν [-].
    pub poisson: f64,
    /// Density ρ [kg m⁻³].
    pub density: f64,
    /// Fabric: membrane stresses are projected onto tension after each update (a wrinkled fabric
    /// carries no compression). Transverse shear and hourglass resistance are kept.
    pub no_compression: bool,
}

impl Material {
    pub fn validate(&self, path: &str, errs: &mut Vec<FieldError>) {
        check::positive(errs, &format!("{path}.young_modulus"), self.young);
        check::open_interval(errs, &format!("{path}.poisson_ratio"), self.poisson, -1.0, 0.5);
        check::positive(errs, &format!("{path}.density"), self.density);
    }

    /// Shear modulus G = E / (2(1 + ν)).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// Plane-stress modulus E / (1 − ν²).
    pub fn plane_modulus(&self) -> f64 {
        self.young / (1.0 - self.poisson * self.poisson)
    }

    /// Plate wave speed c = √(E / (ρ(1 − ν²))) [m/s], which sets the shell's stable step.
    pub fn wave_speed(&self) -> f64 {
        (self.plane_modulus() / self.density).sqrt()
    }

    /// Hypoelastic plane-stress update of one through-thickness point, in the co-rotational frame
    /// (Eq 15's σ : d with ΔR = I): `s = [σxx, σyy, σxy, σyz, σxz]`, `d = [dx, dy, 2dxy, 2dyz, 2dxz]`.
    /// Transverse shear carries the shear correction factor 5/6.
    pub fn update(&self, s: &mut [f64; 5], d: &[f64; 5], dt: f64) {
        let (c, nu, g) = (self.plane_modulus(), self.poisson, self.shear_modulus());
        s[0] += dt * c * (d[0] + nu * d[1]);
        s[1] += dt * c * (d[1] + nu * d[0]);
        s[2] += dt * g * d[2];
        s[3] += dt * SHEAR_FACTOR * g * d[3];
        s[4] += dt * SHEAR_FACTOR * g * d[4];
        if self.no_compression {
            tension_only(s);
        }
    }
}

/// Shear correction factor of Reissner–Mindlin plates.
pub const SHEAR_FACTOR: f64 = 5.0 / 6.0;

/// Projects the in-plane stress onto its non-negative principal part: a compressive principal
/// stress is set to zero (tension field), the principal directions kept.
fn tension_only(s: &mut [f64; 5]) {
    let (a, b, c) = (s[0], s[1], s[2]);
    let mean = 0.5 * (a + b);
    let r = (0.25 * (a - b).powi(2) + c * c).sqrt();
    let (s1, s2) = (mean + r, mean - r);
    if s2 >= 0.0 {
        return;
    }
    if s1 <= 0.0 {
        (s[0], s[1], s[2]) = (0.0, 0.0, 0.0);
        return;
    }
    // Keep s1 along its principal direction n1: σ = s1 n1 n1ᵀ, with n1 n1ᵀ = (σ − s2 I)/(s1 − s2).
    let k = s1 / (s1 - s2);
    (s[0], s[1], s[2]) = (k * (a - s2), k * (b - s2), k * c);
}
