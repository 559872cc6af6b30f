//! Criterion benchmarks of the fluid kernels (issue 3): the Lagrangian phase (forces, velocity
//! update, volumes/energy), the advection phase (donor and Van Leer) and a whole step, on 32³ and
//! 96³ periodic boxes with a smooth 3D flow. Throughput is in elements per second, i.e.
//! element-steps per second (peers: LULESH ≈ 2.1 M/s, CloverLeaf3D ≈ 3.9 M/s on one thread).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use porous_fsi::fluid::{AdvectionScheme, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};
use std::f64::consts::PI;
use std::hint::black_box;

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

fn bench_fluid(c: &mut Criterion) {
    for n in [32usize, 96] {
        let mut group = c.benchmark_group(format!("fluid_{n}^3"));
        group.throughput(Throughput::Elements((n * n * n) as u64));
        if n > 32 {
            group.sample_size(10);
        }
        {
            let mut f = smooth_box(n, AdvectionScheme::VanLeer);
            let dt = 0.5 * f.stable_dt().dt;
            group.bench_function("lagrangian_phase", |b| {
                b.iter(|| {
                    f.lagrange_forces(dt, None);
                    f.lagrange_velocities(dt, None);
                    f.lagrange_volumes(dt, None);
                    black_box(&f);
                })
            });
        }
        for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
            let mut f = smooth_box(n, scheme);
            let dt = 0.5 * f.stable_dt().dt;
            f.lagrange_forces(dt, None);
            f.lagrange_velocities(dt, None);
            f.lagrange_volumes(dt, None);
            group.bench_function(BenchmarkId::new("advection_phase", format!("{scheme:?}")), |b| {
                b.iter(|| {
                    f.advect();
                    black_box(&f);
                })
            });
        }
        for scheme in [AdvectionScheme::Donor, AdvectionScheme::VanLeer] {
            let mut f = smooth_box(n, scheme);
            let dt = 0.5 * f.stable_dt().dt;
            group.bench_function(BenchmarkId::new("whole_step", format!("{scheme:?}")), |b| {
                b.iter(|| {
                    f.step(dt);
                    black_box(&f);
                })
            });
        }
        {
            let f = smooth_box(n, AdvectionScheme::VanLeer);
            // `stable_dt_now`: `stable_dt` would return the value `Fluid::new` kept.
            group.bench_function("stable_dt", |b| b.iter(|| black_box(f.stable_dt_now())));
        }
        group.finish();
    }
}

criterion_group!(benches, bench_fluid);
criterion_main!(benches);
