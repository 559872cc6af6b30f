//! A fixed corpus of bad scenes, each a mutation of a bundled one (issue 11): every one is refused
//! before any work, with exit code 2, the key it concerns named in the message, no panic, and no
//! output directory created. The binary is run as a user would.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");

fn scene(name: &str) -> String {
    std::fs::read_to_string(Path::new("fixtures/scenes").join(format!("{name}.toml"))).unwrap()
}

/// Runs scene text with extra environment; returns (exit code, stderr, output written).
fn run_env(text: &[u8], env: &[(&str, &str)]) -> (i32, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad_scene.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let mut cmd = Command::new(BIN);
    cmd.arg("run").arg(&path).arg("--out").arg(&out).arg("--quiet");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned(), out.exists())
}

/// One mutation: scene, text replaced (must occur), replacement, fragments the message must hold.
struct Case {
    scene: &'static str,
    from: &'static str,
    to: &'static str,
    says: &'static [&'static str],
}

const fn case(scene: &'static str, from: &'static str, to: &'static str, says: &'static [&'static str]) -> Case {
    Case { scene, from, to, says }
}

const CASES: &[Case] = &[
    // Extra (or missing) array elements: refused, never dropped.
    case("sod_x", "lengths = [1.0, 0.005, 0.005]", "lengths = [1, 0.005, 0.005, 1]", &["`fluid.grid.lengths`", "4 elements", "exactly 3"]),
    case("sod_x", "lengths = [1.0, 0.005, 0.005]", "lengths = [1, 0.005]", &["`fluid.grid.lengths`", "exactly 3"]),
    case("porous_plate", "velocity = [0.0, 0.0, 2.7]", "velocity = [0, 0, 0, 7]", &["`shells[0].velocity`", "exactly 3"]),
    case("porous_plate", "offset = [0.0, 0.0, 1.0]", "offset = [0, 0, 1, 2]", &["`shells[0].offset`", "exactly 3"]),
    case("membrane_pressure", "probe = [0.0, 0.0, 0.0]", "probe = [0, 0, 0, 0]", &["`shells[0].probe`", "exactly 3"]),
    case("membrane_pressure", "probe = [0.0, 0.0, 0.0]", "probe = [nan, 0, 0]", &["`shells[0].probe[0]`", "NaN", "finite"]),
    case("sod_x", "min = [0.5, -inf, -inf]", "min = [0.5, -inf, -inf, 3]", &["`fluid.regions[0].min`", "exactly 3"]),
    case("sod_x", "min = [0.5, -inf, -inf]", "min = [nan, -inf, -inf]", &["`fluid.regions[0].min[0]`", "NaN"]),
    case("sheet_decay", "a = 1599174.0         # kg m^-3 s^-1 (the paper prints kg m^-2 s^-1; see spec/closures.md)\nb = 480514.0          # kg m^-4 (the paper prints kg m^-3)", "fit_points = [[1, 100, 3], [2, 300]]", &["`porous.fit_points[0]`", "exactly 2"]),
    // Misleading messages of the parse stage.
    case("sheet_decay", "area = 1.0 ", "area = 1.0\narea = 2.0 ", &["`sheet.area`", "given twice"]),
    case("membrane_pressure", "n = 8, m = 6 }", "n = 8, m = 6, q = 1 }", &["`shells[0].mesh.q`", "unknown key", "radius, n, m"]),
    case("membrane_pressure", "mesh = { kind = \"disc\", radius = 0.5, n = 8, m = 6 }", "mesh = \"disc\"", &["`shells[0].mesh`", "\"rectangle\"", "\"disc\""]),
    case("sod_x", "advection = \"van_leer\"", "advection = 2", &["`fluid.advection`", "\"donor\"", "\"van_leer\""]),
    case("sod_x", "nx = 200", "nx = -1", &["`fluid.grid.nx` = -1:", "whole number"]),
    case("sod_x", "nx = 200", "nx = 99999999999999999999999", &["line ", "`fluid.grid.nx`", "out of range"]),
    case("sheet_decay", "area = 1.0 ", "area = 1e308 ", &["`sheet.area` = 1e308", "finite and > 0"]),
    case("sheet_decay", "area = 1.0 ", "area = 1e400 ", &["`sheet.area` = 1e400", "overflows"]),
    case("membrane_pressure", "dofs = \"pinned\"", "dofs = \"pinned\"\ncolour = 1", &["`shells[0].fix[0].colour`", "unknown key"]),
    case("sheet_decay", "[scene]", "[output]\nmax_bytes = -1\n[scene]", &["`output.max_bytes` = -1"]),
    // Bad initial states are bad input (exit 2), not an unstable run.
    case("sod_x", "p = 1.0", "p = 1e308", &["`fluid.initial`", "p = inf", "p > 0"]),
    case("acoustic_wave", "amplitude = 10.967304", "amplitude = 1e9", &["`fluid.perturbations`", "p > 0"]),
    // Step counts estimated before the run, for the automatic Δt too.
    case("sod_x", "end_time = 0.2", "end_time = 1e9", &["`run.end_time` = 1e9 s", "steps at the automatic step", "run.max_steps"]),
    case("sod_x", "safety = 0.5 ", "safety = 1e-300 ", &["`run.end_time`", "run.safety = 1e-300", "run.max_steps"]),
    case("sod_x", "history_every = 10", "history_every = 10\nmax_steps = 5", &["`run.end_time`", "run.max_steps = 5"]),
    case("sheet_decay", "dt = 1.0e-5 ", "dt = 1.0e-5\nmax_steps = 5 ", &["`run.dt`", "run.max_steps = 5"]),
    case("sheet_decay", "end_time = 2.0e-3 ", "end_time = 1e9 ", &["`run.dt`", "run.max_steps"]),
    // Output size bounded before the run.
    case("sheet_decay", "dt = 1.0e-5 ", "dt = 1.0e-10\nmax_steps = 100000000 ", &["`run.history_every`", "output.max_bytes"]),
    // Memory estimated before any allocation.
    case("sod_x", "nx = 200", "nx = 1000\nny = 1000\nnz = 50", &["`fluid.grid`", "50000000 elements", "GB", "memory available"]),
];

#[test]
fn every_bad_scene_is_refused_before_any_work() {
    let mut n = 0;
    for c in CASES {
        let text = scene(c.scene);
        assert!(text.contains(c.from), "{}: the corpus expects {:?} in the bundled scene", c.scene, c.from);
        // Under a set limit, so that the 50M-cell grid is refused on any machine (the real
        // machine's figure is checked in tests/hardening_budget.rs).
        let (code, err, wrote) =
            run_env(text.replacen(c.from, c.to, 1).as_bytes(), &[("POROUS_FSI_MEMORY_LIMIT", "8e9")]);
        let what = format!("{} with {:?}", c.scene, c.to);
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert_eq!(code, 2, "{what}: {err}");
        assert!(!wrote, "{what}: nothing may be written");
        assert!(err.contains("bad_scene.toml"), "{what}: the file is named: {err}");
        for s in c.says {
            assert!(err.contains(s), "{what}: message lacks {s:?}:\n{err}");
        }
        n += 1;
    }
    assert!(n >= 25, "{n} cases");
}

/// An implicit sheet with end_time = 1e9 would run 10⁷ steps and write a 943 MB history before
/// this change; it is refused at once by the step estimate.
#[test]
fn implicit_sheet_over_a_huge_span_is_refused() {
    let text = scene("sheet_decay")
        .replace("dt = 1.0e-5 ", "")
        .replace("end_time = 2.0e-3 ", "end_time = 1e9 ")
        .replace("drag_update = \"explicit\"", "drag_update = \"implicit\"");
    let (code, err, wrote) = run_env(text.as_bytes(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(!wrote);
    assert!(err.contains("`run.end_time` = 1e9 s") && err.contains("run.max_steps = 10000000"), "{err}");
}

/// Invalid UTF-8 and a grid beyond a (set) memory limit: named with line and estimate.
#[test]
fn encoding_and_memory_limit() {
    let mut bytes = scene("sheet_decay").into_bytes();
    bytes.extend_from_slice(b"\n# caf\xe9\n");
    let (code, err, wrote) = run_env(&bytes, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(!wrote);
    assert!(err.contains("line 24, column 6") && err.contains("UTF-8") && err.contains("0xe9"), "{err}");
    // 10⁷ cells under a 2 GB limit: about 2.5 GB estimated (250 B per element since issue 13's
    // second round), refused before allocating.
    let text = scene("sod_x").replace("nx = 200", "nx = 1000\nny = 100\nnz = 100");
    let (code, err, wrote) = run_env(text.as_bytes(), &[("POROUS_FSI_MEMORY_LIMIT", "2e9")]);
    assert_eq!(code, 2, "{err}");
    assert!(!wrote);
    assert!(
        err.contains("`fluid.grid`") && err.contains("2.50 GB") && err.contains("POROUS_FSI_MEMORY_LIMIT"),
        "{err}"
    );
    // A 3000 x 3000 shell under 1 GB.
    let text = scene("membrane_pressure")
        .replace(
            "mesh = { kind = \"disc\", radius = 0.5, n = 8, m = 6 }",
            "mesh = { kind = \"rectangle\", lx = 1, ly = 1, nx = 3000, ny = 3000 }",
        )
        .replace("reference = \"hencky\"", "");
    let (code, err, wrote) = run_env(text.as_bytes(), &[("POROUS_FSI_MEMORY_LIMIT", "1e9")]);
    assert_eq!(code, 2, "{err}");
    assert!(!wrote);
    assert!(err.contains("`shells[0].mesh`") && err.contains("9000000 elements") && err.contains("GB"), "{err}");
}

/// Sod's automatic step shrinks as the shock forms: estimated 95 steps, taken 226. With
/// `max_steps = 150` the estimate passes, the run reaches the limit and stops like a refused scene:
/// exit 2, the file and `run.max_steps` named, nothing written.
#[test]
fn max_steps_reached_during_the_run_is_refused_like_up_front() {
    let text = scene("sod_x").replace("history_every = 10", "history_every = 10\nmax_steps = 150");
    let (code, err, wrote) = run_env(text.as_bytes(), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(!wrote, "nothing written");
    assert!(
        err.contains("bad_scene.toml") && err.contains("`run.max_steps` = 150") && err.contains("nothing was written"),
        "{err}"
    );
}
