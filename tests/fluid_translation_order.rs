//! Exact translation (Eq 12 with Eq 8–11 trivially satisfied): a density profile in uniform
//! pressure and velocity on a periodic grid is carried unchanged by the Euler equations, so after
//! one period the exact solution is the initial one. Observed L1 orders over 4 grids:
//! smooth sine ≈ 1 (donor cell) and ≥ 1.6 (Van Leer); square wave ≈ 1/2 (donor) and ≈ 2/3
//! (Van Leer), the known orders of first- and second-order schemes at a discontinuity
//! (LeVeque 2002, §8.7). A 2D diagonal translation checks the alternating directional sweeps.

mod fluid_common;

use fluid_common::{orders, run_to, sci, tube_spec};
use porous_fsi::fluid::{AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};
use std::f64::consts::PI;

const U: f64 = 1.0;
const P: f64 = 1.0;
const CFL: f64 = 0.5;

fn wave(x: f64, square: bool) -> f64 {
    let s = (2.0 * PI * x).sin();
    if square {
        1.0 + 0.5 * s.signum()
    } else {
        1.0 + 0.5 * s
    }
}

/// L1 density error after one period (t = 1) on n cells.
fn translate_1d(n: usize, scheme: AdvectionScheme, square: bool) -> f64 {
    let spec = tube_spec(n, 0, 1.0, BoundarySpec::Periodic, scheme);
    let mut f = Fluid::new(&spec).unwrap();
    let gas = f.gas();
    f.set_elements_with(|x| {
        let r = wave(x[0], square);
        (r, gas.energy(r, P))
    });
    f.set_velocities_with(|_| [U, 0.0, 0.0]);
    run_to(&mut f, 1.0, CFL);
    let h = 1.0 / n as f64;
    f.element_fields().map(|r| (r[3] - wave(r[0], square)).abs() * h).sum()
}

fn orders_of(scheme: AdvectionScheme, square: bool) -> (Vec<f64>, Vec<f64>) {
    let errs: Vec<f64> = [32, 64, 128, 256].iter().map(|&n| translate_1d(n, scheme, square)).collect();
    let ord = orders(&errs);
    println!(
        "translation {scheme:?} {}: L1 = {}, orders = {ord:.3?}",
        if square { "square" } else { "sine" },
        sci(&errs)
    );
    (errs, ord)
}

#[test]
fn smooth_translation_donor_is_first_order() {
    let (_, ord) = orders_of(AdvectionScheme::Donor, false);
    // Formal order 1; the last two refinements must be in the asymptotic range ±0.15.
    for o in &ord[1..] {
        assert!((0.85..1.15).contains(o), "donor orders {ord:?}");
    }
}

#[test]
fn smooth_translation_van_leer_is_second_order() {
    let (_, ord) = orders_of(AdvectionScheme::VanLeer, false);
    // The gate: >= 1.6 (limiter clipping at the two extrema costs a little of 2).
    for o in &ord[1..] {
        assert!(*o >= 1.6, "Van Leer orders {ord:?}");
    }
}

#[test]
fn square_wave_gives_the_known_lower_orders() {
    let (_, od) = orders_of(AdvectionScheme::Donor, true);
    let (_, ov) = orders_of(AdvectionScheme::VanLeer, true);
    let md = od[1..].iter().sum::<f64>() / 2.0;
    let mv = ov[1..].iter().sum::<f64>() / 2.0;
    // Known values 1/2 and 2/3 (m/(m+1) for a scheme of order m); ±0.12 for the pre-asymptotic
    // grids and the limiter.
    assert!((0.38..0.62).contains(&md), "donor square-wave order {md}");
    assert!((0.55..0.80).contains(&mv), "Van Leer square-wave order {mv}");
}

/// 2D: ρ = 1 + ½ sin(2π(x + y)) carried by v = (1, 1) over one period on n × n cells.
fn translate_2d(n: usize) -> f64 {
    let h = 1.0 / n as f64;
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0, 1.0, h], nx: n, ny: n, nz: 1 };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, P, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    spec.advection = AdvectionScheme::VanLeer;
    let mut f = Fluid::new(&spec).unwrap();
    let gas = f.gas();
    let w = |x: [f64; 3]| 1.0 + 0.5 * (2.0 * PI * (x[0] + x[1])).sin();
    f.set_elements_with(|x| (w(x), gas.energy(w(x), P)));
    f.set_velocities_with(|_| [U, U, 0.0]);
    run_to(&mut f, 1.0, CFL);
    f.element_fields().map(|r| (r[3] - w([r[0], r[1], 0.0])).abs() * h * h).sum()
}

#[test]
fn diagonal_translation_van_leer_is_second_order() {
    let errs: Vec<f64> = [16, 32, 64].iter().map(|&n| translate_2d(n)).collect();
    let ord = orders(&errs);
    println!("2D diagonal translation VanLeer: L1 = {}, orders = {ord:.3?}", sci(&errs));
    // Alternating x/y sweeps keep the split scheme second order.
    assert!(ord[1] >= 1.6, "2D orders {ord:?}");
}
