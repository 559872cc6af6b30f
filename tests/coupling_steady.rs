//! The coupling after the step's own forces (spec/coupling.md, closures C60–C62): the clamped
//! porous plate in the 1D channel at the paper's speeds with both drags, the free plate's decay
//! with the implicit drag against the closed form (its order and its error beyond the explicit
//! limit), the impermeable wall's leak and the velocity on its plane, a fabric 100× lighter and
//! 100× heavier than the paper's against air, and nodal normals and areas on curved meshes.
//!
//! ```text
//!   channel 0.05 x 0.05 x 2 m, 40 cells along z       plate 0.05 x 0.05 m at z = 1 m, normal +z
//!   inflow |----------------------|=|----------------------| outflow (p = 109673.04 Pa)
//! ```

use nalgebra::Vector3;
use porous_fsi::coupling::{geometry, Medium};
use porous_fsi::porous::{Ergun, PorousLayer};
use porous_fsi::run::{self, Model};
use porous_fsi::scene::{DragUpdate, Scene, SheetSpec};
use porous_fsi::shell::{Material, Mesh, Shell};
use std::path::Path;

const E: f64 = 1.016e-4;
const A: f64 = 1599174.0;
const B: f64 = 480514.0;

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// `text.replace(from, to)`, failing when `from` is not there.
fn swap(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the scene no longer contains {from:?}");
    text.replace(from, to)
}

fn parse(text: &str) -> Scene {
    Scene::parse(text, Path::new("test.toml")).unwrap()
}

/// Steps a scene to its end time with its own step control (fixed `run.dt` or `safety` × the
/// automatic step), calling `each` after every step; stops at the first error.
fn step_through(scene: &Scene, mut each: impl FnMut(&Model, f64)) -> (Model, Option<porous_fsi::error::Error>) {
    let mut m = Model::build(scene).unwrap();
    let (mut t, mut k) = (0.0, 0);
    while t < scene.run.end_time * (1.0 - 1e-12) {
        let dt = scene.run.dt.unwrap_or_else(|| m.auto_dt(scene.run.safety)).min(scene.run.end_time - t);
        if let Err(e) = m.step(dt, t, k) {
            return (m, Some(e));
        }
        t += dt;
        k += 1;
        each(&m, dt);
    }
    (m, None)
}

fn channel(v: f64, update: &str) -> String {
    let t = swap(&read("fixtures/scenes/porous_channel.toml"), "2.7]", &format!("{v:?}]"));
    swap(&t, "sides = \"one\"", &format!("sides = \"one\"\ndrag_update = \"{update}\""))
}

/// The steady state of the channel measured two cells away from the plate on each side.
struct Steady {
    /// Δp across the plate [Pa].
    dp: f64,
    /// The plate's own upstream velocity [m/s].
    v_up: f64,
    /// e(a v + b v²) at `v_up` [Pa].
    law: f64,
    /// (Δp − law) / law.
    e_dp: f64,
    /// (jump of p + ρv² − law) / law.
    e_jump: f64,
    /// Largest |ρv / (ρ₀ v_in) − 1| behind the plate.
    flux: f64,
}

/// `tighter` scales both Ergun coefficients of the scene (1 for the paper's fabric).
fn steady(m: &Model, v: f64, tighter: f64) -> Steady {
    let rows: Vec<[f64; 9]> = m.fluid.as_ref().unwrap().fluid.element_fields().collect();
    // Two cells away from the plate on each side (the plate's own cells hold its interpolation).
    let mean = |lo: f64, hi: f64, f: &dyn Fn(&[f64; 9]) -> f64| {
        let s: Vec<f64> = rows.iter().filter(|r| r[2] > lo && r[2] < hi).map(f).collect();
        s.iter().sum::<f64>() / s.len() as f64
    };
    let (pu, pd) = (mean(0.8, 0.95, &|r| r[4]), mean(1.05, 1.2, &|r| r[4]));
    let vu = mean(0.8, 0.95, &|r| r[8]);
    let law = tighter * E * (A * vu + B * vu * vu);
    // The momentum balance of the plate's cells: the drag is the jump of p + ρv² (the flow
    // speeds up behind the plate as the pressure, hence the density, drops).
    let jump = mean(0.8, 0.95, &|r| r[4] + r[3] * r[8] * r[8]) - mean(1.05, 1.2, &|r| r[4] + r[3] * r[8] * r[8]);
    // ρv of the cells behind the plate (past its own two) against the inflow's.
    let flux =
        rows.iter().filter(|r| r[2] > 1.1).map(|r| (r[3] * r[8] / (1.29 * v) - 1.0).abs()).fold(0.0_f64, f64::max);
    Steady { dp: pu - pd, v_up: vu, law, e_dp: (pu - pd - law) / law, e_jump: (jump - law) / law, flux }
}

