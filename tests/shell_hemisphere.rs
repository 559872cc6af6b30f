//! The bundled pressurised hemisphere (`fixtures/scenes/hemisphere_pressure.toml`): run, its VTK
//! series read back (vtkio's parser, as ParaView would), at rest, little hourglass energy, and the
//! pressurised sphere's membrane solution away from nothing (the rim is on the symmetry plane,
//! so the closed-form state holds everywhere): ΔR = p R² (1 − ν) / (2 E h). And the bundled
//! slack fabric (`fabric_wrinkle.toml`) read back the same way.

use std::process::Command;
use vtkio::model::{Attribute, DataSet, Piece, Vtk};

const BIN: &str = env!("CARGO_BIN_EXE_porous-fsi");
const SCENE: &str = "fixtures/scenes/hemisphere_pressure.toml";

fn point_field(p: &vtkio::model::UnstructuredGridPiece, name: &str) -> Vec<f64> {
    p.data
        .point
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(d.data.clone().cast_into::<f64>().unwrap()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no point field {name}"))
}

fn cell_field(p: &vtkio::model::UnstructuredGridPiece, name: &str) -> Vec<f64> {
    p.data
        .cell
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(d.data.clone().cast_into::<f64>().unwrap()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no cell field {name}"))
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
}

#[test]
fn pressurised_hemisphere_comes_to_rest_in_its_vtk_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = Command::new(BIN).arg("run").arg(SCENE).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut frames: Vec<_> = std::fs::read_dir(out.join("vtk")).unwrap().map(|e| e.unwrap().path()).collect();
    frames.sort();
    assert!(frames.len() >= 3, "{frames:?}");
    let (r, p, e, nu, h) = (0.5, 300.0, 0.4309e9, 0.3, 1.016e-4);
    let dr = p * r * r * (1.0 - nu) / (2.0 * e * h);
    let mut last = (0.0, 0.0, 0.0);
    for f in &frames {
        let vtk = Vtk::import(f).unwrap();
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an unstructured grid") };
        let Piece::Inline(pc) = &pieces[0] else { panic!("inline piece") };
        let x = pc.points.clone().cast_into::<f64>().unwrap();
        let (u, v) = (point_field(pc, "displacement"), point_field(pc, "velocity"));
        let n = x.len() / 3;
        // Radial growth of every node (positions are the current ones: x − u is the reference).
        let (mut sum, mut worst, mut vmax) = (0.0, 0.0f64, 0.0f64);
        for i in 0..n {
            let c: [f64; 3] = std::array::from_fn(|k| x[3 * i + k]);
            let x0: [f64; 3] = std::array::from_fn(|k| c[k] - u[3 * i + k]);
            let r0 = x0.iter().map(|a| a * a).sum::<f64>().sqrt();
            let g = (0..3).map(|k| u[3 * i + k] * x0[k] / r0).sum::<f64>();
            sum += g;
            worst = worst.max((g / dr - 1.0).abs());
            vmax = vmax.max((0..3).map(|k| v[3 * i + k].powi(2)).sum::<f64>().sqrt());
        }
        last = (sum / n as f64 / dr - 1.0, worst, vmax);
    }
    let (mean, worst, vmax) = last;
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let ke = column(&history, "hemisphere_kinetic_energy [J]");
    let peak = ke.iter().cloned().fold(0.0, f64::max);
    let rest = ke.last().unwrap() / peak;
    let hg = column(&summary, "hemisphere_hourglass_over_internal [-]")[0];
    let pole = column(&summary, "hemisphere_probe_uz [m]")[0];
    eprintln!(
        "hemisphere 768 elements, {} frames: pole {pole:.5e} m against {dr:.5e} ({:+.2} %), mean radial growth {:+.2} %, \
         worst node {:.2} %, last frame max |v| {vmax:.1e} m/s, kinetic/peak {rest:.1e}, hourglass/internal {hg:.1e}",
        frames.len(),
        100.0 * (pole / dr - 1.0),
        100.0 * mean,
        100.0 * worst
    );
    // The rest criterion and hourglass bound.
    assert!(rest < 1e-10, "kinetic energy {rest:e} of its peak");
    assert!(hg < 1e-2, "hourglass {hg:e} of internal");
    // Second order in the element size: −3.3 % on the 192-element mesh (n = 8), so ≈ 0.8 % expected
    // on 768; gated at 1 %.
    assert!((pole / dr - 1.0).abs() < 0.01, "pole {pole} against {dr}");
    assert!(mean.abs() < 0.01, "mean radial growth {mean}");
    // The O-grid's corner elements are the most distorted: every node within 5 %.
    assert!(worst < 0.05, "worst node {worst}");
}

/// The fabric square pushed in its plane (C50) as a scene: bounded, at rest, its stress the load's.
#[test]
fn pushed_fabric_scene_is_bounded_in_its_vtk_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = Command::new(BIN)
        .arg("run")
        .arg("fixtures/scenes/fabric_wrinkle.toml")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut frames: Vec<_> = std::fs::read_dir(out.join("vtk")).unwrap().map(|e| e.unwrap().path()).collect();
    frames.sort();
    let (e, h, f, w) = (0.4309e9, 1.016e-4, 10.0, 1.0);
    // The contraction on the residual stiffness alone: F L / (0.01 E h W), L = W = 1 m.
    let statics = f / (porous_fsi::shell::material::FABRIC_RESIDUAL * e * h * w);
    let (mut umax, mut sxx) = (0.0f64, 0.0);
    for fr in &frames {
        let vtk = Vtk::import(fr).unwrap();
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an unstructured grid") };
        let Piece::Inline(pc) = &pieces[0] else { panic!("inline piece") };
        let u = point_field(pc, "displacement");
        umax = umax.max(u.chunks(3).map(|c| c.iter().map(|a| a * a).sum::<f64>().sqrt()).fold(0.0, f64::max));
        let s = cell_field(pc, "membrane_stress_local");
        sxx = s.chunks(3).map(|c| c[0]).sum::<f64>() / (s.len() / 3) as f64;
    }
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let ke = column(&history, "fabric_kinetic_energy [J]");
    let rest = ke.last().unwrap() / ke.iter().cloned().fold(0.0, f64::max);
    let hg =
        column(&std::fs::read_to_string(out.join("summary.csv")).unwrap(), "fabric_hourglass_over_internal [-]")[0];
    eprintln!(
        "fabric_wrinkle, {} frames: largest displacement {umax:.4e} m (residual-stiffness statics {statics:.4e} m), \
         mean sigma_xx {sxx:.4e} Pa against -F/(W h) = {:.4e} Pa, kinetic/peak {rest:.1e}, hourglass/internal {hg:.3}",
        frames.len(),
        -f / (w * h)
    );
    // Bounded: a step load overshoots its static deflection at most twice; the slack state is
    // there: far beyond the elastic contraction F L/(E h W) = statics/100.
    assert!(umax < 2.0 * statics && umax > 0.5 * statics, "{umax} against {statics}");
    // Equilibrium of every column of elements: mean σxx is the load over the section; the frames
    // turn by < 1e-3 rad (1e-6 in the stress), the clamp's shear aside: 1 %.
    assert!((sxx / (-f / (w * h)) - 1.0).abs() < 0.01, "mean sigma_xx {sxx}");
    // Brought to rest by its damping (8e-20 measured); 1e-10 as for the discs.
    assert!(rest < 1e-10, "kinetic energy {rest:e} of its peak");
}

