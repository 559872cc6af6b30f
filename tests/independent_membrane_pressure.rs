//! The golden `membrane_pressure` recomputed from spec/ alone (spec/shell.md, "Written out for the
//! goldens" and "Outputs"; closures C8, C12, C13, C42, C44, C51, C52, C53), with no code of the crate: every
//! column of history.csv and summary.csv, cell by cell, within the golden's own tolerance files.
//! No reduction: the whole 256-element disc, one thickness point.

mod independent_common;
use independent_common::shell::{disc, free_edge, Shell, V3};
use independent_common::{arr, columns, compare, named, num, scene, SHELL_QUANTITIES, TIME_COLUMNS};

/// Hencky's K by shooting on the Föppl membrane (spec/shell.md), a = E h = q = 1.
fn hencky_constant(nu: f64) -> f64 {
    let c = 1.0 - nu * nu;
    let rhs = |r: f64, u: f64, nr: f64| {
        let phi = r / (2.0 * nr);
        let eth = u / r;
        let er = c * nr - nu * eth;
        let nth = (eth + nu * er) / c;
        (er - 0.5 * phi * phi, (nth - nr) / r)
    };
    // RK4 from r0 (isotropic centre: u = (1 − ν) N₀ r); returns u(1) and w(0) = ∫ φ dr.
    let shoot = |n0: f64| {
        let (r0, steps) = (1e-6, 20_000);
        let (mut u, mut nr, mut r) = ((1.0 - nu) * n0 * r0, n0, r0);
        let h = (1.0 - r0) / steps as f64;
        let mut w = 0.0;
        for _ in 0..steps {
            let phi0 = r / (2.0 * nr);
            let k1 = rhs(r, u, nr);
            let k2 = rhs(r + 0.5 * h, u + 0.5 * h * k1.0, nr + 0.5 * h * k1.1);
            let k3 = rhs(r + 0.5 * h, u + 0.5 * h * k2.0, nr + 0.5 * h * k2.1);
            let k4 = rhs(r + h, u + h * k3.0, nr + h * k3.1);
            u += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            nr += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            r += h;
            w += 0.5 * (phi0 + r / (2.0 * nr)) * h;
        }
        (u, w)
    };
    let (mut lo, mut hi) = (1e-3, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shoot(mid).0 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-15 * hi {
            break;
        }
    }
    shoot(0.5 * (lo + hi)).1
}