/// The clamped plate in steady 1D flow at the speeds of the paper's Table 1 and at 20 m/s, with the
/// explicit drag at the automatic step and the implicit one at the automatic step and at 0.9× the
/// fluid's own limit (the largest step the fluid allows, 1.1–2.4× the explicit drag's limit: the
/// drag's limit 2m_r/k is 0.4–2.1× the fluid's CFL in this channel whatever its cell size, since
/// m_r and h/c both scale with h, so 10× the explicit limit cannot be reached here; the decay test
/// below takes it). Steady Δp (two cells each side) within 1 % of e(a v + b v²) at the plate's own
/// upstream velocity, and the mass flux through it the inflow's to 1e-4.
#[test]
fn channel_pressure_drop_is_the_ergun_law_at_any_step() {
    for v in [2.7, 4.0, 5.4, 6.4, 7.0, 20.0] {
        for (update, fluid_limit) in [("explicit", None), ("implicit", None), ("implicit", Some(0.9))] {
            let mut text = channel(v, update);
            let explicit = Model::build(&parse(&channel(v, "explicit"))).unwrap().coupling_dt();
            if let Some(f) = fluid_limit {
                let cfl = Model::build(&parse(&text)).unwrap().fluid.unwrap().fluid.stable_dt().dt;
                // A fixed step above the clamped shell's own limit, which a fully held shell ignores.
                text = swap(&text, "safety = 0.5", &format!("dt = {:e}\nallow_unstable_dt = true", f * cfl));
            }
            let scene = parse(&text);
            let mut dt = 0.0;
            let (m, err) = step_through(&scene, |_, d| dt = f64::max(dt, d));
            assert!(err.is_none(), "{v} m/s {update}: {err:?}");
            let Steady { dp, v_up: vu, law, e_dp, e_jump, flux } = steady(&m, v, 1.0);
            eprintln!(
                "channel {v:4} m/s {update:8} dt {dt:.3e} s ({:.2}x the explicit limit {explicit:.3e} s): dp {:.2} Pa, \
                 law at v_up = {vu:.4} m/s {law:.2} Pa ({:+.4} %), p + rho v^2 jump {:+.4} %, mass flux {flux:.1e}",
                dt / explicit,
                dp,
                100.0 * e_dp,
                100.0 * e_jump
            );
            // The issue's band.
            assert!(e_dp.abs() < 0.01, "{v} {update}: {e_dp}");
            // The momentum balance holds to the fluid's steady discretisation error (observed ≤ 0.04 %).
            assert!(e_jump.abs() < 1e-3, "{v} {update}: {e_jump}");
            // The issue's bound (observed up to 9.6e-5 at 7 m/s: growing with v, so the cells' ρ
            // times the mean of their nodes' v rather than a transient; a finding, not loosened).
            assert!(flux < 1e-4, "{v} {update}: {flux}");
        }
    }
}

