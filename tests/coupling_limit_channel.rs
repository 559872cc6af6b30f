//! The explicit drag's limit (C61) against its true limit on the paper's channel (issue 14, C119):
//! `channel_paper` with the explicit drag (`reproduce table1 --way auto-explicit`'s scene), spun up
//! to the steady flow at the automatic step, then stepped on at Δt = r × the coupling's estimate
//! (re-evaluated each step; the fluid's and the shell's own limits never bind) for a few thousand
//! steps from that one saved state; the largest r that stays bounded, found by bisection.
//!
//! ```text
//! cargo test --release --test coupling_limit_channel -- --ignored --nocapture
//! ```

use nalgebra::Vector3;
use porous_fsi::coupling::{explicit_pair_limit, geometry, Medium};
use porous_fsi::model::Model;
use porous_fsi::reproduce::table1::{scene_for, Way};
use porous_fsi::scene::Scene;
use std::collections::BTreeMap;
use std::path::Path;

/// One located pair's terms of C61, recomputed from the model's state (spec/coupling.md).
#[derive(Debug, Clone, Copy)]
struct Terms {
    node: usize,
    area: f64,
    w: f64,
    k: f64,
    m_s: f64,
    m_r: f64,
    omega: f64,
    limit: f64,
}

fn pair_terms(m: &Model) -> Vec<Terms> {
    let shell = &m.shells[0].shell;
    let fluid = &m.fluid.as_ref().unwrap().fluid;
    let layer = &m.couplings[0].coupling.layer;
    let (normals, areas) = geometry::normals_and_areas(shell);
    let mut located = Vec::new();
    let mut total: BTreeMap<usize, f64> = BTreeMap::new();
    for s in 0..shell.x.len() {
        let Some((nodes, weights)) = Medium::master(fluid, &shell.x[s]) else { continue };
        let mut merged: BTreeMap<usize, f64> = BTreeMap::new();
        for j in 0..8 {
            *merged.entry(nodes[j]).or_insert(0.0) += weights[j];
        }
        for (&n, &w) in &merged {
            *total.entry(n).or_insert(0.0) += w;
        }
        located.push((s, merged));
    }
    located
        .into_iter()
        .map(|(s, merged)| {
            let v_f: Vector3<f64> = merged.iter().map(|(&n, &w)| Medium::velocity(fluid, n) * w).sum();
            let n = normals[s];
            let w = (shell.v[s] - v_f).dot(&n);
            let k = layer.drag_stiffness(w, areas[s]);
            let free: f64 = (0..3).filter(|&d| !shell.fixity[s][d]).map(|d| n[d] * n[d]).sum();
            let inv_mf: f64 = merged.iter().map(|(&i, &wi)| wi * total[&i] / Medium::mass(fluid, i)).sum();
            let m_r = 1.0 / (free / shell.mass[s] + inv_mf);
            let omega = Medium::frequency_at(fluid, &shell.x[s]);
            Terms {
                node: s,
                area: areas[s],
                w,
                k,
                m_s: shell.mass[s],
                m_r,
                omega,
                limit: explicit_pair_limit(k, m_r, omega),
            }
        })
        .collect()
}

/// Largest speed of the fabric's free nodes: the amplitude an unstable drag mode grows in.
fn fabric_speed(m: &Model) -> f64 {
    let shell = &m.shells[0].shell;
    (0..shell.v.len()).filter(|&s| !shell.fixity[s].iter().all(|&f| f)).map(|s| shell.v[s].norm()).fold(0.0, f64::max)
}

/// The parts' own limits (fluid CFL, shell) at safety 0.9: what the coupling's r × estimate must stay below.
fn parts_dt(m: &Model) -> f64 {
    m.parts().iter().map(|p| p.auto_dt(0.9)).fold(f64::INFINITY, f64::min)
}

struct Saved {
    fluid: porous_fsi::fluid::Fluid,
    shell: porous_fsi::shell::Shell,
    coupling: porous_fsi::coupling::Coupling,
}

fn save(m: &Model) -> Saved {
    Saved {
        fluid: m.fluid.as_ref().unwrap().fluid.clone(),
        shell: m.shells[0].shell.clone(),
        coupling: m.couplings[0].coupling.clone(),
    }
}

fn restore(m: &mut Model, s: &Saved) {
    m.fluid.as_mut().unwrap().fluid = s.fluid.clone();
    m.shells[0].shell = s.shell.clone();
    m.couplings[0].coupling = s.coupling.clone();
    m.locate();
}

