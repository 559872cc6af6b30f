//! Named parts (issue 12): two shells and two couplings in one fluid, a porous screen upstream of
//! an impermeable wall, in a periodic tube of light gas flowing at 2 m/s. Each coupling's force
//! is the momentum its own shell loses, their sum the momentum the fluid gains, to round-off; the
//! outputs carry the parts' names.
//!
//! ```text
//!   periodic tube 0.05 x 0.05 x 2 m, 40 cells along z, gas at +2 m/s
//!   |--------------|screen (porous, z = 0.8)|------|wall (impermeable, z = 1.2)|--------------|
//! ```

use nalgebra::Vector3;
use porous_fsi::run::{self, Model};
use porous_fsi::scene::Scene;
use std::path::Path;

fn plate(name: &str, z: f64) -> String {
    format!(
        r#"
[[shells]]
name = "{name}"
mesh = {{ kind = "rectangle", lx = 0.05, ly = 0.05, nx = 2, ny = 2 }}
offset = [0.0, 0.0, {z}]
thickness = 1.016e-4
points = 1
material = {{ young_modulus = 0.4309e9, poisson_ratio = 0.3, density = 533.77 }}
"#
    )
}

fn scene_text() -> String {
    let mut t = String::from(
        r#"
[run]
end_time = 1.0e-3
safety = 0.5

[fluid]
advection = "van_leer"
grid = { lengths = [0.05, 0.05, 2.0], nx = 1, ny = 1, nz = 40 }
boundaries = { x_min = "periodic", x_max = "periodic", y_min = "periodic", y_max = "periodic", z_min = "periodic", z_max = "periodic" }
initial = { rho = 1.29, p = 109673.04, velocity = [0.0, 0.0, 2.0] }
"#,
    );
    t += &plate("screen", 0.8);
    t += &plate("wall", 1.2);
    t += r#"
[[couplings]]
name = "screen_flow"
shell = "screen"
law = { kind = "porous" }
porous = { thickness = 1.016e-4, a = 1599174.0, b = 480514.0 }

[[couplings]]
name = "wall_flow"
shell = "wall"
law = { kind = "impermeable" }
"#;
    t
}

fn momentum(s: &porous_fsi::shell::Shell) -> Vector3<f64> {
    (0..s.x.len()).map(|i| s.v[i] * s.mass[i]).sum()
}

#[test]
fn each_coupling_moves_its_own_shell_and_the_fluid_balances_them() {
    let scene = Scene::parse(&scene_text(), Path::new("two_parts.toml")).unwrap();
    let mut m = Model::build(&scene).unwrap();
    assert_eq!(m.shells.len(), 2);
    assert_eq!(m.couplings.iter().map(|c| c.shell).collect::<Vec<_>>(), vec![0, 1]);
    let fluid = |m: &Model| Vector3::from(m.fluid.as_ref().unwrap().fluid.totals().momentum);
    let (f0, s0) = (fluid(&m), [momentum(&m.shells[0].shell), momentum(&m.shells[1].shell)]);
    let dt = 0.5 * m.auto_dt(1.0);
    let mut given = [Vector3::zeros(); 2];
    for k in 0..300 {
        m.step(dt, k as f64 * dt, k).unwrap();
        for c in 0..2 {
            given[c] += m.couplings[c].coupling.force_on_fluid * dt;
        }
    }
    let (f1, s1) = (fluid(&m), [momentum(&m.shells[0].shell), momentum(&m.shells[1].shell)]);
    // Round-off of 300 steps of sums over 160 fluid nodes and 9 shell nodes, as in
    // tests/coupling_fluid.rs: 1e-10 of the fluid's momentum.
    let tol = 1e-10 * f0.norm();
    for c in 0..2 {
        eprintln!(
            "coupling {c}: impulse on the fluid {:.6e} N s, shell momentum change {:.6e}",
            given[c].z,
            (s1[c] - s0[c]).z
        );
        // Not a vacuous balance: each coupling gave far more than the tolerance.
        assert!(given[c].norm() > 1e4 * tol, "coupling {c} gave only {}", given[c]);
        assert!((s1[c] - s0[c] + given[c]).norm() <= tol, "shell {c}: {} against {}", s1[c] - s0[c], -given[c]);
    }
    // The screen drags the fluid back (force on the fluid along -z), the wall holds it.
    assert!(given[0].z < 0.0 && given[1].z < 0.0, "{given:?}");
    assert!((f1 - f0 - given[0] - given[1]).norm() <= tol, "fluid: {} against {}", f1 - f0, given[0] + given[1]);
    let total = (f1 + s1[0] + s1[1]) - (f0 + s0[0] + s0[1]);
    assert!(total.norm() <= tol, "total momentum changed by {total}");
}