/// The implicit drag far beyond the explicit limit, at steady state. A clamped plate's reduced mass
/// is its fluid master point's (C15), so its limit 2m_r/k scales with the cell like the fluid's CFL
/// and only a stiffer drag moves it: a fabric 30× less permeable (a and b × 30) puts 0.9× the
/// fluid's limit beyond 10× the explicit drag's. The balance "pressure force = drag" is solved after
/// the pressure forces of the same step (C60), so the law must hold at that step too.
#[test]
fn implicit_drag_far_beyond_the_explicit_limit_keeps_the_law() {
    let tighter = 30.0;
    for v in [2.7, 4.0, 7.0] {
        let tight = |update: &str| {
            let t = swap(&channel(v, update), "a = 1599174.0", &format!("a = {:?}", tighter * A));
            let t = swap(&t, "b = 480514.0", &format!("b = {:?}", tighter * B));
            // The larger pressure drop takes longer to settle (at 7 m/s the flux behind the plate is
            // 1.2e-4 off the inflow at 2 s, 1.1e-5 at 5 s: a transient).
            swap(&t, "end_time = 0.2", "end_time = 5.0")
        };
        let explicit = Model::build(&parse(&tight("explicit"))).unwrap().coupling_dt();
        let text = tight("implicit");
        let cfl = Model::build(&parse(&text)).unwrap().fluid.unwrap().fluid.stable_dt().dt;
        let dt = 0.9 * cfl;
        let text = swap(&text, "safety = 0.5", &format!("dt = {dt:e}\nallow_unstable_dt = true"));
        let (m, err) = step_through(&parse(&text), |_, _| {});
        assert!(err.is_none(), "{v} m/s: {err:?}");
        let Steady { dp, law, e_dp, e_jump, flux, .. } = steady(&m, v, tighter);
        eprintln!(
            "tight fabric {v:4} m/s implicit dt {dt:.3e} s ({:.1}x the explicit limit {explicit:.3e} s): dp {dp:.2} Pa, \
             law {law:.2} Pa ({:+.4} %), p + rho v^2 jump {:+.4} %, mass flux {flux:.1e}",
            dt / explicit,
            100.0 * e_dp,
            100.0 * e_jump
        );
        // The case this test is for: far beyond the explicit drag's limit.
        assert!(dt / explicit >= 10.0, "{v}: only {}x", dt / explicit);
        // The issue's band, the momentum balance and the mass flux as in the test above.
        assert!(e_dp.abs() < 0.01, "{v}: {e_dp}");
        assert!(e_jump.abs() < 1e-3, "{v}: {e_jump}");
        assert!(flux < 1e-4, "{v}: {flux}");
    }
}

/// The porous_plate pattern with a fluid 10⁶ times heavier than the plate (ρ = 10⁶ kg/m³, c = 10
/// m/s, so that its response and its CFL stay out of the way) and a soft fabric, so that only the
/// drag sets the step.
fn heavy_decay(dt: f64, update: &str) -> String {
    let t = read("fixtures/scenes/porous_plate.toml");
    let t = swap(&t, "rho = 1000.0", "rho = 1.0e6");
    let t = swap(&t, "p = 85017857.14285715 ", "p = 7.142857142857143e7 ");
    let t = swap(&t, "young_modulus = 0.4309e9", "young_modulus = 1.0e4");
    let t = swap(&t, "end_time = 1.0e-3", "end_time = 1.0e-2");
    let t = swap(&t, "safety = 0.3", &format!("dt = {dt:e}\nallow_unstable_dt = true"));
    swap(&t, "drag_update = \"explicit\"", &format!("drag_update = \"{update}\""))
}

/// Largest |v − closed form| / v0 over the run's history.
fn decay_error(text: &str) -> f64 {
    let out = run::run(&parse(text), None, false).unwrap();
    let h = &out.history;
    let (v, ex) = (
        h.column("plate_flow_structure_normal_velocity [m/s]").unwrap(),
        h.column("plate_flow_closed_form_velocity [m/s]").unwrap(),
    );
    v.iter().zip(&ex).map(|(a, b)| (a - b).abs() / 2.7).fold(0.0, f64::max)
}

