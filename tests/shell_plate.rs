//! Free vibration of a simply supported square plate (Eq 14–17): the fundamental frequency of the
//! BLT mesh against ω₁₁ = π² (2/a²) √(D / (ρ h)), and conservation of the total energy over 10⁴
//! undamped steps.
//!
//! ```text
//!  +-----------+   a = 1 m, h = 0.01 m, E = 200 GPa, ν = 0.3, ρ = 7800 kg/m³
//!  |  w = sin  |   edges: w = 0 (and in-plane held), rotations free
//!  |  πx sin πy|   start: at rest in shape, velocity V sin(πx) sin(πy)
//!  +-----------+
//! ```

use nalgebra::Vector3;
use porous_fsi::shell::{Material, Mesh, Shell};
use std::f64::consts::PI;

const A: f64 = 1.0;
const H: f64 = 0.01;

fn plate(n: usize) -> Shell {
    let mat = Material { young: 2.0e11, poisson: 0.3, density: 7800.0, no_compression: false };
    let mut s = Shell::new(Mesh::rectangle(A, A, n, n), mat, H, 3, 0.05);
    for i in s.mesh.select(|x| x.x < 1e-12 || x.y < 1e-12 || (x.x - A).abs() < 1e-12 || (x.y - A).abs() < 1e-12) {
        s.fixity[i] = [true, true, true, false, false, false];
    }
    // The first mode's velocity field, with the fibre rotation rates of the same shape
    // (θ̂y = −∂w/∂x, θ̂x = ∂w/∂y), so the plate starts in the mode.
    let v = 1e-3;
    for i in 0..s.x.len() {
        let (x, y) = (s.x[i].x, s.x[i].y);
        s.v[i] = Vector3::new(0.0, 0.0, v * (PI * x).sin() * (PI * y).sin());
        s.w[i] = Vector3::new(v * PI * (PI * x).sin() * (PI * y).cos(), -v * PI * (PI * x).cos() * (PI * y).sin(), 0.0);
    }
    s
}

fn exact_omega() -> f64 {
    let d = 2.0e11 * H.powi(3) / (12.0 * (1.0 - 0.09));
    PI * PI * 2.0 / (A * A) * (d / (7800.0 * H)).sqrt()
}

/// The period from the upward zero crossings of the centre deflection (linear interpolation).
fn measured_omega(n: usize) -> (f64, f64) {
    let mut s = plate(n);
    let centre = s.mesh.select(|x| (x.x - 0.5).abs() < 1e-12 && (x.y - 0.5).abs() < 1e-12)[0];
    let dt = 0.9 * s.stable_dt();
    let (mut crossings, mut prev, mut t_prev) = (Vec::new(), 0.0, 0.0);
    while crossings.len() < 4 {
        s.step(dt);
        let w = s.x[centre].z;
        if prev < 0.0 && w >= 0.0 {
            crossings.push(t_prev + dt * (-prev) / (w - prev));
        }
        (prev, t_prev) = (w, s.time);
    }
    let period = (crossings[3] - crossings[0]) / 3.0;
    (2.0 * PI / period, s.energy.hourglass / s.energy.internal.max(1e-300))
}

#[test]
fn simply_supported_plate_fundamental_frequency() {
    let exact = exact_omega();
    eprintln!("SS plate, exact omega_11 = {exact:.4} rad/s\n  mesh    omega [rad/s]   error    hourglass/internal");
    let mut errs = Vec::new();
    for n in [8, 16, 24] {
        let (w, hg) = measured_omega(n);
        let err = w / exact - 1.0;
        eprintln!("  {n:>2}x{n:<2}   {w:.4}       {:+.3} %   {hg:.2e}", 100.0 * err);
        assert!(hg < 0.1);
        errs.push(err.abs());
    }
    // The issue's band.
    assert!(errs[2] < 0.03, "{errs:?}");
}

/// Undamped free vibration: kinetic + internal + hourglass energy stays within 0.1 % of its initial
/// value over 10⁴ steps (central differences conserve a shadow energy; the drift is O(Δt²)).
#[test]
fn free_vibration_conserves_energy() {
    let mut s = plate(8);
    let dt = 0.9 * s.stable_dt();
    s.step(dt);
    s.step(dt);
    let e0 = s.energy_n.balance();
    let mut worst = 0.0_f64;
    for _ in 0..10_000 {
        s.step(dt);
        worst = worst.max((s.energy_n.balance() / e0 - 1.0).abs());
    }
    eprintln!("largest energy drift over 1e4 steps: {:.3e} of the total", worst);
    assert!(worst < 1e-3, "{worst}");
}
