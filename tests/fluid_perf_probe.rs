//! Not a verification: a timing probe (ignored by default) that reports the *minimum* time per
//! element-step of each kernel over many steps, which is robust to other load on a shared
//! machine, and the share of each kernel in a step. Run with
//! `cargo test --release --test fluid_perf_probe -- --ignored --nocapture`.
//! The criterion benchmarks (`cargo bench --bench fluid`) are the reference measurement.

use porous_fsi::fluid::{AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};
use std::f64::consts::PI;
use std::time::Instant;

fn smooth_box(n: usize, scheme: AdvectionScheme) -> Fluid {
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0; 3], nx: n, ny: n, nz: n };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    spec.advection = scheme;
    let mut f = Fluid::new(&spec).unwrap();
    let gas = f.gas();
    let k = 2.0 * PI;
    f.set_elements_with(|x| {
        let r = 1.0 + 0.1 * (k * x[0]).sin() * (k * x[1]).cos();
        (r, gas.energy(r, 1.0 + 0.05 * (k * x[2]).sin()))
    });
    f.set_velocities_with(|x| [0.2 * (k * x[1]).sin(), 0.2 * (k * x[2]).sin(), 0.2 * (k * x[0]).sin()]);
    f
}

#[test]
#[ignore]
fn kernel_timings() {
    for (n, reps) in [(32usize, 200), (96, 12)] {
        for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
            let mut f = smooth_box(n, scheme);
            let ne = (n * n * n) as f64;
            let mut best = [f64::INFINITY; 5];
            for _ in 0..reps {
                let dt = 0.5 * f.stable_dt().dt;
                let t0 = Instant::now();
                f.lagrange_forces(dt, None);
                let t1 = Instant::now();
                f.lagrange_velocities(dt, None);
                f.lagrange_volumes(dt, None);
                let t2 = Instant::now();
                f.advect();
                let t3 = Instant::now();
                let s = f.stable_dt();
                let t4 = Instant::now();
                std::hint::black_box(s);
                let d = [t1 - t0, t2 - t1, t3 - t2, t3 - t0, t4 - t3].map(|x| x.as_secs_f64());
                for i in 0..5 {
                    best[i] = best[i].min(d[i]);
                }
            }
            let rate = |t: f64| ne / t / 1e6;
            println!(
                "{n}^3 {scheme:?}: min per step: forces {:.2} ms, velocities+volumes {:.2} ms, advection {:.2} ms, whole step {:.2} ms ({:.2} M element-steps/s; Lagrangian phase {:.2} M/s, advection {:.2} M/s), stable_dt {:.2} ms",
                1e3 * best[0],
                1e3 * best[1],
                1e3 * best[2],
                1e3 * best[3],
                rate(best[3]),
                rate(best[0] + best[1]),
                rate(best[2]),
                1e3 * best[4]
            );
        }
    }
}
