//! The porous coupling (Eq 18–21) with the Eulerian fluid: a free porous plate decaying through a
//! heavy fluid against the closed form, first order in Δt; momentum of fabric + fluid in a periodic
//! tube; the explicit drag on both sides of its limit (the paper's crash, caught) and the implicit
//! drag far beyond it.
//!
//! ```text
//!   periodic tube 0.05 x 0.05 x 2 m, 40 cells along z        plate 0.05 x 0.05 m at z = 1 m,
//!   |-----------------------|=|-----------------------|      normal +z, moving at 2.7 m/s
//! ```

use nalgebra::Vector3;
use porous_fsi::run::{self, Model};
use porous_fsi::scene::Scene;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");
const SCENE: &str = "fixtures/scenes/porous_plate.toml";

fn scene_text() -> String {
    std::fs::read_to_string(SCENE).unwrap()
}

/// `text.replace(from, to)`, failing when `from` is not there (so an edited fixture cannot turn a
/// test into one of the wrong case).
fn swap(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the scene no longer contains {from:?}");
    text.replace(from, to)
}

/// The plate scene with a slow heavy gas (c = 10 m/s) and a soft fabric, so that neither the
/// fluid's CFL limit nor the shell's sits below the drag's 254.5 µs: only the coupling is probed.
fn drag_only(text: &str) -> String {
    text.replace("p = 85017857.14285715 ", "p = 71428.57142857143 ")
        .replace("young_modulus = 0.4309e9", "young_modulus = 1.0e4")
}

fn parse(text: &str) -> Scene {
    Scene::parse(text, Path::new("test.toml")).unwrap()
}

fn summary_value(out: &Path, name: &str) -> f64 {
    let mut r = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let row = r.records().next().unwrap().unwrap();
    row[h.iter().position(|c| c == name).unwrap()].parse().unwrap()
}

/// The bundled scene: within 1 % of the closed form at its automatic Δt; writes CSV and PNG.
#[test]
fn porous_plate_decays_as_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN).arg("run").arg(SCENE).arg("--out").arg(dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = summary_value(dir.path(), "plate_flow_decay_max_error_relative [-]");
    eprintln!("porous plate: largest velocity error {:.3} % of v0", 100.0 * err);
    // The issue's band: 1 % at the automatic step.
    assert!(err < 0.01, "{err}");
    let decay = std::fs::read_to_string(dir.path().join("plate_flow_decay.csv")).unwrap();
    assert!(decay.starts_with("time [s],structure_normal_velocity [m/s],closed_form_velocity [m/s]"));
    assert_eq!(&std::fs::read(dir.path().join("plate_flow_decay.png")).unwrap()[1..4], b"PNG");
}

/// The explicit drag is first order: halving a fixed Δt halves the error (observed orders printed).
#[test]
fn decay_error_falls_at_first_order() {
    let mut errs = Vec::new();
    for dt in [8e-6, 4e-6, 2e-6] {
        let scene = parse(&swap(&scene_text(), "safety = 0.3", &format!("dt = {dt:e}")));
        let out = run::run(&scene, None, false).unwrap();
        let h = &out.history;
        let (v, ex) = (
            h.column("plate_flow_structure_normal_velocity [m/s]").unwrap(),
            h.column("plate_flow_closed_form_velocity [m/s]").unwrap(),
        );
        errs.push(v.iter().zip(&ex).map(|(a, b)| (a - b).abs() / 2.7).fold(0.0, f64::max));
    }
    for k in 1..errs.len() {
        let order = (errs[k - 1] / errs[k]).log2();
        eprintln!("coupled decay: error {:.3e} -> {:.3e}, order {order:.3}", errs[k - 1], errs[k]);
        // First order in Δt; ±0.15 for the next term and the fluid's own response (m_f/m_s = 1e3).
        assert!((order - 1.0).abs() < 0.15, "{errs:?}");
    }
}