/// What a library run of the hemisphere ends with.
struct Rest {
    /// Kinetic energy over its peak at the end.
    rest: f64,
    /// Share of the kinetic energy at the end in the nodal rotations.
    rotational: f64,
    hourglass_over_internal: f64,
    steps: usize,
}

/// The hemisphere of the scene built by the library (768 elements, rim on z = 0, pole held
/// sideways, 300 Pa ramped over 0.05 s, damping 400 s⁻¹) as a membrane (one thickness point), with
/// the drilling tie C44 of stiffness `tie` (0: the drilling constraint C42 instead), run to `end` s;
/// prints the kinetic energy split (translation normal / tangential to the sphere, rotation) every
/// 0.1 s.
fn membrane_hemisphere(tie: f64, end: f64) -> Rest {
    use porous_fsi::shell::{Material, Mesh, Shell};
    let mat = Material { young: 0.4309e9, poisson: 0.3, density: 533.77, no_compression: false };
    let mut s = Shell::new(Mesh::hemisphere(0.5, 16, 8), mat, 1.016e-4, 1, 0.05);
    s.drill_constraint = tie == 0.0;
    s.drill_stiffness = tie;
    s.damping = 400.0;
    for i in s.mesh.select(|p| p.z.abs() < 1e-6) {
        s.fixity[i] = [false, false, true, true, true, false];
    }
    for i in s.mesh.select(|p| p.x.abs() < 1e-6 && p.y.abs() < 1e-6 && p.z > 0.49) {
        s.fixity[i][0] = true;
        s.fixity[i][1] = true;
    }
    let (mut t, mut next, mut peak, mut k) = (0.0, 0.1, 0.0f64, 0usize);
    let mut rotational = 0.0;
    while t < end {
        let ramp = (t / 0.05).min(1.0);
        s.pressure = 300.0 * 0.5 * (1.0 - (std::f64::consts::PI * ramp).cos());
        let dt = 0.9 * s.stable_dt();
        s.step(dt);
        s.check_state(k).unwrap();
        k += 1;
        t += dt;
        peak = peak.max(s.energy_n.kinetic);
        if t >= next || t >= end {
            next += 0.1;
            let (mut tn, mut tt, mut rot) = (0.0, 0.0, 0.0);
            for n in 0..s.x.len() {
                let vn = s.v[n].dot(&s.x[n].normalize());
                tn += 0.5 * s.mass[n] * vn * vn;
                tt += 0.5 * s.mass[n] * (s.v[n].norm_squared() - vn * vn);
                rot += 0.5 * s.inertia[n] * s.w[n].norm_squared();
            }
            rotational = rot / (tn + tt + rot).max(1e-300);
            eprintln!(
                "  t {t:.2} s: kinetic/peak {:.2e} (translation normal {:.1e}, tangential {:.1e}, rotation {:.1e}), hourglass/internal {:.1e}",
                s.energy_n.kinetic / peak,
                tn / peak,
                tt / peak,
                rot / peak,
                s.energy.hourglass / s.energy.internal
            );
        }
    }
    Rest {
        rest: s.energy_n.kinetic / peak,
        rotational,
        hourglass_over_internal: s.energy.hourglass / s.energy.internal,
        steps: k,
    }
}

