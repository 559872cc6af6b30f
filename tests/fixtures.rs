//! The golden fixtures: every bundled scene with a golden directory reproduces its golden files
//! within their stored tolerances, and the golden files themselves agree with an independent
//! reference (so they were not merely copied from the output they check).

use porous_fsi::scene::Scene;
use porous_fsi::{run, verify};
use std::path::Path;

/// Runs `fixtures/scenes/NAME.toml` into a temporary directory and verifies both tables.
fn reproduces_golden(name: &str) {
    let scene = Scene::load(&Path::new("fixtures/scenes").join(format!("{name}.toml"))).unwrap();
    let out = run::run(&scene, None, false).unwrap();
    assert!(out.failure.is_none(), "{name}: {:?}", out.failure);
    let dir = tempfile::tempdir().unwrap();
    for (file, table) in [("history.csv", &out.history), ("summary.csv", &out.summary)] {
        let cand = dir.path().join(file);
        table.write(&cand).unwrap();
        let golden = Path::new("fixtures/golden").join(name).join(file);
        let report = verify::verify(&golden, &cand, None).unwrap();
        assert!(report.passed(), "{name}/{file}:\n{}", report.render());
    }
}

#[test]
fn every_golden_directory_has_a_scene_and_passes() {
    let mut n = 0;
    for entry in std::fs::read_dir("fixtures/golden").unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        for f in ["history.csv", "history.tol.csv", "summary.csv", "summary.tol.csv", "PROVENANCE.toml"] {
            assert!(dir.join(f).is_file(), "{name} lacks {f}");
        }
        reproduces_golden(&name);
        n += 1;
    }
    assert!(n >= 1, "no golden fixtures found");
}

/// The golden sheet decay against the closed form. The explicit drag is first order in Δt;
/// `tests/sheet_decay.rs` measures its largest velocity error at the golden Δt = 10 µs as 1.03 % of
/// v₀, so every golden row must be within 1.2× that (headroom for the longer run), and the closed
/// form column must equal one computed here, independently of `src/model/sheet.rs`.
#[test]
fn golden_sheet_decay_agrees_with_the_closed_form() {
    let mut r = csv::Reader::from_path("fixtures/golden/sheet_decay/history.csv").unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (v, ve, x, xe) =
        (col("velocity [m/s]"), col("exact_velocity [m/s]"), col("position [m]"), col("exact_position [m]"));
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let get = |rec: &csv::StringRecord, j: usize| rec[j].parse::<f64>().unwrap();
    let v0 = get(&rows[0], v);
    assert_eq!(v0, 2.7);
    for rec in &rows {
        assert!((get(rec, v) - get(rec, ve)).abs() <= 1.2 * 0.0103 * v0, "{rec:?}");
    }
    // Closed form computed here, independently of src/model/sheet.rs, at the last row:
    // alpha = a/rho_s, beta = b/rho_s (A and e cancel), u(t) = u0 e^{-at} / (1 + b u0 (1 - e^{-at}) / a).
    let (a, b) = (1599174.0 / 533.77, 480514.0 / 533.77);
    let last = rows.last().unwrap();
    let t = get(last, 0);
    let exact = v0 * (-a * t).exp() / (1.0 + b * v0 * (1.0 - (-a * t).exp()) / a);
    // Round-off of the closed form evaluated two ways.
    assert!((get(last, ve) - exact).abs() <= 1e-12 * v0, "{} vs {exact}", get(last, ve));
    // Distance travelled: first-order in time as well; 6 % is 1.2x the observed 4.6 % at the end.
    assert!((get(last, x) - get(last, xe)).abs() <= 0.06 * get(last, xe));
}

/// `fixtures/experimental/` holds exact copies of the shared data (same bytes), where it is present.
#[test]
fn experimental_fixtures_match_the_shared_data() {
    let shared = Path::new("../shared/data");
    if !shared.is_dir() {
        eprintln!("../shared/data not present: skipping the copy check");
        return;
    }
    let mut n = 0;
    for entry in std::fs::read_dir(shared).unwrap() {
        let src = entry.unwrap().path();
        let ours = Path::new("fixtures/experimental").join(src.file_name().unwrap());
        assert_eq!(
            std::fs::read(&src).unwrap(),
            std::fs::read(&ours).unwrap_or_default(),
            "{} differs from {}",
            ours.display(),
            src.display()
        );
        n += 1;
    }
    assert!(n >= 5);
}

