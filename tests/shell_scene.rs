//! The bundled membrane scene end to end through the binary: a shell-only scene builds a shell and
//! nothing else, meets Hencky's solution, never steps past the element estimate, and writes a PNG
//! profile and VTK frames that read back.

use porous_fsi::run;
use porous_fsi::scene::Scene;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");
const SCENE: &str = "fixtures/scenes/membrane_pressure.toml";

#[test]
fn a_shell_scene_builds_only_a_shell() {
    let scene = Scene::load(Path::new(SCENE)).unwrap();
    let model = run::Model::build(&scene).unwrap();
    let names: Vec<&str> = model.parts().iter().map(|p| p.name()).collect();
    assert!(model.couplings.is_empty());
    assert_eq!(names, ["membrane"]);
}

#[test]
fn membrane_scene_runs_against_hencky() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("membrane");
    let o = Command::new(BIN).arg("run").arg(SCENE).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let row = r.records().next().unwrap().unwrap();
    let get = |name: &str| row[h.iter().position(|c| c == name).unwrap()].parse::<f64>().unwrap();
    let err = get("membrane_hencky_error_relative [-]");
    eprintln!(
        "centre {:.6} m, Hencky {:.6} m, error {:+.3} %",
        get("membrane_centre_deflection [m]"),
        get("membrane_hencky_deflection [m]"),
        100.0 * err
    );
    // The band for Hencky's solution.
    assert!(err.abs() < 0.03, "{err}");
    assert!(get("membrane_hourglass_over_internal [-]") < 0.1);

    // The automatic step never exceeds the element estimate of its step.
    let mut r = csv::Reader::from_path(out.join("history.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let (dt, est) =
        (h.iter().position(|c| c == "dt [s]").unwrap(), h.iter().position(|c| c == "membrane_stable_dt [s]").unwrap());
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    for w in rows.windows(2) {
        // dt of a row was chosen from the estimate at the start of its step: the previous row's.
        let (d, e) = (w[1][dt].parse::<f64>().unwrap(), w[0][est].parse::<f64>().unwrap());
        assert!(d <= e * (1.0 + 1e-12), "dt {d} above the estimate {e}");
    }

    let png = std::fs::read(out.join("membrane_profile.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let profile = std::fs::read_to_string(out.join("membrane_profile.csv")).unwrap();
    assert!(profile.starts_with("radius [m],deflection [m],hencky_deflection [m]"));
    let frames: Vec<_> = std::fs::read_dir(out.join("vtk")).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(frames.len() >= 2, "{frames:?}");
    for f in &frames {
        vtkio::Vtk::import(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}

/// Bad shell sections are refused with the key named and exit code 2.
#[test]
fn bad_shell_sections_are_refused() {
    let text = std::fs::read_to_string(SCENE).unwrap();
    for (bad, fragment) in [
        (text.replace("n = 8, m = 6", "n = 7, m = 6"), "`shells[0].mesh.n` = 7"),
        (text.replace("poisson_ratio = 0.3 ", "poisson_ratio = 0.7 "), "`shells[0].material.poisson_ratio` = 0.7"),
        (text.replace("points = 1 ", "points = 9 "), "`shells[0].points` = 9"),
        (text.replace("points = 1 ", "drill_stiffness = -1\npoints = 1 "), "`shells[0].drill_stiffness` = -1"),
        (text.replace("kind = \"disc\"", "kind = \"sphere\""), "sphere"),
        (
            text.replace("boundary = true", "boundary = true\nmin = [0, 0, 0]\nmax = [1, 1, 1]"),
            "either boundary = true or a box",
        ),
        (
            text.replace("boundary = true", "min = [5, 5, 5]\nmax = [6, 6, 6]").replace("reference = \"hencky\"", ""),
            "`shells[0].fix[0]` = a selection with no node",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("bad.toml");
        std::fs::write(&scene, bad).unwrap();
        let o = Command::new(BIN).arg("run").arg(&scene).arg("--out").arg(dir.path().join("out")).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(fragment), "lacks {fragment:?}: {err}");
        assert!(!dir.path().join("out").exists());
    }
}