/// Fabric + fluid momentum in the periodic tube, both moving, light fluid (ρ = 1.29): constant
/// to 1e-10 relative with the explicit and the implicit drag.
#[test]
fn momentum_of_fabric_and_fluid_is_conserved() {
    for update in ["explicit", "implicit"] {
        let text = swap(&scene_text(), "rho = 1000.0", "rho = 1.29\nvelocity = [0.0, 0.0, -1.0]");
        let text = swap(&text, "p = 85017857.14285715 ", "p = 109673.04 ");
        let text = swap(&text, "drag_update = \"explicit\"", &format!("drag_update = \"{update}\""));
        let text = swap(&text, "reference = \"decay\"", "");
        let scene = parse(&text);
        let mut model = Model::build(&scene).unwrap();
        let momentum = |m: &Model| {
            let s = &m.shells[0].shell;
            let shell: Vector3<f64> = (0..s.x.len()).map(|i| s.v[i] * s.mass[i]).sum();
            shell + Vector3::from(m.fluid.as_ref().unwrap().fluid.totals().momentum)
        };
        let p0 = momentum(&model);
        let dt = 0.5 * model.auto_dt(1.0);
        for k in 0..300 {
            model.step(dt, k as f64 * dt, k).unwrap();
        }
        let p1 = momentum(&model);
        eprintln!("{update}: momentum {:.12e} -> {:.12e} kg m/s", p0.z, p1.z);
        // Round-off of 300 steps of sums over 160 fluid nodes and 9 shell nodes.
        assert!((p1 - p0).norm() <= 1e-10 * p0.norm(), "{update}: {p0} -> {p1}");
    }
}

/// Explicit drag at 0.9× its predicted limit stays bounded; at 1.5× it grows and the run stops
/// with exit code 3 and a diagnosis naming the limit; the implicit drag at 10× stays bounded.
#[test]
fn drag_stability_on_both_sides_of_the_limit() {
    let limit = 254.5429e-6; // 2 m_r / k at 2.7 m/s, m_r → m for a fluid 1e3 times heavier
    let base = drag_only(&scene_text());
    let fixed = |factor: f64, update: &str| {
        let t = swap(&base, "safety = 0.3", &format!("dt = {:e}\nallow_unstable_dt = true", factor * limit));
        swap(&t, "drag_update = \"explicit\"", &format!("drag_update = \"{update}\""))
    };
    let dir = tempfile::tempdir().unwrap();
    for (factor, update, code) in [(0.9, "explicit", 0), (1.5, "explicit", 3), (10.0, "implicit", 0)] {
        let scene = dir.path().join(format!("{update}_{factor}.toml"));
        std::fs::write(&scene, swap(&fixed(factor, update), "end_time = 1.0e-3", "end_time = 1.0e-2")).unwrap();
        let out = dir.path().join(format!("{update}_{factor}"));
        let o = Command::new(BIN).arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{update} at {factor}x: {err}");
        let v = csv::Reader::from_path(out.join("history.csv"))
            .unwrap()
            .deserialize::<std::collections::HashMap<String, f64>>()
            .map(|r| r.unwrap()["plate_flow_structure_normal_velocity [m/s]"].abs())
            .fold(0.0, f64::max);
        eprintln!("{update} drag at {factor}x the limit: largest |v| {v:.3e} m/s, exit {code}");
        if code == 3 {
            assert!(err.contains("explicit Ergun drag limit") && err.contains("implicit"), "{err}");
        } else {
            assert!(v <= 2.7 * (1.0 + 1e-12), "bounded by v0: {v}");
            let e = summary_value(&out, "plate_flow_decay_max_error_relative [-]");
            eprintln!("  its largest error against the closed form: {:.1} % of v0", 100.0 * e);
        }
    }
    // Without allow_unstable_dt, a fixed step above the limit is refused before the run.
    let scene = dir.path().join("refused.toml");
    std::fs::write(&scene, swap(&base, "safety = 0.3", &format!("dt = {:e}", 1.5 * limit))).unwrap();
    let o = Command::new(BIN).arg("run").arg(&scene).arg("--out").arg(dir.path().join("r")).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("`run.dt`") && err.contains("coupling's explicit Ergun drag limit"), "{err}");
}

/// The element rows of `fields.csv` along the channel: (z, p, ρ, v_z).
fn channel_fields(out: &Path) -> Vec<[f64; 4]> {
    let mut r = csv::Reader::from_path(out.join("fields.csv")).unwrap();
    r.deserialize::<std::collections::HashMap<String, f64>>()
        .map(|row| {
            let row = row.unwrap();
            [row["z [m]"], row["p [Pa]"], row["rho [kg/m^3]"], row["vz [m/s]"]]
        })
        .collect()
}