/// The implicit drag on the free plate: second order in Δt (the fitted θ is ½ + z/12), and at 1×,
/// 3× and 10× the explicit limit below the error of backward Euler at the same step (the old
/// implicit update, computed here on the 0-D sheet: same law, same mass).
#[test]
fn implicit_decay_is_second_order_and_beats_backward_euler() {
    let limit = 254.5429e-6; // 2m/k at 2.7 m/s for the paper's fabric, m_r → m
    let mut errs = Vec::new();
    for f in [1.0 / 16.0, 1.0 / 8.0, 1.0 / 4.0] {
        errs.push((
            f,
            decay_error(&heavy_decay(f * limit, "implicit")),
            decay_error(&heavy_decay(f * limit, "explicit")),
        ));
    }
    for k in 1..errs.len() {
        let (order, order_explicit) = ((errs[k].1 / errs[k - 1].1).log2(), (errs[k].2 / errs[k - 1].2).log2());
        eprintln!(
            "decay dt = {:.4} -> {:.4} of the limit: implicit {:.3e} -> {:.3e} (order {order:.2}), explicit {:.3e} -> {:.3e} (order {order_explicit:.2})",
            errs[k - 1].0, errs[k].0, errs[k - 1].1, errs[k].1, errs[k - 1].2, errs[k].2
        );
        // Second order; the next term of the nonlinear law and the fluid's own response (1e-6 of
        // the plate's velocity) lower it by up to 0.3 at the coarse end.
        assert!(order > 1.6 && order < 2.3, "implicit order {order}: {errs:?}");
        // The explicit drag is first order (±0.2 for the next term at up to 1/4 of its limit).
        assert!((order_explicit - 1.0).abs() < 0.2, "explicit order {order_explicit}: {errs:?}");
    }
    let layer = PorousLayer::new(Ergun::new(A, B).unwrap(), E).unwrap();
    let sheet = porous_fsi::sheet::Sheet::new(
        &SheetSpec { area: 1.0, density: 533.77, initial_velocity: 2.7, drag_update: DragUpdate::Implicit },
        layer,
    );
    for f in [1.0, 3.0, 10.0] {
        let dt = f * limit;
        let ours = decay_error(&heavy_decay(dt, "implicit"));
        let (mut u, mut be) = (2.7, 0.0_f64);
        for k in 1..=(1e-2 / dt).ceil() as usize {
            u = layer.backward_euler_speed(u, 1.0, 533.77 * E, dt);
            be = be.max((u - sheet.exact_velocity((k as f64 * dt).min(1e-2))).abs() / 2.7);
        }
        eprintln!(
            "decay at {f}x the explicit limit: implicit error {:.2} % of v0, backward Euler {:.2} %",
            100.0 * ours,
            100.0 * be
        );
        // Exact for a linear drag, the fitted scheme errs only through the law's curvature: below
        // backward Euler's first-order error at every step.
        assert!(ours < be, "{f}x: {ours} vs backward Euler {be}");
    }
}

/// The impermeable wall across the channel: the volume through the wall's plane over the run below
/// 0.1 % of the inflow's, and the fluid node on the plane never faster than the inflow.
#[test]
fn wall_holds_after_the_pressure_forces() {
    let scene = parse(&read("fixtures/scenes/wall_channel.toml"));
    let (mut through, mut inflow, mut fastest) = (0.0, 0.0, 0.0_f64);
    let (m, err) = step_through(&scene, |m, dt| {
        let f = &m.fluid.as_ref().unwrap().fluid;
        let g = f.grid();
        // The wall's plane is the node plane z = 1 m: face 20 of the z faces (1 x 1 cross-section).
        let plane = ((1.0 - g.origin[2]) / g.h[2]).round() as usize;
        through += f.face_volume_flux(2)[plane];
        inflow += 2.7 * g.face_area(2) * dt;
        for n in 0..g.num_nodes() {
            if (f.node_position(n)[2] - 1.0).abs() < 1e-9 {
                fastest = fastest.max(f.node_velocity(n)[2].abs());
            }
        }
    });
    assert!(err.is_none(), "{err:?}");
    let rows: Vec<[f64; 9]> = m.fluid.as_ref().unwrap().fluid.element_fields().collect();
    let cells: Vec<f64> =
        rows.iter().filter(|r| r[2] > 1.05 && r[2] < 1.2).map(|r| r[3] * r[8] / (1.29 * 2.7)).collect();
    eprintln!(
        "wall: volume through its plane {:.4} % of the inflow's over the run; fastest node on the plane {fastest:.3e} m/s; \
         mass flux of the 3 cells behind it at the end {:.3} % of the inflow (their acoustic ringing)",
        100.0 * through / inflow,
        100.0 * cells.iter().sum::<f64>() / 3.0
    );
    // The issue's bound.
    assert!((through / inflow).abs() < 1e-3, "{through} of {inflow}");
    // The issue's bound: before, the node moved at about twice the inflow, away from the wall.
    assert!(fastest < 2.7, "{fastest}");
}

