//! Manufactured solution of the full Euler equations (Eq 2–4 with w = 0, μ = 0) with sources:
//! with ξ = x − t, ρ = 1 + 0.2 sin 2πξ, u = 1 + C/ρ (C = 0.1, so ρ_t + (ρu)_x = 0 holds exactly and
//! no mass source is needed), p = 1 + 0.2 cos 2πξ. Then
//!   f = ρ(u_t + u u_x) + p_x = −C² ρ'/ρ² + p'                       (momentum source, Eq 3/8)
//!   s = ρ(e_t + u e_x) + p u_x = C e' − p C ρ'/ρ²,  e = p/((γ−1)ρ)    (internal energy, Eq 4/9)
//! Artificial viscosity off (its linear term is first order by design). Observed L1 orders of ρ,
//! u and e at t = 0.5 over 4 grids: donor cell is formally first order (upwind remap), Van Leer
//! formally second order (MUSCL remap, predictor–corrector Lagrangian phase, time-centred fluxes,
//! alternating sweeps); the test gates each at its formal order minus a margin.

mod fluid_common;

use fluid_common::{orders, sci, tube_spec};
use porous_fsi::fluid::{AdvectionScheme, BoundarySpec, Fluid, Source};
use std::f64::consts::PI;

const C: f64 = 0.1;
const GAMMA: f64 = 1.4;
const K: f64 = 2.0 * PI;

fn rho(xi: f64) -> (f64, f64) {
    (1.0 + 0.2 * (K * xi).sin(), 0.2 * K * (K * xi).cos())
}
fn pres(xi: f64) -> (f64, f64) {
    (1.0 + 0.2 * (K * xi).cos(), -0.2 * K * (K * xi).sin())
}
fn exact(x: f64, t: f64) -> (f64, f64, f64) {
    let xi = x - t;
    let (r, _) = rho(xi);
    let (p, _) = pres(xi);
    (r, 1.0 + C / r, p / ((GAMMA - 1.0) * r))
}

struct Mms;

impl Source for Mms {
    fn momentum(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        let xi = x[0] - t;
        let (r, dr) = rho(xi);
        let (_, dp) = pres(xi);
        [-C * C * dr / (r * r) + dp, 0.0, 0.0]
    }
    fn energy(&self, x: [f64; 3], t: f64) -> f64 {
        let xi = x[0] - t;
        let (r, dr) = rho(xi);
        let (p, dp) = pres(xi);
        let de = (dp * r - p * dr) / ((GAMMA - 1.0) * r * r);
        C * de - p * C * dr / (r * r)
    }
}

/// L1 errors (ρ, u, e) at t_end on n cells.
fn run(n: usize, scheme: AdvectionScheme) -> [f64; 3] {
    let t_end = 0.5;
    let mut spec = tube_spec(n, 0, 1.0, BoundarySpec::Periodic, scheme);
    spec.artificial_viscosity.linear = 0.0;
    spec.artificial_viscosity.quadratic = 0.0;
    let mut f = Fluid::new(&spec).unwrap();
    f.set_elements_with(|x| {
        let (r, _, e) = exact(x[0], 0.0);
        (r, e)
    });
    f.set_velocities_with(|x| [exact(x[0], 0.0).1, 0.0, 0.0]);
    while f.time() < t_end * (1.0 - 1e-14) {
        let dt = (0.4 * f.stable_dt().dt).min(t_end - f.time());
        f.step_with_sources(dt, &Mms);
    }
    f.check_state().unwrap();
    let h = 1.0 / n as f64;
    let (mut er, mut ee) = (0.0, 0.0);
    for (el, r) in f.element_fields().enumerate() {
        let (r0, _, e0) = exact(r[0], t_end);
        er += (f.density()[el] - r0).abs() * h;
        ee += (f.energy()[el] - e0).abs() * h;
    }
    let mut eu = 0.0;
    for node in 0..f.grid().num_nodes() {
        let x = f.node_position(node);
        eu += (f.node_velocity(node)[0] - exact(x[0], t_end).1).abs() * h;
    }
    [er, eu, ee]
}

fn check(scheme: AdvectionScheme, gate: f64) {
    let res: Vec<[f64; 3]> = [32, 64, 128, 256].iter().map(|&n| run(n, scheme)).collect();
    for (q, name) in ["rho", "u", "e"].iter().enumerate() {
        let errs: Vec<f64> = res.iter().map(|r| r[q]).collect();
        let ord = orders(&errs);
        println!("MMS {scheme:?} {name}: L1 = {}, orders = {ord:.3?}", sci(&errs));
        let last = ord[ord.len() - 1];
        assert!(last >= gate, "{name}: observed order {last:.3} below {gate}");
    }
}

