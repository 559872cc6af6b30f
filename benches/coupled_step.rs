//! One coupled step of the model (issue 12): a 32 × 32 × 64 fluid with a 200 × 200-element
//! (40 401-node) porous plate, the couplings' pairs located once per step and shared by the
//! automatic Δt, the forces and the history. Reported: the whole step (which includes the one
//! location, at its end), the location alone, and the automatic Δt on the located pairs.
//!
//! `cargo bench --bench coupled_step`

use criterion::{criterion_group, criterion_main, Criterion};
use porous_fsi::run::Model;
use porous_fsi::scene::Scene;
use std::hint::black_box;
use std::path::Path;

const SCENE: &str = r#"
[run]
end_time = 1.0

[[shells]]
name = "plate"
mesh = { kind = "rectangle", lx = 1.0, ly = 1.0, nx = 200, ny = 200 }
offset = [0.1, 0.1, 1.2]
thickness = 1.016e-4
material = { young_modulus = 0.4309e9, poisson_ratio = 0.3, density = 533.77 }

[fluid]
grid = { lengths = [1.2, 1.2, 2.4], nx = 32, ny = 32, nz = 64 }
initial = { rho = 1.29, p = 109673.04, velocity = [0.0, 0.0, 1.0] }

[[couplings]]
name = "plate_flow"
shell = "plate"
porous = { thickness = 1.016e-4, a = 1599174.0, b = 480514.0 }
"#;

fn coupled(c: &mut Criterion) {
    let scene = Scene::parse(SCENE, Path::new("coupled_step.toml")).unwrap();
    let mut model: Model = scene.take_model().unwrap();
    assert_eq!(model.shells[0].shell.x.len(), 40_401);
    let dt = 0.5 * model.auto_dt(1.0);
    let mut group = c.benchmark_group("coupled_step");
    group.sample_size(10);
    let mut k = 0;
    group.bench_function("step_32x32x64_fluid_40401_node_shell", |b| {
        b.iter(|| {
            model.step(black_box(dt), k as f64 * dt, k).unwrap();
            k += 1;
        })
    });
    group.bench_function("locate_pairs_40401_nodes", |b| b.iter(|| model.locate()));
    group.bench_function("auto_dt_on_located_pairs", |b| b.iter(|| black_box(model.auto_dt(0.9))));
    group.finish();
}

criterion_group!(benches, coupled);
criterion_main!(benches);
