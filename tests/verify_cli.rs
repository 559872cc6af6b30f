//! `porous-fsi verify GOLDEN CANDIDATE`: equal files pass, a value just past its tolerance fails
//! and is named, structural differences fail clearly, NaN always fails, bad input exits 2.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");

const GOLDEN: &str = "time [s],velocity [m/s],scheme\n0,2.7,donor\n0.001,1.5,donor\n0.002,1.0,donor\n";
const TOL: &str = "column,abs,rel,reason\n\
    time [s],0,1e-12,round-off of t = n dt\n\
    velocity [m/s],1e-3,0.01,test tolerance: 1e-3 m/s + 1 %\n\
    *,0,0,text columns match exactly\n";

fn setup(candidate: &str) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("golden.csv"), GOLDEN).unwrap();
    std::fs::write(dir.path().join("golden.tol.csv"), TOL).unwrap();
    std::fs::write(dir.path().join("cand.csv"), candidate).unwrap();
    let o = run(dir.path());
    (dir, o)
}

fn run(dir: &Path) -> std::process::Output {
    Command::new(BIN).arg("verify").arg(dir.join("golden.csv")).arg(dir.join("cand.csv")).output().unwrap()
}

fn text(o: &std::process::Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn equal_files_pass() {
    let (_d, o) = setup(GOLDEN);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("PASS"));
}

#[test]
fn value_inside_tolerance_passes_and_just_past_fails_named() {
    // Allowed at 1.5: 1e-3 + 0.01·1.5 = 0.016.
    let (_d, o) = setup(&GOLDEN.replace("0.001,1.5,", "0.001,1.5159,"));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (_d, o) = setup(&GOLDEN.replace("0.001,1.5,", "0.001,1.5161,"));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("velocity [m/s]")
            && t.contains("FAIL (1 rows)")
            && t.contains("row 2: golden 1.5, candidate 1.5161"),
        "{t}"
    );
}

#[test]
fn nan_always_fails() {
    let (_d, o) = setup(&GOLDEN.replace("0.002,1.0,", "0.002,NaN,"));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("candidate NaN"));
}

#[test]
fn text_cells_must_match() {
    let (_d, o) = setup(&GOLDEN.replacen("donor", "van_leer", 1));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("scheme"));
}

#[test]
fn missing_column_or_row_fails_clearly() {
    let (_d, o) = setup("time [s],scheme\n0,donor\n0.001,donor\n0.002,donor\n");
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("column \"velocity [m/s]\" is missing from the candidate"), "{}", text(&o));
    let (_d, o) = setup("time [s],velocity [m/s],scheme\n0,2.7,donor\n0.001,1.5,donor\n");
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("golden has 3 data rows, candidate 2"), "{}", text(&o));
}

#[test]
fn unreadable_input_exits_2() {
    let (d, _) = setup(GOLDEN);
    std::fs::remove_file(d.path().join("cand.csv")).unwrap();
    let o = run(d.path());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("cand.csv"));
    // A tolerance without its reason is refused too.
    std::fs::write(d.path().join("cand.csv"), GOLDEN).unwrap();
    std::fs::write(d.path().join("golden.tol.csv"), "column,abs,rel,reason\n*,0,0,\n").unwrap();
    let o = run(d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("no reason"), "{}", text(&o));
    std::fs::remove_file(d.path().join("golden.tol.csv")).unwrap();
    let o = run(d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("golden.tol.csv"), "{}", text(&o));
}

/// A limit that does not exist is written as `inf`: equal infinities match, an infinity against a
/// number does not.
#[test]
fn equal_infinities_match() {
    let golden = "time [s],limit [s]\n0,inf\n1,inf\n";
    let (_d, o) = setup_with(golden, golden);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (_d, o) = setup_with(golden, "time [s],limit [s]\n0,inf\n1,5\n");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}

fn setup_with(golden: &str, candidate: &str) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("golden.csv"), golden).unwrap();
    std::fs::write(dir.path().join("golden.tol.csv"), "column,abs,rel,reason\n*,0,1e-12,round-off\n").unwrap();
    std::fs::write(dir.path().join("cand.csv"), candidate).unwrap();
    let o = run(dir.path());
    (dir, o)
}
