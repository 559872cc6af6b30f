//! Free stream through inflow (Eq 6) and outflow (Eq 7) faces: a uniform flow entering at x_min
//! with its own state and leaving at x_max against its own pressure is an exact solution of
//! Eq 2–4, so it must stay uniform (to 1e-10) in a 3D box, with slip walls on the sides.
//! Also checks that ambient (reservoir) elements keep their state.

use porous_fsi::fluid::eos::AIR_PRESSURE;
use porous_fsi::fluid::{
    eos, AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, InflowSpec, OutflowSpec,
    RegionSpec, StateSpec,
};

fn channel(scheme: AdvectionScheme, u: [f64; 3]) -> FluidSpec {
    let grid = GridSpec { origin: [0.0; 3], lengths: [2.0, 1.0, 0.5], nx: 16, ny: 8, nz: 4 };
    let (rho, p) = (eos::AIR_DENSITY, AIR_PRESSURE);
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(rho, p, u));
    let mut b = BoundariesSpec::all(BoundarySpec::Wall);
    b.x_min = BoundarySpec::Inflow(InflowSpec { velocity: u, rho: Some(rho), p: Some(p), ramp_time: None });
    b.x_max = BoundarySpec::Outflow(OutflowSpec { pressure: p });
    if u[1] != 0.0 {
        b.y_min = BoundarySpec::Periodic;
        b.y_max = BoundarySpec::Periodic;
    }
    spec.boundaries = b;
    spec.advection = scheme;
    spec
}

fn max_deviation(f: &Fluid, rho: f64, p: f64, u: [f64; 3]) -> f64 {
    let mut worst: f64 = 0.0;
    for r in f.element_fields() {
        worst = worst
            .max((r[3] - rho).abs() / rho)
            .max((r[4] - p).abs() / p)
            .max((r[6] - u[0]).abs() / 345.0)
            .max((r[7] - u[1]).abs() / 345.0)
            .max((r[8] - u[2]).abs() / 345.0);
    }
    worst
}

#[test]
fn free_stream_stays_uniform() {
    for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
        // Along x (walls on the sides), and oblique with periodic y.
        for u in [[40.0, 0.0, 0.0], [40.0, 15.0, 0.0]] {
            let spec = channel(scheme, u);
            let mut f = Fluid::new(&spec).unwrap();
            for _ in 0..200 {
                let dt = 0.5 * f.stable_dt().dt;
                f.step(dt);
            }
            f.check_state().unwrap();
            let dev = max_deviation(&f, eos::AIR_DENSITY, AIR_PRESSURE, u);
            println!("free stream {scheme:?} u = {u:?}: max relative deviation after 200 steps {dev:.2e}");
            // Exact solution of the discrete equations: round-off only (1e-10 is the gate).
            assert!(dev < 1e-10, "free stream deviates by {dev:e}");
        }
    }
}

#[test]
fn ambient_elements_hold_their_state() {
    let mut spec = channel(AdvectionScheme::VanLeer, [0.0; 3]);
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Wall);
    let p_res = 2.0 * AIR_PRESSURE;
    spec.ambient.push(RegionSpec {
        min: [f64::NEG_INFINITY; 3],
        max: [0.25, f64::INFINITY, f64::INFINITY],
        rho: 2.0 * eos::AIR_DENSITY,
        p: Some(p_res),
        e: None,
        velocity: [0.0; 3],
    });
    let mut f = Fluid::new(&spec).unwrap();
    let m0 = f.totals().mass;
    for _ in 0..100 {
        let dt = 0.5 * f.stable_dt().dt;
        f.step(dt);
    }
    f.check_state().unwrap();
    for r in f.element_fields() {
        if r[0] < 0.25 {
            assert_eq!(r[4], p_res, "ambient element pressure changed");
        }
    }
    // The reservoir pushes gas into the box: mass grows.
    let m1 = f.totals().mass;
    println!("ambient reservoir: mass {m0:.6} -> {m1:.6} kg");
    assert!(m1 > m0);
}

#[test]
fn ramped_inflow_follows_g_of_t() {
    // Eq 6 with g(t) = min(t / 0.01 s, 1) · (40, 0, 0) m/s into gas at rest.
    let mut spec = channel(AdvectionScheme::VanLeer, [0.0; 3]);
    let g = InflowSpec { velocity: [40.0, 0.0, 0.0], rho: None, p: None, ramp_time: Some(0.01) };
    spec.boundaries.x_min = BoundarySpec::Inflow(g.clone());
    let mut f = Fluid::new(&spec).unwrap();
    assert_eq!(f.node_velocity(0), [0.0; 3]);
    for _ in 0..30 {
        let dt = 0.5 * f.stable_dt().dt;
        f.step(dt);
        let want = g.velocity_at(f.time());
        for node in 0..f.grid().num_nodes() {
            if f.node_position(node)[0] == 0.0 {
                assert!((f.node_velocity(node)[0] - want[0]).abs() < 1e-12);
            }
        }
    }
    f.check_state().unwrap();
    println!(
        "ramped inflow: t = {:.3e} s, g = {:.3} m/s, mass in {:.4e} kg",
        f.time(),
        g.velocity_at(f.time())[0],
        f.totals().mass - 1.29
    );
    assert!(f.totals().mass > 1.29);
}