#[test]
fn outputs_carry_the_parts_names() {
    let text = scene_text().replace("end_time = 1.0e-3", "end_time = 1.0e-4");
    let scene = Scene::parse(&text, Path::new("two_parts.toml")).unwrap();
    // The named lists write back as they read.
    assert_eq!(Scene::parse(&scene.to_toml(), Path::new("again.toml")).unwrap(), scene);
    let out = run::run(&scene, None, false).unwrap();
    let h = &out.history;
    for c in
        ["screen_kinetic_energy [J]", "wall_kinetic_energy [J]", "screen_flow_force_z [N]", "wall_flow_stable_dt [s]"]
    {
        assert!(h.column(c).is_some(), "history lacks {c}: {:?}", h.columns);
    }
    // The sum where a sum means something: the total force on the fluid.
    let (a, b, t) = (
        h.column("screen_flow_force_z [N]").unwrap(),
        h.column("wall_flow_force_z [N]").unwrap(),
        h.column("total_coupling_force_z [N]").unwrap(),
    );
    for k in 0..t.len() {
        assert_eq!(t[k], a[k] + b[k]);
    }
    assert!(out.summary.column("screen_flow_outside_nodes [-]").is_some());
    // A stable-step diagnosis names the part it comes from.
    let model = Model::build(&scene).unwrap();
    let limits: Vec<String> = model.parts().iter().map(|p| p.limit_name()).collect();
    assert!(limits.iter().any(|l| l.contains("the shell \"screen\"'s")), "{limits:?}");
}

#[test]
fn bad_named_parts_are_refused() {
    let refused = |text: String, says: &[&str]| {
        let e = Scene::parse(&text, Path::new("bad.toml")).unwrap_err().to_string();
        for s in says {
            assert!(e.contains(s), "{e} lacks {s:?}");
        }
    };
    refused(scene_text().replace("shell = \"wall\"", "shell = \"walls\""), &["couplings[1].shell", "\"walls\""]);
    refused(scene_text().replace("name = \"wall\"", "name = \"screen\""), &["shells[1].name", "no other shell"]);
    refused(scene_text().replace("name = \"wall_flow\"", "name = \"wall flow\""), &["couplings[1].name", "letters"]);
    refused(
        scene_text().replace("porous = { thickness = 1.016e-4, a = 1599174.0, b = 480514.0 }", ""),
        &["couplings[0].porous", "(missing)"],
    );
    refused(scene_text().replace("a = 1599174.0", "a = -1.0"), &["couplings[0].porous.a"]);
    // One name space for the columns: a coupling named as a shell, a shell named `fluid`.
    refused(
        scene_text().replace("name = \"wall_flow\"", "name = \"wall\""),
        &["couplings[1].name", "no shell or cable"],
    );
    refused(
        scene_text().replace("name = \"wall\"", "name = \"fluid\"").replace("shell = \"wall\"", "shell = \"fluid\""),
        &["shells[1].name", "\"fluid\""],
    );
    // One coupling per shell (the predictor of the second would not see the first's impulse).
    refused(
        scene_text().replace("shell = \"wall\"", "shell = \"screen\""),
        &["couplings[1].shell", "one coupling per shell"],
    );
}

/// The example of spec/scene-format.md ("named parts") is a scene that parses and builds.
#[test]
fn the_documented_example_parses() {
    let doc = std::fs::read_to_string("spec/scene-format.md").unwrap();
    let at = doc.find("Example: a porous canopy and an impermeable vent module").expect("the example is documented");
    let block = doc[at..].split("```toml\n").nth(1).and_then(|b| b.split("```").next()).unwrap();
    let scene = Scene::parse(block, Path::new("scene-format.md")).unwrap();
    let m = Model::build(&scene).unwrap();
    assert_eq!(m.shells.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["canopy", "module"]);
    assert_eq!(m.couplings.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["canopy_flow", "module_flow"]);
}