/// The golden membrane against the literature's Hencky constant K = 0.6535 (ν = 0.3), not our own
/// shooting solution: the centre deflection is within 1 % (the mesh error of this 256-element disc
/// is 0.3 %, tests/shell_hencky.rs).
#[test]
fn golden_membrane_agrees_with_hencky() {
    let mut r = csv::Reader::from_path("fixtures/golden/membrane_pressure/summary.csv").unwrap();
    let h = r.headers().unwrap().clone();
    let row = r.records().next().unwrap().unwrap();
    let w = row[h.iter().position(|c| c == "membrane_centre_deflection [m]").unwrap()].parse::<f64>().unwrap();
    let (a, q, e, t) = (0.5_f64, 300.0, 0.4309e9, 1.016e-4);
    let w0 = 0.6535 * a * (q * a / (e * t)).cbrt();
    assert!((w / w0 - 1.0).abs() < 0.01, "{w} vs {w0}");
}

/// The golden Sod tube against the exact Riemann solution, whose star state is first checked
/// against Toro's published values (Table 4.2, test 1: p* = 0.30313, u* = 0.92745,
/// ρ*_L = 0.42632, ρ*_R = 0.26557): an L1 density error below 5e-3 at 200 cells.
#[test]
fn golden_sod_agrees_with_the_exact_solution() {
    use porous_fsi::fluid::exact::{Primitive, RiemannSolution};
    let ex =
        RiemannSolution::solve(Primitive { rho: 1.0, u: 0.0, p: 1.0 }, Primitive { rho: 0.125, u: 0.0, p: 0.1 }, 1.4)
            .unwrap();
    // Toro prints five digits.
    for (ours, toro) in
        [(ex.p_star, 0.30313), (ex.u_star, 0.92745), (ex.rho_star_left, 0.42632), (ex.rho_star_right, 0.26557)]
    {
        assert!((ours - toro).abs() < 1e-5, "{ours} vs Toro's {toro}");
    }
    let mut r = csv::Reader::from_path("fixtures/golden/sod_x/summary.csv").unwrap();
    let h = r.headers().unwrap().clone();
    let row = r.records().next().unwrap().unwrap();
    let l1 = row[h.iter().position(|c| c == "riemann_l1_density [kg/m^3]").unwrap()].parse::<f64>().unwrap();
    // A second-order MUSCL scheme at 200 cells: a few 1e-3 (first-order upwind: about 1e-2).
    assert!(l1 < 5e-3, "{l1}");
    // The tube is closed and Euler conserves energy: with the default remap (C30) the golden's
    // total energy is constant to round-off (the old remap lost 4.9e-4 of it).
    let de = row[h.iter().position(|c| c == "fluid_energy_change_relative [-]").unwrap()].parse::<f64>().unwrap();
    assert!(de.abs() < 1e-12, "{de}");
}

/// The golden porous plate against the closed form of a free sheet, computed here (not by
/// src/model/sheet.rs): every row within 1 % of v₀ (observed 0.8 %, the explicit drag's first-order
/// error at Δt = 8 µs).
#[test]
fn golden_porous_plate_agrees_with_the_closed_form() {
    let mut r = csv::Reader::from_path("fixtures/golden/porous_plate/history.csv").unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (t, v) = (col("time [s]"), col("plate_flow_structure_normal_velocity [m/s]"));
    let (alpha, beta) = (1599174.0 / 533.77, 480514.0 / 533.77);
    let mut n = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        let (t, v) = (rec[t].parse::<f64>().unwrap(), rec[v].parse::<f64>().unwrap());
        let g = (1.0 - (-alpha * t).exp()) / alpha;
        let exact = 2.7 * (-alpha * t).exp() / (1.0 + beta * 2.7 * g);
        assert!((v - exact).abs() < 0.01 * 2.7, "t = {t}: {v} vs {exact}");
        n += 1;
    }
    assert!(n > 100);
}