/// The pressurised hemisphere as a pure membrane with the scene's default drilling tie (C53)
/// comes to rest: the creep of the rotations seen with the drilling constraint is gone (25 s).
#[test]
fn membrane_hemisphere_comes_to_rest_with_the_drilling_tie() {
    eprintln!("membrane hemisphere, drilling tie (gamma = 1):");
    let r = membrane_hemisphere(1.0, 0.5);
    eprintln!("  {} steps", r.steps);
    // The rest criterion (measured 3e-19: round-off) and hourglass bound (1.3e-6).
    assert!(r.rest < 1e-10, "kinetic energy {:e} of its peak", r.rest);
    assert!(r.hourglass_over_internal < 1e-2, "hourglass {:e} of internal", r.hourglass_over_internal);
}

/// The cause of the membrane's creep with the drilling constraint C42 (spec/shell.md): what is
/// left of the kinetic energy is in the nodal rotations (translation 1e-4 of it), and it decays
/// slowly. 25 s: `cargo test --release --test shell_hemisphere -- --ignored --nocapture membrane_hemisphere_creeps`.
#[test]
#[ignore]
fn membrane_hemisphere_creeps_with_the_drilling_constraint() {
    eprintln!("membrane hemisphere, drilling constraint:");
    let r = membrane_hemisphere(0.0, 0.5);
    // Measured at 0.5 s: 2.4e-6 of the peak, 99.99 % of it rotational.
    assert!(r.rest > 1e-8 && r.rotational > 0.99, "kinetic {:e} of its peak, {} rotational", r.rest, r.rotational);
}
