//! The fluid's stable step against its true limit (issue 13, spec/fluid.md "Stable time step",
//! closure C80): on problems from smooth to strongly shocked, the largest factor r for which steps
//! Δt = r × `stable_dt()` (re-evaluated every step) stay bounded, found by bisection. The
//! measurement is `#[ignore]`d (it runs ~60 fluid runs):
//!   cargo test --release --test fluid_stability -- --ignored --nocapture
//! The suite keeps one problem on both sides of its measured limit.

use porous_fsi::fluid::{AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};
use porous_fsi::scene::Scene;

fn spec(name: &str) -> FluidSpec {
    let scene = Scene::load(std::path::Path::new(&format!("fixtures/scenes/{name}.toml"))).unwrap();
    scene.fluid.unwrap()
}

/// Runs `steps` steps of r × the stable step; true when the state stays valid and every nodal
/// speed stays below `v_bound` (an instability grows exponentially, far past any bound of the
/// flow's own speeds).
fn bounded(spec: &FluidSpec, r: f64, steps: usize, v_bound: f64) -> bool {
    bounded_from(Fluid::new(spec).unwrap(), r, steps, v_bound)
}

/// [`bounded`] from a given initial fluid.
fn bounded_from(mut f: Fluid, r: f64, steps: usize, v_bound: f64) -> bool {
    for _ in 0..steps {
        let dt = r * f.stable_dt().dt;
        if !(dt.is_finite() && dt > 0.0) {
            return false;
        }
        f.step(dt);
        if let Err(d) = f.check_state() {
            if VERBOSE {
                eprintln!("  r = {r:.4}: step {}: {d}", f.steps());
            }
            return false;
        }
        let vmax = (0..3).flat_map(|c| f.velocity(c).iter()).fold(0.0f64, |m, v| m.max(v.abs()));
        // (NaN velocities are caught by check_state above.)
        if vmax >= v_bound {
            if VERBOSE {
                eprintln!("  r = {r:.4}: step {}: max speed {vmax:e} m/s", f.steps());
            }
            return false;
        }
    }
    true
}

const VERBOSE: bool = false;

/// The cold, violently moving gas of tests/fluid_remap_positivity.rs (C80's counter-example to a
/// lighter quadratic q), with a fixed pseudo-random state: a closed 6 × 5 × 4 box, ρ ∈ [0.5, 2),
/// p = 10^[-10, -8) (sound speed ~1e-4), nodal speeds up to ±1 (Mach up to 1e4), Van Leer.
/// `seed` picks the state (a 64-bit LCG, Knuth's MMIX constants).
fn cold_violent_gas(seed: u64) -> Fluid {
    let n = [6, 5, 4];
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.2, 1.0, 0.8], nx: n[0], ny: n[1], nz: n[2] };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Wall);
    spec.advection = AdvectionScheme::VanLeer;
    let mut f = Fluid::new(&spec).unwrap();
    let mut x = seed;
    let mut uniform = move |lo: f64, hi: f64| {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    };
    let gas = f.gas();
    for el in 0..f.grid().num_elements() {
        let rho = uniform(0.5, 2.0);
        let p = 10f64.powf(uniform(-10.0, -8.0));
        f.set_element_state(el, rho, gas.energy(rho, p));
    }
    let nn = (n[0] + 1) * (n[1] + 1) * (n[2] + 1);
    let v: Vec<[f64; 3]> = (0..nn).map(|_| [uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)]).collect();
    let g = f.grid().clone();
    f.set_velocities_with(|x| {
        let ijk = [0, 1, 2].map(|d| ((x[d] - g.origin[d]) / g.h[d]).round() as usize);
        v[ijk[0] + (n[0] + 1) * (ijk[1] + (n[1] + 1) * ijk[2])]
    });
    f
}

/// Largest r in [0.5, 4] for which `ok(r)` (bisection to 0.5 %); 0 if 0.5 is not.
fn limit_of(ok: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.5, 4.0);
    if !ok(lo) {
        return 0.0;
    }
    if ok(hi) {
        return hi;
    }
    while hi - lo > 0.005 * lo {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest r in [0.5, 4] with `bounded` (bisection to 0.5 %).
fn limit(spec: &FluidSpec, steps: usize, v_bound: f64) -> f64 {
    limit_of(|r| bounded(spec, r, steps, v_bound))
}

/// The problems: (scene, steps, speed bound [m/s]). Bounds: 10× the largest speed of the exact
/// flow (acoustic: the wave's p'/(ρc) = 0.025 m/s; Sod: u* = 0.93; Toro 123: 2; Toro 3: u* = 19.6; Noh: 1; bench box:
/// the hot block's sound speed 1.18).
const PROBLEMS: [(&str, usize, f64); 6] = [
    ("acoustic_wave", 1000, 0.25),
    ("sod_x", 600, 9.3),
    ("toro_123", 600, 20.0),
    ("strong_shock", 600, 196.0),
    ("noh", 600, 10.0),
    ("bench_box", 80, 11.8),
];

#[test]
#[ignore]
fn measure_true_limits() {
    let only = std::env::var("ONLY").unwrap_or_default();
    for (name, steps, vb) in PROBLEMS {
        if !only.is_empty() && !only.split(',').any(|o| o == name) {
            continue;
        }
        let s = spec(name);
        let r = limit(&s, steps, vb);
        println!("{name}: largest bounded r = {r:.3} (steps {steps})");
    }
    if only.is_empty() || only.split(',').any(|o| o == "cold_violent_gas") {
        // Eight states (the positivity test's proptest draws eight); the smallest limit counts.
        // Bound: 10× the initial largest speed 1 m/s.
        let rs: Vec<f64> =
            (1..=8).map(|seed| limit_of(|r| bounded_from(cold_violent_gas(seed), r, 60, 10.0))).collect();
        let min = rs.iter().copied().fold(f64::INFINITY, f64::min);
        println!("cold_violent_gas: largest bounded r = {min:.3} (60 steps; seeds 1-8: {rs:.3?})");
    }
}

/// Both sides of the measured limit (C80, C81, β = 0.75: r = 1.03 on the acoustic wave, 1.785 on
/// Sod, 1.840 on Toro 3, 1.443 on the cold gas's state 2): the estimate itself (r = 1, the run's
/// safety 1) stays bounded, and steps above the limit (r 6–7 % past it, well past the
/// bisection's 0.5 %) do not. The cold gas at r = 1 in all eight states: the problem where a
/// lighter quadratic q failed (C80).
#[test]
fn bounded_at_the_estimate_unbounded_past_the_measured_limit() {
    for (name, steps, vb, above) in
        [("acoustic_wave", 1000, 0.25, 1.1), ("sod_x", 600, 9.3, 1.9), ("strong_shock", 600, 196.0, 1.96)]
    {
        let s = spec(name);
        assert!(bounded(&s, 1.0, steps, vb), "{name}: unbounded at the estimate");
        assert!(!bounded(&s, above, steps, vb), "{name}: still bounded at {above} × the estimate");
    }
    for seed in 1..=8 {
        assert!(bounded_from(cold_violent_gas(seed), 1.0, 60, 10.0), "cold gas {seed}: unbounded at the estimate");
    }
    assert!(!bounded_from(cold_violent_gas(2), 1.54, 60, 10.0), "cold gas 2: still bounded at 1.54 × the estimate");
}