/// The free plate of porous_plate.toml in the paper's air (ρ = 1.29) with a fabric 100× lighter
/// (fabric node 5.4e-4 kg/m² against the cell's 0.065 kg/m²) and 100× heavier (the fluid much
/// lighter than its fabric): at the automatic step (safety 0.9) both drags run to the end, the
/// relative velocity decays and momentum is kept. For the heavy fabric, the explicit drag at 0.97×
/// the smaller of the old per-pair limit 2m_r/k and the fluid's CFL goes unstable and is stopped
/// with the limit named: the fluid's stiffness must enter the limit (C61), and does.
#[test]
fn light_and_heavy_fabric_against_air() {
    let base = read("fixtures/scenes/porous_plate.toml");
    let air = swap(&base, "rho = 1000.0", "rho = 1.29");
    let air = swap(&air, "p = 85017857.14285715 ", "p = 109673.04 ");
    let air = swap(&air, "reference = \"decay\"", "");
    let air = swap(&air, "end_time = 1.0e-3", "end_time = 2.0e-2");
    let air = swap(&air, "safety = 0.3", "safety = 0.9");
    for density in ["5.3377", "53377.0"] {
        for update in ["explicit", "implicit"] {
            let text = swap(&air, "density = 533.77", &format!("density = {density}"));
            let text = swap(&text, "drag_update = \"explicit\"", &format!("drag_update = \"{update}\""));
            // 8 drag relaxation times m/k (0.13 ms for the light fabric, 12.7 ms for the heavy one).
            let text = if density == "5.3377" { text } else { swap(&text, "end_time = 2.0e-2", "end_time = 0.1") };
            let scene = parse(&text);
            let momentum = |m: &Model| {
                let s = &m.shells[0].shell;
                let p: Vector3<f64> = (0..s.x.len()).map(|i| s.v[i] * s.mass[i]).sum();
                p.z + m.fluid.as_ref().unwrap().fluid.totals().momentum[2]
            };
            let p0 = momentum(&Model::build(&scene).unwrap());
            let mut steps = 0;
            let (m, err) = step_through(&scene, |_, _| steps += 1);
            assert!(err.is_none(), "{density} {update}: {err:?}");
            let s = &m.shells[0].shell;
            let f = &m.fluid.as_ref().unwrap().fluid;
            let w = (0..s.x.len())
                .map(|i| (s.v[i] - Vector3::from(f.velocity_at([s.x[i].x, s.x[i].y, s.x[i].z]).unwrap())).z.abs())
                .fold(0.0, f64::max);
            let p1 = momentum(&m);
            eprintln!("fabric density {density} {update}: {steps} steps, |w| at the end {w:.2e} m/s, momentum {p0:.6e} -> {p1:.6e}");
            // Relaxed: 8 or more relaxation times (e⁻⁸ = 3e-4 for the linear law).
            assert!(w < 1e-3 * 2.7, "{density} {update}: {w}");
            // Round-off of the fluid's pressure forces, p A = 274 N per node, which cancel over the
            // 160 nodes: 1e-16 of their impulse over the run (the coupling's own is exact).
            let tol = 1e-16 * 160.0 * 109673.04 * 0.0025 * scene.run.end_time;
            assert!((p1 - p0).abs() <= tol, "{density} {update}: {p0} -> {p1}");
        }
    }
    // The heavy fabric with the explicit drag at 0.97 × min(2 m_r/k, fluid CFL).
    let text = swap(&air, "density = 533.77", "density = 53377.0");
    let m = Model::build(&parse(&text)).unwrap();
    let (s, f) = (&m.shells[0].shell, &m.fluid.as_ref().unwrap().fluid);
    let combined = m.coupling_dt();
    let omega = f.frequency_at(&s.x[4]);
    // Invert Δt = 2/(β + √(β² + ω²)) for β = k/(2 m_r): the old limit is 1/β.
    let per_pair = 1.0 / (1.0 / combined - omega * omega * combined / 4.0);
    let old = per_pair.min(f.stable_dt().dt);
    let text = swap(&text, "safety = 0.9", &format!("dt = {:e}\nallow_unstable_dt = true", 0.97 * old));
    let (_, err) = step_through(&parse(&text), |_, _| {});
    let msg = format!("{}", err.expect("unstable below the old limit"));
    eprintln!("heavy fabric, explicit at 0.97 x min(2 m_r/k = {per_pair:.3e}, CFL) with the combined limit {combined:.3e}: {msg}");
    assert!(msg.contains("explicit Ergun drag limit") && msg.contains("omega"), "{msg}");
}

