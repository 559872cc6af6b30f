//! Sod shock tube (Toro 2009, §4.3.3 test 1 data; Sod 1978): Eq 8–12 against the exact Riemann
//! solution at t = 0.2.
//!
//! ```text
//!  wall |  ρ=1, u=0, p=1   |  ρ=0.125, u=0, p=0.1  | wall      γ = 1.4, x ∈ [0, 1]
//!       0                 0.5                      1           n cells × 1 × 1 (periodic across)
//! ```
//! Checks: L1(ρ) decreases under refinement (both schemes); shock, contact and rarefaction within
//! 2 cells of exact at 200 cells; the tube along x, y and z gives the same profile to round-off.

mod fluid_common;

use fluid_common::{crossing, orders, profile, run_to, tube_spec};
use porous_fsi::fluid::exact::{Primitive, RiemannSolution};
use porous_fsi::fluid::{AdvectionScheme, BoundarySpec, Fluid, RegionSpec};

const T_END: f64 = 0.2;
const CFL: f64 = 0.5;

fn sod(n: usize, axis: usize, scheme: AdvectionScheme) -> Fluid {
    let mut spec = tube_spec(n, axis, 1.0, BoundarySpec::Wall, scheme);
    let mut max = [f64::INFINITY; 3];
    max[axis] = 0.5;
    spec.initial = porous_fsi::fluid::StateSpec::new(0.125, 0.1, [0.0; 3]);
    spec.regions.push(RegionSpec {
        min: [f64::NEG_INFINITY; 3],
        max,
        rho: 1.0,
        p: Some(1.0),
        e: None,
        velocity: [0.0; 3],
    });
    let mut f = Fluid::new(&spec).unwrap();
    run_to(&mut f, T_END, CFL);
    f
}

fn exact() -> RiemannSolution {
    RiemannSolution::solve(Primitive { rho: 1.0, u: 0.0, p: 1.0 }, Primitive { rho: 0.125, u: 0.0, p: 0.1 }, 1.4)
        .unwrap()
}

fn l1_density(f: &Fluid, axis: usize) -> f64 {
    let ex = exact();
    let prof = profile(f, axis);
    let h = 1.0 / prof.len() as f64;
    prof.iter().map(|&(x, r, _, _)| (r - ex.sample((x - 0.5) / T_END).rho).abs() * h).sum()
}

/// Where the exact density crosses `level` between similarity speeds `lo` and `hi` (bisection).
fn exact_crossing(ex: &RiemannSolution, level: f64, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    let fa = ex.sample(a).rho - level;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (ex.sample(m).rho - level) * fa > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 + 0.5 * (a + b) * T_END
}

#[test]
fn sod_l1_error_decreases_under_refinement() {
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        let errs: Vec<f64> = [50, 100, 200, 400].iter().map(|&n| l1_density(&sod(n, 0, scheme), 0)).collect();
        let ord = orders(&errs);
        println!("Sod {scheme:?}: L1(rho) = {errs:?}, observed orders {ord:.2?}");
        // Every refinement must reduce the error; shocks limit the order to about 1 at best.
        for w in errs.windows(2) {
            assert!(w[1] < w[0], "L1 error did not decrease: {errs:?}");
        }
        // 200 cells: a working scheme is well under 1e-2 (first order about 6e-3 by experience).
        assert!(errs[2] < 1.2e-2, "L1 at 200 cells too large: {}", errs[2]);
    }
}

#[test]
fn sod_wave_positions_within_two_cells() {
    let ex = exact();
    let n = 200;
    let h = 1.0 / n as f64;
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        let f = sod(n, 0, scheme);
        let prof = profile(&f, 0);
        let xs: Vec<f64> = prof.iter().map(|p| p.0).collect();
        let rho: Vec<f64> = prof.iter().map(|p| p.1).collect();
        let (lh, lt) = ex.left_wave();
        let (rs, _) = ex.right_wave();
        // Level between two plateaus (or the middle of the fan): exact and numerical crossings.
        let shock_level = 0.5 * (ex.rho_star_right + 0.125);
        let contact_level = 0.5 * (ex.rho_star_left + ex.rho_star_right);
        let fan_level = 0.5 * (1.0 + ex.rho_star_left);
        let shock_exact = 0.5 + rs * T_END;
        let contact_exact = 0.5 + ex.u_star * T_END;
        let fan_exact = exact_crossing(&ex, fan_level, lh, lt);
        let shock = crossing(&xs, &rho, shock_level, true).unwrap();
        // The contact: scan leftwards from just behind the shock.
        let contact = {
            let cut = xs.iter().position(|&x| x > shock - 4.0 * h).unwrap();
            crossing(&xs[..cut], &rho[..cut], contact_level, true).unwrap()
        };
        let fan = crossing(&xs, &rho, fan_level, false).unwrap();
        let cells = |a: f64, b: f64| (a - b).abs() / h;
        println!(
            "Sod {scheme:?} n=200: shock {shock:.4} (exact {shock_exact:.4}, {:.2} cells), contact {contact:.4} (exact {contact_exact:.4}, {:.2} cells), rarefaction {fan:.4} (exact {fan_exact:.4}, {:.2} cells)",
            cells(shock, shock_exact),
            cells(contact, contact_exact),
            cells(fan, fan_exact)
        );
        // The issue's criterion: every wave within 2 cells of its exact position.
        assert!(cells(shock, shock_exact) < 2.0);
        assert!(cells(contact, contact_exact) < 2.0);
        assert!(cells(fan, fan_exact) < 2.0);
    }
}

#[test]
fn sod_same_along_x_y_z() {
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        let px = profile(&sod(200, 0, scheme), 0);
        for axis in [1, 2] {
            let pa = profile(&sod(200, axis, scheme), axis);
            let mut worst: f64 = 0.0;
            for (a, b) in px.iter().zip(&pa) {
                worst = worst.max((a.1 - b.1).abs()).max((a.2 - b.2).abs()).max((a.3 - b.3).abs());
                assert!((a.0 - b.0).abs() < 1e-14);
            }
            println!("Sod {scheme:?}: max |x-run − axis-{axis} run| = {worst:.2e}");
            // Same arithmetic up to the order of sums over nodes: round-off only.
            assert!(worst < 1e-12, "axis {axis} differs by {worst}");
        }
    }
}