#[test]
fn golden_membrane_pressure_follows_the_written_scheme() {
    let s = scene("membrane_pressure");
    let (end, safety) = (num(&s, "run.end_time").unwrap(), num(&s, "run.safety").unwrap());
    let every = num(&s, "run.history_every").unwrap() as usize;
    let mesh = &s["shells"][0]["mesh"];
    let a = mesh["radius"].as_float().unwrap();
    let (nq, mq) = (mesh["n"].as_integer().unwrap() as usize, mesh["m"].as_integer().unwrap() as usize);
    let h = num(&s, "shells.0.thickness").unwrap();
    let chg = num(&s, "shells.0.hourglass").unwrap();
    let damping = num(&s, "shells.0.damping").unwrap();
    let pressure = num(&s, "shells.0.pressure").unwrap();
    let probe_at = V3::from_column_slice(&arr(&s, "shells.0.probe").unwrap());
    let (young, nu, rho) = (
        num(&s, "shells.0.material.young_modulus").unwrap(),
        num(&s, "shells.0.material.poisson_ratio").unwrap(),
        num(&s, "shells.0.material.density").unwrap(),
    );
    let (x0, quads) = disc(a, nq, mq);
    let nn = x0.len();
    let ne = quads.len();
    let mut shell = Shell::new(x0.clone(), quads, young, nu, rho, h, chg);
    shell.damping = damping;
    // The drilling treatment: the tie C44 unless the scene says otherwise (C53).
    let constraint = s["shells"][0].get("drill_constraint").and_then(|v| v.as_bool());
    shell.drilling_from(num(&s, "shells.0.drill_stiffness"), constraint);
    shell.pressure = pressure;
    for (held, on) in shell.held.iter_mut().zip(free_edge(nn, &shell.quads)) {
        held[0] = on; // pinned: the translations
    }
    let probe = (0..nn).min_by(|&i, &j| (x0[i] - probe_at).norm().total_cmp(&(x0[j] - probe_at).norm())).unwrap();
    let row = |t: f64, dt: f64, en: [f64; 5], shell: &Shell| {
        let u = shell.x[probe] - x0[probe];
        vec![t, dt, shell.stable_dt(), en[0], en[1], en[2], en[3], en[4], shell.max_displacement(), u.x, u.y, u.z]
    };
    let mut rows = vec![row(0.0, 0.0, [0.0; 5], &shell)];
    let (mut t, mut steps, mut dt_min, mut dt_max) = (0.0, 0usize, f64::INFINITY, 0.0_f64);
    let zero = vec![V3::zeros(); nn];
    let mut en_n: [f64; 5];
    loop {
        let mut dt = safety * shell.stable_dt();
        let last = end - t <= dt * (1.0 + 1e-9);
        if last {
            dt = end - t;
        }
        en_n = shell.step(dt, &zero);
        t = if last { end } else { t + dt };
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        if steps % every == 0 || last {
            rows.push(row(t, dt, en_n, &shell));
        }
        if last {
            break;
        }
    }
    // The shell's columns carry its name in front (spec/scene-format.md, "Column names").
    let sh = s["shells"][0]["name"].as_str().unwrap();
    let mut names: Vec<String> = TIME_COLUMNS.iter().map(|c| c.to_string()).collect();
    names.extend(named(sh, SHELL_QUANTITIES));
    names.extend(named(sh, &["probe_ux [m]", "probe_uy [m]", "probe_uz [m]"]));
    let cols = columns(&names, &rows);
    let worst_h = compare("fixtures/golden/membrane_pressure", "history", &cols);

    // Summary: Hencky's reference at the centre node.
    let centroid = x0.iter().sum::<V3>() / nn as f64;
    let radius = x0.iter().map(|p| (p - centroid).norm()).fold(0.0, f64::max);
    let centre = (0..nn).min_by(|&i, &j| (x0[i] - centroid).norm().total_cmp(&(x0[j] - centroid).norm())).unwrap();
    let k = hencky_constant(nu);
    let w_h = k * radius * (pressure.abs() * radius / (young * h)).cbrt() * pressure.signum();
    let x = &shell.x;
    let w_c = x[centre].z - x0[centre].z;
    let u = x[probe] - x0[probe];
    let summary = [
        ("end_time [s]".to_string(), t),
        ("steps [-]".to_string(), steps as f64),
        ("dt_min [s]".to_string(), dt_min),
        ("dt_max [s]".to_string(), dt_max),
        (format!("{sh}_elements [-]"), ne as f64),
        (format!("{sh}_stable_dt_final [s]"), shell.stable_dt()),
        (format!("{sh}_max_displacement [m]"), shell.max_displacement()),
        (format!("{sh}_hourglass_over_internal [-]"), if en_n[1] > 0.0 { en_n[2] / en_n[1] } else { 0.0 }),
        (format!("{sh}_probe_ux [m]"), u.x),
        (format!("{sh}_probe_uy [m]"), u.y),
        (format!("{sh}_probe_uz [m]"), u.z),
        (format!("{sh}_centre_deflection [m]"), w_c),
        (format!("{sh}_hencky_deflection [m]"), w_h),
        (format!("{sh}_hencky_error_relative [-]"), w_c / w_h - 1.0),
        (format!("{sh}_hencky_constant [-]"), k),
    ];
    let cols: Vec<(String, Vec<f64>)> = summary.iter().map(|(c, v)| (c.clone(), vec![*v])).collect();
    let worst_s = compare("fixtures/golden/membrane_pressure", "summary", &cols);
    eprintln!("membrane_pressure: largest relative difference history {worst_h:.2e}, summary {worst_s:.2e}");
}
