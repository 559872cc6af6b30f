//! Acoustic wave (linearised Eq 2–4 through Eq 8–12): a right-running sound wave of small
//! amplitude in a periodic tube travels at c = √(γp/ρ). The phase of its first Fourier mode gives
//! the numerical speed, which must be within 0.5 % of c at 32 and 64 cells per wavelength.

mod fluid_common;

use fluid_common::{run_to, tube_spec};
use porous_fsi::fluid::{AdvectionScheme, BoundarySpec, Fluid};
use std::f64::consts::PI;

const GAMMA: f64 = 1.4;
const RHO0: f64 = 1.0;
const C: f64 = 1.0;
const AMP: f64 = 1e-4;

/// Numerical sound speed measured over `t_end` on `n` cells (one wavelength).
fn wave_speed(n: usize, scheme: AdvectionScheme, t_end: f64) -> f64 {
    let k = 2.0 * PI;
    let p0 = RHO0 * C * C / GAMMA;
    let spec = tube_spec(n, 0, 1.0, BoundarySpec::Periodic, scheme);
    let mut f = Fluid::new(&spec).unwrap();
    let gas = f.gas();
    f.set_elements_with(|x| {
        let s = (k * x[0]).sin();
        let rho = RHO0 * (1.0 + AMP * s);
        let p = p0 + C * C * RHO0 * AMP * s;
        (rho, gas.energy(rho, p))
    });
    f.set_velocities_with(|x| [C * AMP * (k * x[0]).sin(), 0.0, 0.0]);
    run_to(&mut f, t_end, 0.5);
    // δρ ∝ sin(k(x − ct)) = sin kx cos kct − cos kx sin kct.
    let (mut a, mut b) = (0.0, 0.0);
    for r in f.element_fields() {
        a += (r[3] - RHO0) * (k * r[0]).sin();
        b += (r[3] - RHO0) * (k * r[0]).cos();
    }
    let phase = (-b).atan2(a).rem_euclid(2.0 * PI);
    phase / (k * t_end)
}

#[test]
fn sound_speed_within_half_percent() {
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        for n in [32, 64] {
            // t = 0.8: the phase k c t = 1.6π stays below 2π, no unwrapping needed.
            let c = wave_speed(n, scheme, 0.8);
            let err = (c - C).abs() / C;
            println!("acoustic {scheme:?}, {n} cells/wavelength: c = {c:.6} (error {:.3} %)", 100.0 * err);
            // The gate: 0.5 % at >= 32 cells per wavelength.
            assert!(err < 5e-3, "sound speed off by {:.3} %", 100.0 * err);
        }
    }
}

/// Numerical speed of a plane wave along the diagonal of an n × n periodic square,
/// k = 2π(1, 1), over t_end.
fn oblique_speed(n: usize, t_end: f64) -> f64 {
    use porous_fsi::fluid::{BoundariesSpec, FluidSpec, GridSpec, StateSpec};
    let h = 1.0 / n as f64;
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0, 1.0, h], nx: n, ny: n, nz: 1 };
    let p0 = RHO0 * C * C / GAMMA;
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(RHO0, p0, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    let mut f = Fluid::new(&spec).unwrap();
    let gas = f.gas();
    let k = 2.0 * PI;
    let arg = |x: [f64; 3]| k * (x[0] + x[1]);
    f.set_elements_with(|x| {
        let s = arg(x).sin();
        let rho = RHO0 * (1.0 + AMP * s);
        (rho, gas.energy(rho, p0 + C * C * RHO0 * AMP * s))
    });
    let u = C * AMP / 2f64.sqrt();
    f.set_velocities_with(|x| [u * arg(x).sin(), u * arg(x).sin(), 0.0]);
    run_to(&mut f, t_end, 0.5);
    let (mut a, mut b) = (0.0, 0.0);
    for r in f.element_fields() {
        let x = [r[0], r[1], 0.0];
        a += (r[3] - RHO0) * arg(x).sin();
        b += (r[3] - RHO0) * arg(x).cos();
    }
    let phase = (-b).atan2(a).rem_euclid(2.0 * PI);
    phase / (k * 2f64.sqrt() * t_end)
}

#[test]
fn oblique_wave_speed() {
    for n in [32, 64] {
        let c = oblique_speed(n, 0.5);
        let err = (c - C).abs() / C;
        // 45°: wavelength 1/√2, i.e. n/√2 cells along the wave but n per wavelength in x and y.
        println!("acoustic oblique 45°, n = {n}: c = {c:.6} (error {:.3} %)", 100.0 * err);
        // One-point quadrature averages the gradient across the element (a cos(θ/2) factor per
        // transverse axis), so the diagonal wave is slower than the axis-aligned one: the 0.5 %
        // gate holds from 64 cells per unit; 32 is allowed 1 %.
        assert!(err < if n >= 64 { 5e-3 } else { 1e-2 }, "oblique sound speed off by {:.3} %", 100.0 * err);
    }
}