/// The largest second difference of a free fabric node's velocity over three steps [m/s]: the
/// explicit drag's unstable mode alternates sign every step (v ← (1 − kΔt/m_r) v with
/// kΔt/m_r > 2), so it shows at 4× its amplitude; a smooth motion of the fabric at O(Δt²).
fn wiggle(older: &[Vector3<f64>], old: &[Vector3<f64>], m: &Model) -> f64 {
    let v = &m.shells[0].shell.v;
    (0..v.len()).map(|s| (v[s] - 2.0 * old[s] + older[s]).norm()).fold(0.0, f64::max)
}

/// Steps `n` steps at Δt = r × the coupling's estimate (re-evaluated each step); the largest
/// wiggle over the last tenth against the first step's (∞ on a NaN or a stop), the smallest
/// ratio of the parts' own limit to Δt, and the last tenth's wiggle.
fn trial(m: &mut Model, t0: f64, r: f64, n: usize) -> (f64, f64, f64) {
    let (mut t, mut margin, mut early, mut late) = (t0, f64::INFINITY, 0.0_f64, 0.0_f64);
    let mut older: Vec<Vector3<f64>> = Vec::new();
    for k in 0..n {
        let dt = r * m.coupling_dt();
        margin = margin.min(parts_dt(m) / dt);
        // The run's watch (|w| growing with Δt above the estimate) would stop every r > 1.
        m.couplings[0].coupling.growing = 0;
        let old = m.shells[0].shell.v.clone();
        if m.step(dt, t, k).is_err() {
            return (f64::INFINITY, margin, f64::INFINITY);
        }
        t += dt;
        if k > 0 {
            let j = wiggle(&older, &old, m);
            if !j.is_finite() {
                return (f64::INFINITY, margin, f64::INFINITY);
            }
            if k == 1 {
                early = j;
            }
            if k >= n - n / 10 {
                late = late.max(j);
            }
        }
        older = old;
    }
    (late / early.max(1e-300), margin, late)
}

/// The model of `scene` stepped at its automatic step to `spin_up` [s]; the time and steps reached.
fn spun_up(scene: &Scene, spin_up: f64) -> (Model, f64, usize) {
    let mut m = Model::build(scene).unwrap();
    let (mut t, mut k) = (0.0, 0);
    while t < spin_up {
        let dt = m.auto_dt(scene.run.safety);
        m.step(dt, t, k).unwrap();
        t += dt;
        k += 1;
    }
    (m, t, k)
}

/// The bracket (bounded, grows) of the true limit in multiples of C61's estimate, at inflow `v_in`
/// after `spin_up` [s] at the automatic step.
fn measure(v_in: f64, spin_up: f64) -> (f64, f64) {
    let scene = scene_for(v_in, Way::AutoExplicit).unwrap();
    let (mut m, t, k) = spun_up(&scene, spin_up);
    let terms = pair_terms(&m);
    let lim = terms.iter().min_by(|a, b| a.limit.total_cmp(&b.limit)).unwrap();
    let est = m.coupling_dt();
    // C61 recomputed from spec/coupling.md's words: the same terms, summed in another order.
    assert!((lim.limit / est - 1.0).abs() < 1e-12, "recomputed {:e} against the model's {est:e}", lim.limit);
    println!(
        "v_in {v_in} m/s, t = {t:.3} s after {k} steps: coupling estimate {est:.4e} s (recomputed {:.4e}), \
         step {:.4e} s (safety {}), parts' own limit x0.9 {:.4e} s, fabric speed {:.3e} m/s",
        lim.limit,
        m.auto_dt(scene.run.safety),
        scene.run.safety,
        parts_dt(&m),
        fabric_speed(&m)
    );
    println!(
        "limiting pair: node {} A = {:.4} m^2 w = {:.3} m/s k = {:.4e} kg/s (k/A = {:.1}) m_s = {:.4e} kg (m_s/A = {:.4}) \
         m_r = {:.4e} kg omega = {:.1} 1/s beta = {:.1} 1/s 2m_r/k = {:.4e} s",
        lim.node,
        lim.area,
        lim.w,
        lim.k,
        lim.k / lim.area,
        lim.m_s,
        lim.m_s / lim.area,
        lim.m_r,
        lim.omega,
        lim.k / (2.0 * lim.m_r),
        2.0 * lim.m_r / lim.k
    );
    let mut sorted = terms.clone();
    sorted.sort_by(|a, b| a.limit.total_cmp(&b.limit));
    for p in sorted.iter().take(6) {
        println!(
            "  node {:3} w {:7.3} A {:.4} m_s/A {:.4} m_r/m_s {:.4} omega {:6.1} limit {:.4e}",
            p.node,
            p.w,
            p.area,
            p.m_s / p.area,
            p.m_r / p.m_s,
            p.omega,
            p.limit
        );
    }
    let ws: Vec<f64> = terms.iter().filter(|p| p.m_r.is_finite() && p.m_r < 1.0).map(|p| p.w).collect();
    println!(
        "free pairs: {}, w from {:.3} to {:.3} m/s",
        ws.len(),
        ws.iter().cloned().fold(f64::INFINITY, f64::min),
        ws.iter().cloned().fold(0.0, f64::max)
    );
    let saved = save(&m);
    let n = 3000;
    let (mut lo, mut hi) = (0.9, f64::NAN);
    // First an upward scan by 1.1 from 0.9 to bracket, then bisection to 0.5 %.
    let mut r = 0.9;
    loop {
        restore(&mut m, &saved);
        let (g, margin, late) = trial(&mut m, t, r, n);
        println!("  r = {r:.4}: wiggle growth {g:.3e} (last tenth {late:.3e} m/s), parts' limit / dt >= {margin:.2}");
        if g > GROWN {
            hi = r;
            break;
        }
        lo = r;
        r *= 1.1;
        if r > 8.0 {
            break;
        }
    }
    while hi.is_finite() && hi / lo > 1.005 {
        let r = 0.5 * (lo + hi);
        restore(&mut m, &saved);
        let (g, margin, late) = trial(&mut m, t, r, n);
        println!("  r = {r:.4}: wiggle growth {g:.3e} (last tenth {late:.3e} m/s), parts' limit / dt >= {margin:.2}");
        if g > GROWN {
            hi = r;
        } else {
            lo = r;
        }
    }
    println!("v_in {v_in} m/s: bounded at r = {lo:.4}, grows at r = {hi:.4} (x the C61 estimate {est:.4e} s)");
    (lo, hi)
}

