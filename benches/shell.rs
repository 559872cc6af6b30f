//! The Belytschko–Lin–Tsay shell: internal force computation and a whole explicit step of a
//! 64 × 64 plate (4096 elements), reported per element.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;
use porous_fsi::shell::{Material, Mesh, Shell};
use std::hint::black_box;

fn plate() -> Shell {
    let mat = Material { young: 0.4309e9, poisson: 0.3, density: 533.77, no_compression: false };
    let mut s = Shell::new(Mesh::rectangle(1.0, 1.0, 64, 64), mat, 1.016e-4, 2, 0.05);
    for (i, v) in s.v.iter_mut().enumerate() {
        *v = Vector3::new(0.0, 0.0, 1e-3 * ((i % 13) as f64 - 6.0));
    }
    s.pressure = 100.0;
    s
}

fn shell(c: &mut Criterion) {
    let mut group = c.benchmark_group("shell");
    let mut s = plate();
    let dt = 0.5 * s.stable_dt();
    for _ in 0..10 {
        s.step(dt);
    }
    group.throughput(Throughput::Elements(s.mesh.quads.len() as u64));
    group.bench_function("internal_forces_64x64", |b| b.iter(|| black_box(s.internal_forces().0[0])));
    group.bench_function("step_64x64", |b| b.iter(|| s.step(black_box(dt))));
    group.finish();
}

criterion_group!(benches, shell);
criterion_main!(benches);
