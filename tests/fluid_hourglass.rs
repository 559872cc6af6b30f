//! Hourglass control of the one-point hexahedron (Eq 8 with Flanagan–Belytschko viscous
//! hourglass forces): the global checkerboard velocity v_x ∝ (−1)^{I+J+K} is a zero-energy mode
//! of one-point quadrature (its element velocity gradient vanishes), so without control it
//! persists untouched; with control its kinetic energy decays, and the hourglass work goes to
//! internal energy (total energy conserved to round-off, the mode sweeping no volume).

use porous_fsi::fluid::{BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};

fn checkerboard(c_hg: f64) -> (f64, f64, f64, f64) {
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0; 3], nx: 8, ny: 8, nz: 8 };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    spec.hourglass = c_hg;
    let mut f = Fluid::new(&spec).unwrap();
    f.set_velocities_with(|x| {
        let s: i64 = x.iter().map(|c| (c * 8.0).round() as i64).sum();
        [if s % 2 == 0 { 0.01 } else { -0.01 }, 0.0, 0.0]
    });
    let t0 = f.totals();
    for _ in 0..200 {
        let dt = 0.5 * f.stable_dt().dt;
        f.step(dt);
    }
    let t1 = f.totals();
    (t0.energy_kinetic, t1.energy_kinetic, t0.energy_total(), t1.energy_total())
}

#[test]
fn hourglass_mode_is_free_without_control_and_damped_with_it() {
    let (k0, k1, _, _) = checkerboard(0.0);
    println!("no control: kinetic energy {k0:.4e} -> {k1:.4e}");
    // Zero-energy mode: nothing acts on it (no gradient, no swept volume): unchanged.
    assert!((k1 - k0).abs() < 1e-12 * k0);
    let (k0, k1, e0, e1) = checkerboard(0.1);
    println!("Q_hg = 0.1: kinetic energy {k0:.4e} -> {k1:.4e}, total energy change {:.2e}", (e1 - e0) / e0);
    assert!(k1 < 0.5 * k0, "hourglass mode not damped");
    // Hourglass work returned to internal energy.
    assert!(((e1 - e0) / e0).abs() < 1e-12);
}