/// A rigid porous plate across a 1D channel in steady flow: the pressure drop equals
/// e (a v + b v²) within 2 % and the mass flux through it equals the inflow.
#[test]
fn rigid_porous_plate_in_a_channel() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["run", "fixtures/scenes/porous_channel.toml", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = channel_fields(dir.path());
    // Two cells away from the plate on each side (the plate's own cells hold its interpolation).
    let up = f.iter().filter(|r| r[0] > 0.8 && r[0] < 0.95).map(|r| r[1]).sum::<f64>() / 3.0;
    let down = f.iter().filter(|r| r[0] > 1.05 && r[0] < 1.2).map(|r| r[1]).sum::<f64>() / 3.0;
    let (e, a, b, v) = (1.016e-4, 1599174.0, 480514.0, 2.7);
    let law = e * (a * v + b * v * v);
    let drop = up - down;
    let flux =
        f.iter().filter(|r| r[0] > 1.05).map(|r| r[2] * r[3]).fold(0.0_f64, |m, x| m.max((x / (1.29 * v) - 1.0).abs()));
    eprintln!("porous channel: dp = {drop:.2} Pa against e(a v + b v^2) = {law:.2} Pa ({:+.2} %); mass flux within {flux:.2e} of the inflow", 100.0 * (drop / law - 1.0));
    // The issue's band; the plate sees the velocity of its upstream cells (2.686 m/s, 0.7 % below
    // the inflow's at the lower density there), so the drop is 0.7 % under the law at 2.7 m/s.
    assert!((drop / law - 1.0).abs() < 0.02, "{drop} vs {law}");
    // Steady state: mass flux downstream equals the inflow to 1e-4 (what remains of the transients).
    assert!(flux < 1e-4, "{flux}");
}

/// An impermeable wall across the channel: the mass flux just downstream of it stays below 1 % of
/// the inflow (reported).
#[test]
fn impermeable_wall_leaks_less_than_one_percent() {
    let dir = tempfile::tempdir().unwrap();
    let o =
        Command::new(BIN).args(["run", "fixtures/scenes/wall_channel.toml", "--out"]).arg(dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = channel_fields(dir.path());
    let leak = f.iter().filter(|r| r[0] > 1.05 && r[0] < 1.2).map(|r| r[2] * r[3]).sum::<f64>() / 3.0 / (1.29 * 2.7);
    eprintln!("impermeable wall: mass flux through it {:.3} % of the inflow", 100.0 * leak);
    // The issue's band.
    assert!(leak.abs() < 0.01, "{leak}");
}

/// With the automatic step and only the drag limiting it (soft fabric, slow heavy gas), every step
/// is the scene's safety times the coupling's limit 2 m_r/k of the step before: the automatic Δt
/// includes the coupling and never exceeds it.
#[test]
fn automatic_step_respects_the_coupling_limit() {
    let text = swap(&drag_only(&scene_text()), "safety = 0.3", "safety = 0.9");
    let text = swap(&text, "end_time = 1.0e-3", "end_time = 1.0e-2");
    let out = run::run(&parse(&text), None, false).unwrap();
    let h = &out.history;
    let (dt, lim) = (h.column("dt [s]").unwrap(), h.column("plate_flow_stable_dt [s]").unwrap());
    let mut binding = 0;
    for k in 1..dt.len() - 1 {
        // dt of row k was chosen from the state of row k - 1 (history_every = 1).
        assert!(dt[k] <= 0.9 * lim[k - 1] * (1.0 + 1e-12), "row {k}: dt {} above 0.9 x {}", dt[k], lim[k - 1]);
        binding += usize::from(dt[k] >= 0.9 * lim[k - 1] * (1.0 - 1e-12));
    }
    eprintln!("coupling limit binding in {binding} of {} steps", dt.len() - 2);
    assert!(binding > 0 && binding == dt.len() - 2, "the coupling sets every step here");
}

/// A wall held only along its normal (dofs = "z") is as tight as a clamped one: the reduced mass
/// counts the held direction as immovable.
#[test]
fn wall_held_along_its_normal_only() {
    let base = std::fs::read_to_string("fixtures/scenes/wall_channel.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("w.toml");
    std::fs::write(&scene, swap(&base, "dofs = \"clamped\"", "dofs = \"z\"")).unwrap();
    let o = Command::new(BIN).arg("run").arg(&scene).arg("--out").arg(dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = channel_fields(dir.path());
    let leak = f.iter().filter(|r| r[0] > 1.05 && r[0] < 1.2).map(|r| r[2] * r[3]).sum::<f64>() / 3.0 / (1.29 * 2.7);
    eprintln!("wall held along z only: leak {:.3} % of the inflow", 100.0 * leak);
    // The issue's band, as for the clamped wall.
    assert!(leak.abs() < 0.01, "{leak}");
}