#[test]
fn mms_donor_cell_first_order() {
    // Formal order 1; 0.85 leaves room for the pre-asymptotic approach from above or below.
    check(AdvectionScheme::Donor, 0.85);
}

#[test]
fn mms_van_leer_second_order() {
    // Formal order 2; the limiter clips at the extrema of the smooth profiles, hence 1.6.
    check(AdvectionScheme::VanLeer, 1.6);
}

/// 2D manufactured solution: with ξ = x − a t, η = y − b t, ρ = 1 + 0.2 sin 2πξ sin 2πη,
/// v = (a + C/ρ, b + C/ρ) (so that ρ_t + div(ρv) = 0 exactly), p = 1 + 0.2 cos 2πξ cos 2πη. Then
///   f_i = −C² (ρ_x + ρ_y)/ρ² + ∂_i p,   s = C (e_x + e_y) − p C (ρ_x + ρ_y)/ρ².
/// It exercises what 1D cannot: transverse averaging in the one-point gradient, the 2D dual-cell
/// fluxes of the momentum remap and the alternating sweeps.
struct Mms2d;
const A2: f64 = 1.0;
const B2: f64 = 0.5;

fn state2d(x: [f64; 3], t: f64) -> (f64, [f64; 2], f64, [f64; 2]) {
    let (xi, eta) = (K * (x[0] - A2 * t), K * (x[1] - B2 * t));
    let r = 1.0 + 0.2 * xi.sin() * eta.sin();
    let dr = [0.2 * K * xi.cos() * eta.sin(), 0.2 * K * xi.sin() * eta.cos()];
    let p = 1.0 + 0.2 * xi.cos() * eta.cos();
    let dp = [-0.2 * K * xi.sin() * eta.cos(), -0.2 * K * xi.cos() * eta.sin()];
    (r, dr, p, dp)
}

impl Source for Mms2d {
    fn momentum(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        let (r, dr, _, dp) = state2d(x, t);
        let adv = -C * C * (dr[0] + dr[1]) / (r * r);
        [adv + dp[0], adv + dp[1], 0.0]
    }
    fn energy(&self, x: [f64; 3], t: f64) -> f64 {
        let (r, dr, p, dp) = state2d(x, t);
        let de = [0, 1].map(|i| (dp[i] * r - p * dr[i]) / ((GAMMA - 1.0) * r * r));
        C * (de[0] + de[1]) - p * C * (dr[0] + dr[1]) / (r * r)
    }
}

fn run2d(n: usize) -> [f64; 3] {
    use porous_fsi::fluid::{BoundariesSpec, FluidSpec, GridSpec, StateSpec};
    let t_end = 0.25;
    let h = 1.0 / n as f64;
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0, 1.0, h], nx: n, ny: n, nz: 1 };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    spec.artificial_viscosity.linear = 0.0;
    spec.artificial_viscosity.quadratic = 0.0;
    let mut f = Fluid::new(&spec).unwrap();
    f.set_elements_with(|x| {
        let (r, _, p, _) = state2d(x, 0.0);
        (r, p / ((GAMMA - 1.0) * r))
    });
    f.set_velocities_with(|x| {
        let r = state2d(x, 0.0).0;
        [A2 + C / r, B2 + C / r, 0.0]
    });
    while f.time() < t_end * (1.0 - 1e-14) {
        let dt = (0.4 * f.stable_dt().dt).min(t_end - f.time());
        f.step_with_sources(dt, &Mms2d);
    }
    f.check_state().unwrap();
    let (mut er, mut eu, mut ee) = (0.0, 0.0, 0.0);
    for (el, r) in f.element_fields().enumerate() {
        let (r0, _, p0, _) = state2d([r[0], r[1], 0.0], t_end);
        er += (f.density()[el] - r0).abs() * h * h;
        ee += (f.energy()[el] - p0 / ((GAMMA - 1.0) * r0)).abs() * h * h;
    }
    for node in 0..f.grid().num_nodes() {
        let x = f.node_position(node);
        let r0 = state2d(x, t_end).0;
        eu += (f.node_velocity(node)[0] - (A2 + C / r0)).abs() * h * h;
    }
    [er, eu, ee]
}

#[test]
fn mms_2d_van_leer_second_order() {
    let res: Vec<[f64; 3]> = [16, 32, 64, 128].iter().map(|&n| run2d(n)).collect();
    for (q, name) in ["rho", "u", "e"].iter().enumerate() {
        let errs: Vec<f64> = res.iter().map(|r| r[q]).collect();
        let ord = orders(&errs);
        println!("MMS 2D VanLeer {name}: L1 = {}, orders = {ord:.3?}", sci(&errs));
        // Formal order 2; limiter clipping at the extrema of a 2D field costs more than in 1D.
        assert!(ord[ord.len() - 1] >= 1.6, "{name}: 2D order {:.3}", ord[ord.len() - 1]);
    }
}