/// One located set of pairs per step, shared by the automatic Δt, the forces and the history row
/// (a wall locates once more after the remap, its settle, C62); the bundled porous plate and a
/// wall, stepped as the run loop does.
#[test]
fn pairs_are_located_once_per_step() {
    let plate = std::fs::read_to_string("fixtures/scenes/porous_plate.toml").unwrap();
    let wall = plate
        .replace("law = { kind = \"porous\" }", "law = { kind = \"impermeable\" }")
        .replace("sides = \"two\"", "sides = \"one\"")
        .replace("reference = \"decay\"", "");
    for (text, per_step) in [(plate, 1), (wall, 2)] {
        let scene = Scene::parse(&text, Path::new("plate.toml")).unwrap();
        let mut m = scene.take_model().unwrap();
        let at_start = m.couplings[0].coupling.locations.get();
        // The build and its checks (stable steps, the initial row) share one location.
        assert_eq!(at_start, 1);
        let mut t = 0.0;
        for k in 0..20 {
            let dt = m.auto_dt(scene.run.safety);
            m.step(dt, t, k).unwrap();
            t += dt;
            m.history_row(t, dt);
        }
        assert_eq!(m.couplings[0].coupling.locations.get(), at_start + 20 * per_step);
    }
}

/// Two fabrics in the same fluid elements (C100): each explicit drag limit counts the other's
/// weights at the shared fluid nodes. Two identical coincident screens double every shared node's
/// weight W_i, which is what halving the fluid node masses does to one screen (1/m_r = 1/m_s +
/// Σ N_i W_i/m_i); with ρ and p halved together (powers of two: exact) the sound speed, the
/// fluid's frequency and the relative velocity stay, so the two limits agree. Counting only its
/// own pairs, each screen had the one-screen limit at the full density (checked larger).
#[test]
fn coincident_fabrics_share_the_fluid_mass_in_the_explicit_limit() {
    let fluid = |rho: f64, p: f64| {
        format!(
            r#"
[run]
end_time = 1.0e-3

[fluid]
grid = {{ lengths = [0.05, 0.05, 2.0], nx = 1, ny = 1, nz = 40 }}
boundaries = {{ x_min = "periodic", x_max = "periodic", y_min = "periodic", y_max = "periodic", z_min = "periodic", z_max = "periodic" }}
initial = {{ rho = {rho:?}, p = {p:?}, velocity = [0.0, 0.0, 2.0] }}
"#
        )
    };
    let coupling = |name: &str, shell: &str| {
        format!(
            r#"
[[couplings]]
name = "{name}"
shell = "{shell}"
porous = {{ thickness = 1.016e-4, a = 1599174.0, b = 480514.0 }}
"#
        )
    };
    let build = |t: &str| Scene::parse(t, Path::new("two.toml")).unwrap().take_model().unwrap();
    let (rho, p) = (1.29, 109673.04);
    let two = build(
        &(fluid(rho, p) + &plate("a", 0.8) + &plate("b", 0.8) + &coupling("a_flow", "a") + &coupling("b_flow", "b")),
    );
    let one = |rho: f64, p: f64| build(&(fluid(rho, p) + &plate("a", 0.8) + &coupling("a_flow", "a"))).coupling_dt();
    let (limits, light, alone) = (two.coupling_limits(), one(0.5 * rho, 0.5 * p), one(rho, p));
    eprintln!("two coincident screens: {limits:?} s; one in half the density {light:e} s; one alone {alone:e} s");
    // The same pairs and arithmetic but for the sums W_i + W_i' against 2 W_i: round-off.
    for l in &limits {
        assert!((l / light - 1.0).abs() < 1e-12, "{l} against {light}");
    }
    // Not vacuous: the shared fluid mass lowers the limit.
    assert!(alone > light * (1.0 + 1e-3), "{alone} against {light}");
}