/// A shell from nodes and quads (the paper's fabric; only the geometry matters here).
fn shell(nodes: Vec<Vector3<f64>>, quads: Vec<[usize; 4]>) -> Shell {
    let mat = Material { young: 0.4309e9, poisson: 0.3, density: 533.77, no_compression: false };
    Shell::new(Mesh { nodes, quads }, mat, E, 1, 0.05)
}

/// The cube-sphere of radius r: each face of the cube split n × n, projected onto the sphere,
/// quads counter-clockwise seen from outside.
fn sphere(r: f64, n: usize) -> Shell {
    let mut nodes: Vec<Vector3<f64>> = Vec::new();
    let mut quads = Vec::new();
    let index = |p: Vector3<f64>, nodes: &mut Vec<Vector3<f64>>| {
        let p = p.normalize() * r;
        match nodes.iter().position(|q| (q - p).norm() < 1e-9 * r) {
            Some(i) => i,
            None => {
                nodes.push(p);
                nodes.len() - 1
            }
        }
    };
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let point = |i: usize, j: usize| {
                let mut p = Vector3::zeros();
                p[axis] = side;
                p[u] = -1.0 + 2.0 * i as f64 / n as f64;
                p[v] = -1.0 + 2.0 * j as f64 / n as f64;
                p
            };
            for i in 0..n {
                for j in 0..n {
                    let mut q = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)]
                        .map(|p| index(p, &mut nodes));
                    let c = [0, 1, 2, 3].map(|k| nodes[q[k]]);
                    if (c[2] - c[0]).cross(&(c[3] - c[1])).dot(&(c[0] + c[2])) < 0.0 {
                        q.swap(1, 3);
                    }
                    quads.push(q);
                }
            }
        }
    }
    shell(nodes, quads)
}

/// The open cylinder of radius r and height h, n around and m along, normals outward.
fn cylinder(r: f64, h: f64, n: usize, m: usize) -> Shell {
    let node = |i: usize, j: usize| j * n + i % n;
    let nodes = (0..=m)
        .flat_map(|j| {
            (0..n).map(move |i| {
                let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                Vector3::new(r * t.cos(), r * t.sin(), h * j as f64 / m as f64)
            })
        })
        .collect();
    let quads = (0..m)
        .flat_map(|j| (0..n).map(move |i| [node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)]))
        .collect();
    shell(nodes, quads)
}

