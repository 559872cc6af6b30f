//! Outputs written as a set (issue 11): a run killed while writing leaves the previous set as it
//! was; stale files of an earlier run (VTK frames, a fluid's fields.csv) go, files the program did
//! not write stay, and a user's file with an output's name is never overwritten.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");

fn run_in(cwd: &Path, scene: &Path, out: &str) -> (i32, String) {
    let o = Command::new(BIN).current_dir(cwd).arg("run").arg(scene).args(["--out", out, "--quiet"]).output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn abs(p: &str) -> std::path::PathBuf {
    std::fs::canonicalize(p).unwrap()
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> BTreeSet<String> {
    fn walk(d: &Path, pre: &str, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(d).unwrap() {
            let e = e.unwrap();
            let name = format!("{pre}{}", e.file_name().to_string_lossy());
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &format!("{name}/"), out);
            } else {
                out.insert(name);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, "", &mut out);
    out
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// The plate with a VTK frame every step: 13 frames (0..12) for 12 steps, then 4 for 3 steps.
fn plate(dir: &Path, steps: usize) -> std::path::PathBuf {
    let text = std::fs::read_to_string("fixtures/scenes/porous_plate.toml").unwrap();
    // A fixed step of 8 us (the bundled automatic one, 0.3 of the 25 us limit), `steps` of them.
    let text = text
        .replace("safety = 0.3", "dt = 8.0e-6")
        .replace("end_time = 1.0e-3 ", &format!("end_time = {:e} ", steps as f64 * 8.0e-6))
        .replace("[[couplings]]", "[output]\nvtk_every = 1\n\n[[couplings]]");
    let p = dir.join(format!("plate{steps}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn stale_files_go_user_files_stay() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    std::fs::create_dir(d.join("data")).unwrap();
    std::fs::write(d.join("data/keep.csv"), "a,b\n").unwrap();
    // `--out .`: the run's files beside the user's.
    let (code, err) = run_in(d, &plate(d, 12), ".");
    assert_eq!(code, 0, "{err}");
    let frames = |n: usize| -> Vec<String> {
        (0..n).flat_map(|k| [format!("vtk/fluid_{k:04}.vtk"), format!("vtk/plate_{k:04}.vtk")]).collect()
    };
    let first = files(d);
    for f in frames(13) {
        assert!(first.contains(&f), "{f} written");
    }
    // Fewer frames: 0004..0012 of the first run are removed, the user's files stay.
    let (code, err) = run_in(d, &plate(d, 3), ".");
    assert_eq!(code, 0, "{err}");
    // Exactly the user's files, the manifest and what it lists; the four new frames, no old one.
    let user = set(&["notes.txt", "data/keep.csv", "plate12.toml", "plate3.toml"]);
    let manifest: BTreeSet<String> = std::fs::read_to_string(d.join(".porous-fsi-manifest"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let mut expect: BTreeSet<String> = user.union(&manifest).cloned().collect();
    expect.insert(".porous-fsi-manifest".into());
    assert_eq!(files(d), expect);
    for f in frames(4).iter().chain(["history.csv".to_string(), "fields.csv".to_string()].iter()) {
        assert!(manifest.contains(f), "{f} written by the second run");
    }
    assert!(!manifest.iter().any(|f| f.contains("_0004")), "no frame of the first run left: {manifest:?}");
    assert_eq!(std::fs::read_to_string(d.join("notes.txt")).unwrap(), "mine");
    // A sheet run after it: the fluid's fields.csv, decay files and frames are stale and go.
    let (code, err) = run_in(d, &abs("fixtures/scenes/sheet_decay.toml"), ".");
    assert_eq!(code, 0, "{err}");
    let expect = set(&[
        ".porous-fsi-manifest",
        "history.csv",
        "summary.csv",
        "notes.txt",
        "data/keep.csv",
        "plate12.toml",
        "plate3.toml",
    ]);
    assert_eq!(files(d), expect);
}

/// A file named like an output that the program did not write is refused, untouched.
#[test]
fn user_file_with_an_output_name_is_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("history.csv"), "my own table\n").unwrap();
    let (code, err) = run_in(d, &abs("fixtures/scenes/sheet_decay.toml"), ".");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("history.csv") && err.contains("not written by porous-fsi"), "{err}");
    assert_eq!(std::fs::read_to_string(d.join("history.csv")).unwrap(), "my own table\n");
    assert_eq!(files(d), set(&["history.csv"]), "nothing else written");
}

/// A run killed while writing its set (a file-size limit: SIGXFSZ while fields.csv is written)
/// leaves the previous run's set exactly as it was; the next run cleans up after it.
#[test]
fn run_killed_mid_write_leaves_the_previous_set() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sheet = abs("fixtures/scenes/sheet_decay.toml");
    let (code, err) = run_in(d, &sheet, "out");
    assert_eq!(code, 0, "{err}");
    let before: Vec<(String, Vec<u8>)> = files(&d.join("out"))
        .into_iter()
        .map(|f| (f.clone(), std::fs::read(d.join("out").join(&f)).unwrap()))
        .collect();
    // fields.csv of Sod is about 30 kB; 8 kB is more than history.csv of Sod (4 kB) needs.
    let cmd =
        format!("ulimit -f 8; exec '{BIN}' run '{}' --out out --quiet", abs("fixtures/scenes/sod_x.toml").display());
    let o = Command::new("bash").current_dir(d).args(["-c", &cmd]).output().unwrap();
    assert_ne!(o.status.code(), Some(0), "the run must be killed: {}", String::from_utf8_lossy(&o.stderr));
    for (f, bytes) in &before {
        assert_eq!(&std::fs::read(d.join("out").join(f)).unwrap(), bytes, "{f} unchanged");
    }
    let now = files(&d.join("out"));
    assert!(!now.contains("fields.csv"), "no file of the killed run in place: {now:?}");
    let (code, err) = run_in(d, &sheet, "out");
    assert_eq!(code, 0, "{err}");
    assert_eq!(files(&d.join("out")), set(&[".porous-fsi-manifest", "history.csv", "summary.csv"]));
    // The same limit with SIGXFSZ ignored: the write fails (EFBIG) as on a full disk. Exit 4, the
    // previous set as it was, no staging directory left.
    let cmd = format!("trap '' XFSZ; {cmd}");
    let o = Command::new("bash").current_dir(d).args(["-c", &cmd]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(4), "{err}");
    assert!(err.contains("cannot write") && err.contains("fields.csv"), "{err}");
    assert_eq!(files(&d.join("out")), set(&[".porous-fsi-manifest", "history.csv", "summary.csv"]));
    for (f, bytes) in &before {
        assert_eq!(&std::fs::read(d.join("out").join(f)).unwrap(), bytes, "{f} unchanged");
    }
}
