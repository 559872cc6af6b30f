//! The porous force of Eq 19 over many structure nodes: the inner loop of the coupling.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use nalgebra::{Unit, Vector3};
use porous_fsi::porous::{Ergun, PorousLayer};
use std::hint::black_box;

fn nodal_forces(c: &mut Criterion) {
    let layer = PorousLayer::new(Ergun::new(1599174.0, 480514.0).unwrap(), 1.016e-4).unwrap();
    let n = 10_000;
    // Deterministic spread of velocities and normals.
    let v: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new((i % 7) as f64 - 3.0, (i % 11) as f64 * 0.5, 2.7)).collect();
    let normals: Vec<Unit<Vector3<f64>>> =
        (0..n).map(|i| Unit::new_normalize(Vector3::new(0.1 * (i % 5) as f64, 0.2, 1.0))).collect();
    let mut group = c.benchmark_group("ergun");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("force_on_fluid_10k_nodes", |b| {
        b.iter_batched_ref(
            || vec![Vector3::zeros(); n],
            |out| {
                for i in 0..n {
                    out[i] = layer.force_on_fluid(&v[i], &normals[i], 0.01);
                }
                black_box(&out[..]);
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(benches, nodal_forces);
criterion_main!(benches);