/// A wiggle grown more than this over a trial is the drag's unstable mode: the settling fabric's
/// own second difference changed by at most 1.3× in the trials below the limit, the unstable
/// mode (×(2r − 1) a step) by 129× or more at 2 % above it.
const GROWN: f64 = 10.0;

#[test]
#[ignore]
fn true_limit_of_the_explicit_drag_in_the_paper_channel() {
    for v in [50.0, 20.0] {
        let (lo, hi) = measure(v, 1.0);
        // Sharp: stable at 0.99 of the estimate or above, and unstable by 1.02 (measured 1.0024
        // and 1.0055 at both inflows; the bisection's resolution is 0.5 %).
        assert!(lo >= 0.99 && hi <= 1.02, "true limit in ({lo}, {hi}) x the estimate at {v} m/s");
    }
}

/// `channel_reduced.toml` (10 m long, spec/cases.md) at inflow `v` with the explicit drag.
fn reduced_explicit(v: f64) -> Scene {
    let text = std::fs::read_to_string("fixtures/scenes/channel_reduced.toml").unwrap();
    let mut text = text.replace("velocity = [0.0, 0.0, 10.0]", &format!("velocity = [0.0, 0.0, {v:?}]"));
    assert_eq!(text.matches(&format!("{v:?}]")).count(), 2, "inflow and initial velocity replaced");
    assert!(text.contains("drag_update = \"implicit\""));
    text = text.replace("drag_update = \"implicit\"", "drag_update = \"explicit\"");
    Scene::parse(&text, Path::new("channel_reduced.toml")).unwrap()
}

/// C61 within 2 % of the true limit on the reduced channel (the full one: the ignored test above):
/// 1500 steps at 0.98 and 1.02 × the estimate from the state at 0.5 s, at 50 and 20 m/s.
#[test]
fn explicit_drag_limit_is_sharp_on_the_reduced_channel() {
    for v in [50.0, 20.0] {
        let (mut m, t, k) = spun_up(&reduced_explicit(v), 0.5);
        let saved = save(&m);
        for (r, grows) in [(0.98, false), (1.02, true)] {
            restore(&mut m, &saved);
            let (g, margin, late) = trial(&mut m, t, r, 1500);
            println!("v {v} after {k} steps: r = {r}: wiggle growth {g:.3e} (last {late:.3e}), margin {margin:.2}");
            // Only the drag limits: the fluid's and the shell's own steps stay far above Δt.
            assert!(margin > 2.0, "the parts' own limit is only {margin} x dt at {v} m/s");
            assert_eq!(g > GROWN, grows, "wiggle grew {g:.3e}x at r = {r}, {v} m/s");
        }
    }
}