/// Nodal normals and areas on curved meshes (the lumped vector area, closures C98): the areas sum
/// to the surface with a second-order deficit, the normals approach the exact ones (at least first
/// order in h), and Σ A_s n_s is the exact vector area of the surface, set by its rim alone.
#[test]
fn normals_and_areas_on_curved_meshes() {
    let pi = std::f64::consts::PI;
    // Sphere: area and the largest angle between the nodal and the exact normal.
    let mut last: Option<(f64, f64)> = None;
    for n in [4, 8, 16] {
        let s = sphere(1.0, n);
        let (normals, areas) = geometry::normals_and_areas(&s);
        let area_err = (areas.iter().sum::<f64>() / (4.0 * pi) - 1.0).abs();
        let angle =
            (0..s.x.len()).map(|i| normals[i].dot(&s.x[i].normalize()).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max);
        if let Some((a0, g0)) = last {
            let (oa, og) = ((a0 / area_err).log2(), (g0 / angle).log2());
            eprintln!("sphere n = {n}: area error {area_err:.3e} (order {oa:.2}), largest normal error {angle:.3e} rad (order {og:.2})");
            // Flat facets inscribed in a smooth surface: second order in h.
            assert!((oa - 2.0).abs() < 0.2, "area order {oa}");
            // Area-weighted facet normals: first order where grid lines kink (the cube's edges and
            // corners here), second on smooth stretches; 0.1 below first for the next term.
            assert!(og > 0.9, "normal order {og}");
        } else {
            eprintln!("sphere n = {n}: area error {area_err:.3e}, largest normal error {angle:.3e} rad");
        }
        last = Some((area_err, angle));
    }
    // Cylinder: the facets' area is n 2r sin(π/n) h exactly; the normals are radial by symmetry.
    for n in [8, 16, 32] {
        let (r, h) = (0.7, 1.3);
        let s = cylinder(r, h, n, 5);
        let (normals, areas) = geometry::normals_and_areas(&s);
        let total: f64 = areas.iter().sum();
        let facets = n as f64 * 2.0 * r * (pi / n as f64).sin() * h;
        let angle = (0..s.x.len())
            .map(|i| normals[i].dot(&Vector3::new(s.x[i].x, s.x[i].y, 0.0).normalize()).clamp(-1.0, 1.0).acos())
            .fold(0.0, f64::max);
        eprintln!(
            "cylinder n = {n}: area {:.3e} below 2 pi r h (facets {:.3e}), largest normal error {angle:.1e} rad",
            1.0 - total / (2.0 * pi * r * h),
            1.0 - facets / (2.0 * pi * r * h)
        );
        // A node between two facets at ±π/n from its radius: |a_s| = cos(π/n) × their quarter
        // areas, exactly (to the round-off of the sums): the surface's deficit is the inscribed
        // polygon's (π/n)²/6 plus the tilt's (π/n)²/2 to leading order.
        let c = (pi / n as f64).cos();
        assert!((total / (facets * c) - 1.0).abs() < 1e-12, "{total} vs {}", facets * c);
        // Round-off (acos of a number within 1e-16 of 1 is up to 2e-8).
        assert!(angle < 1e-7, "{angle}");
    }
    // A bulged membrane over a 2 × 1 rectangle, its rim held flat at z = 0 (as in the channel):
    // Σ A_s n_s = (0, 0, 2) to round-off however deep the bulge, while the quarter areas of the
    // facets exceed the rim's by the tilt.
    for depth in [0.1, 0.5, 2.0] {
        let (nx, ny) = (8, 4);
        let nodes: Vec<Vector3<f64>> = (0..=ny)
            .flat_map(|j| {
                (0..=nx).map(move |i| {
                    let (x, y) = (2.0 * i as f64 / nx as f64, j as f64 / ny as f64);
                    Vector3::new(x, y, depth * (pi * x / 2.0).sin() * (pi * y).sin())
                })
            })
            .collect();
        let node = |i: usize, j: usize| j * (nx + 1) + i;
        let quads = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| [node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)]));
        let s = shell(nodes, quads.collect());
        let (normals, areas) = geometry::normals_and_areas(&s);
        let vector: Vector3<f64> = normals.iter().zip(&areas).map(|(n, a)| n * *a).sum();
        // Round-off of a sum of 45 terms of order 0.1.
        assert!((vector - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-12, "depth {depth}: {vector:?}");
    }
}

/// C125: an impulse leaves the velocity components the fluid's conditions hold. The wall's
/// `settle` after the remap is followed by no velocity condition, so before this its impulse moved
/// the inflow nodes of its master element off g(t) for the next step (2.69764 m/s against 2.7
/// after 4 steps, the plate 2.5 cm from the inflow face). Every inflow node must end each step at
/// exactly the prescribed velocity.
#[test]
fn a_wall_beside_the_inflow_leaves_its_nodes_at_the_prescribed_velocity() {
    use porous_fsi::model::Model;
    use porous_fsi::scene::Scene;
    let path = std::path::Path::new("fixtures/scenes/wall_channel.toml");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("offset = [0.0, 0.0, 1.0]"), "the scene's plate offset moved");
    let text = text.replace("offset = [0.0, 0.0, 1.0]", "offset = [0.0, 0.0, 0.025]");
    let scene = Scene::parse(&text, path).unwrap();
    let mut m = Model::build(&scene).unwrap();
    let mut t = 0.0;
    for k in 0..20 {
        let dt = m.auto_dt(scene.run.safety);
        m.step(dt, t, k).unwrap();
        t += dt;
        let f = &m.fluid.as_ref().unwrap().fluid;
        let g = f.grid();
        for j in 0..=g.n[1] {
            for i in 0..=g.n[0] {
                let v = f.node_velocity(g.node(i, j, 0));
                // Held exactly: the condition writes the value, nothing may add to it.
                assert_eq!(v, [0.0, 0.0, 2.7], "step {}: inflow node ({i}, {j}, 0) at {v:?}", k + 1);
            }
        }
    }
    assert!(m.couplings[0].coupling.impulse.iter().any(|&j| j != 0.0), "the wall never acted");
}
