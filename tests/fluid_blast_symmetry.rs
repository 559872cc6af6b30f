//! A 2D blast in a closed square (Eq 8–12 in two dimensions, with walls, artificial viscosity and
//! hourglass control): the initial state is symmetric under x → 1 − x and y → 1 − y, and every
//! operator is reflection-symmetric (upwinding, limiter, staggered momentum remap), so the result
//! must be mirror-symmetric to round-off; a sign or staggering error breaks it. The x ↔ y
//! (diagonal) symmetry is only approximate because the sweeps are directional: its size is
//! printed and bounded. Mass stays conserved (walls) and the state positive.

use porous_fsi::fluid::{AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};

#[test]
fn blast_is_mirror_symmetric() {
    let n = 48;
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        let h = 1.0 / n as f64;
        let grid = GridSpec { origin: [0.0; 3], lengths: [1.0, 1.0, h], nx: n, ny: n, nz: 1 };
        let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 0.1, [0.0; 3]));
        spec.boundaries = BoundariesSpec::all(BoundarySpec::Wall);
        spec.boundaries.z_min = BoundarySpec::Periodic;
        spec.boundaries.z_max = BoundarySpec::Periodic;
        spec.advection = scheme;
        let mut f = Fluid::new(&spec).unwrap();
        let gas = f.gas();
        f.set_elements_with(|x| {
            let r2 = (x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2);
            let p = if r2 < 0.1 * 0.1 { 10.0 } else { 0.1 };
            (1.0, gas.energy(1.0, p))
        });
        let m0 = f.totals().mass;
        for _ in 0..150 {
            let dt = 0.5 * f.stable_dt().dt;
            f.step(dt);
        }
        f.check_state().unwrap();
        let rho = f.density();
        let at = |i: usize, j: usize| rho[i + n * j];
        let (mut mirror, mut diag, mut scale): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for j in 0..n {
            for i in 0..n {
                mirror = mirror.max((at(i, j) - at(n - 1 - i, j)).abs()).max((at(i, j) - at(i, n - 1 - j)).abs());
                diag = diag.max((at(i, j) - at(j, i)).abs());
                scale = scale.max(at(i, j));
            }
        }
        let imax = (0..n * n).max_by(|&a, &b| rho[a].total_cmp(&rho[b])).unwrap();
        println!("max rho at element ({}, {})", imax % n, imax / n);
        let dm = (f.totals().mass - m0).abs() / m0;
        println!(
            "2D blast {scheme:?} t = {:.4}: mirror asymmetry {:.1e}, diagonal asymmetry {:.2e} (max rho {scale:.3}), mass drift {dm:.1e}",
            f.time(),
            mirror / scale,
            diag / scale
        );
        // Mirror: round-off only (sums over nodes in different orders).
        assert!(mirror / scale < 1e-10);
        // Diagonal: splitting error only; a few per cent of the peak at this resolution.
        assert!(diag / scale < 0.1);
        assert!(dm < 1e-12);
    }
}
