//! The golden `porous_plate` recomputed from spec/ alone (spec/coupling.md "Order of operations in
//! a coupled step", C7, C13, C15, C16, C61; spec/shell.md; spec/fluid.md through
//! `independent_common/fluid1d.rs`), with no code of the crate: every column of history.csv and
//! summary.csv, cell by cell, within the golden's own tolerance files.
//!
//! Reductions, exact for this scene:
//! - The fluid is one element across x and y, periodic on every face, at rest and uniform, and
//!   the coupling pushes along z only: the 1-D column of `fluid1d.rs` along z (periodic).
//! - The plate lies in a plane z = const across the whole cross-section and moves rigidly along
//!   its normal +z: every node has the same z, so every master point has the same merged weights
//!   (1 − ζ) and ζ on the node planes k and k + 1 of its element, and sees the same fluid
//!   velocity. Each node's drag impulse J_s = Δt A_s e φ(w) and its mass ρ h A_s (the sums of a
//!   quarter of each adjacent element's area, spec/coupling.md and spec/shell.md) scale with the
//!   same nodal area, so every node keeps the same velocity: no strain, no hourglass rate, no
//!   stress (the internal and hourglass energies are 0, the membrane forces f_int = 0), no
//!   rotation, and the pressure is 0. The shell step is then v^{n+½} = v^{n−½} + Δt f/m_s with the
//!   coupling's buffer force f = −J_s/Δt, and xⁿ⁺¹ = xⁿ + Δt v^{n+½}.
//!
//! Measured (issue 11): the largest difference is in `fluid_momentum_z`, 6.8e-10 of the value
//! against the golden's 1e-9. It is round-off, not a difference of scheme: in the 3D code the
//! eight ±(p + q) A/4 slot forces of a uniform gas at 85 MPa do not cancel exactly, so every fluid
//! node of the golden run gains −9.3e-16 m/s per step (−4.4e-15 kg m/s in all, 2.8e-10 of the
//! step's drag impulse), where the 1-D sums here cancel exactly.

mod independent_common;
use independent_common::fluid1d::Column;
use independent_common::{
    arr, columns, compare, named, num, scene, COUPLING_QUANTITIES, FLUID_COLUMNS, SHELL_QUANTITIES, TIME_COLUMNS,
};

#[test]
fn golden_porous_plate_follows_the_written_scheme() {
    let s = scene("porous_plate");
    let (end, safety) = (num(&s, "run.end_time").unwrap(), num(&s, "run.safety").unwrap());
    let (e, a, b) = (
        num(&s, "couplings.0.porous.thickness").unwrap(),
        num(&s, "couplings.0.porous.a").unwrap(),
        num(&s, "couplings.0.porous.b").unwrap(),
    );
    let mesh = &s["shells"][0]["mesh"];
    let g = |k: &str| mesh[k].as_float().or_else(|| mesh[k].as_integer().map(|i| i as f64)).unwrap();
    let (lx, ly, mx, my) = (g("lx"), g("ly"), g("nx") as usize, g("ny") as usize);
    let z0 = arr(&s, "shells.0.offset").unwrap()[2];
    let v0 = arr(&s, "shells.0.velocity").unwrap()[2];
    let hs = num(&s, "shells.0.thickness").unwrap();
    let (young, nu, rho_s) = (
        num(&s, "shells.0.material.young_modulus").unwrap(),
        num(&s, "shells.0.material.poisson_ratio").unwrap(),
        num(&s, "shells.0.material.density").unwrap(),
    );
    let len = arr(&s, "fluid.grid.lengths").unwrap();
    let nz = num(&s, "fluid.grid.nz").unwrap() as usize;
    let (rho_f, p_f) = (num(&s, "fluid.initial.rho").unwrap(), num(&s, "fluid.initial.p").unwrap());
    let hz = len[2] / nz as f64;
    // The fluid's faces are all periodic and its h equal on the three axes (0.05 m).
    let mut fluid = Column::new(nz, true, hz, len[0] * len[1], 1.4, |_| (rho_f, p_f));

    // The plate: nodal areas A_s (a quarter of each adjacent element's area), masses ρ h A_s.
    let ael = (lx / mx as f64) * (ly / my as f64);
    let mut area_s = Vec::new();
    for j in 0..=my {
        for i in 0..=mx {
            let ex = if i == 0 || i == mx { 1 } else { 2 };
            let ey = if j == 0 || j == my { 1 } else { 2 };
            let mut sum = 0.0;
            for _ in 0..ex * ey {
                sum += ael / 4.0;
            }
            area_s.push(sum);
        }
    }
    let mut mass_s = Vec::new();
    for j in 0..=my {
        for i in 0..=mx {
            let ex = if i == 0 || i == mx { 1 } else { 2 };
            let ey = if j == 0 || j == my { 1 } else { 2 };
            let mut sum = 0.0;
            for _ in 0..ex * ey {
                sum += rho_s * hs * ael / 4.0;
            }
            mass_s.push(sum);
        }
    }
    let ns = area_s.len();
    let plate_mass: f64 = mass_s.iter().sum();
    let phi = |w: f64| a * w + b * w * w.abs();
    // The shell's stable step: min L_s / c, L_s = A / longest side (the mesh never deforms).
    let side = (lx / mx as f64).max(ly / my as f64);
    let shell_dt = (ael / side) / (young / (rho_s * (1.0 - nu * nu))).sqrt();

    let mut vs = vec![v0; ns]; // v^{n−½}, C16
    let mut zs = vec![z0; ns];
    // Master point of a node at height z: the node planes and weights (merged over x, y).
    let master = |z: f64| {
        let k = (z / hz).floor() as usize;
        let zeta = (z - k as f64 * hz) / hz;
        (k % nz, (k + 1) % nz, 1.0 - zeta, zeta)
    };
    // C61 per pair, with C15's m_r, at the current state: Δt ≤ 2/(β + √(β² + ω²)).
    let coupling_dt = |fluid: &Column, vs: &[f64], zs: &[f64], masses: &dyn Fn(usize) -> f64| {
        let mut weight = vec![0.0; nz];
        for &z in zs {
            let (k0, k1, n0, n1) = master(z);
            weight[k0] += n0;
            weight[k1] += n1;
        }
        let mut dt = f64::INFINITY;
        for s in 0..ns {
            let (k0, k1, n0, n1) = master(zs[s]);
            let w = vs[s] - (n0 * fluid.v[k0] + n1 * fluid.v[k1]);
            let inv_mr = 1.0 / mass_s[s] + n0 * weight[k0] / masses(k0) + n1 * weight[k1] / masses(k1);
            let k = area_s[s] * e * (a + 2.0 * b * w.abs());
            let beta = k * inv_mr / 2.0;
            let el = k0; // the master element lies between planes k0 and k1
            let c = (fluid.gamma * fluid.p[el] / fluid.rho[el]).sqrt();
            let omega = 2.0 * (c + fluid.v[k0].abs().max(fluid.v[k1].abs())) / hz;
            dt = dt.min(2.0 / (beta + (beta * beta + omega * omega).sqrt()));
        }
        dt
    };
    let closed = |t: f64| {
        let (al, be) = (a / rho_s * e / hs, b / rho_s * e / hs);
        v0 * (-al * t).exp() / (1.0 + be * v0 * (1.0 - (-al * t).exp()) / al)
    };
    // The plate's mass-weighted mean normal velocity (its normal is +z).
    let mean = |v: &[f64]| (0..ns).map(|s| v[s] * mass_s[s]).sum::<f64>() / plate_mass;

    let mut rows: Vec<Vec<f64>> = Vec::new();
    let push = |rows: &mut Vec<Vec<f64>>,
                t: f64,
                dt: f64,
                en: [f64; 2],
                disp: f64,
                fluid: &Column,
                force: f64,
                active: f64,
                cdt: f64,
                vs: &[f64]| {
        let [m, mz, ei, ek] = fluid.totals();
        rows.push(vec![
            t,
            dt,
            shell_dt,
            en[0],
            0.0,
            0.0,
            en[1],
            0.0,
            disp,
            m,
            0.0,
            0.0,
            mz,
            ei,
            ek,
            ei + ek,
            fluid.stable_dt(),
            0.0,
            0.0,
            force,
            active,
            cdt,
            mean(vs),
            closed(t),
        ]);
    };
    let cdt0 = coupling_dt(&fluid, &vs, &zs, &|k| fluid.node_mass(k));
    push(&mut rows, 0.0, 0.0, [0.0, 0.0], 0.0, &fluid, 0.0, 0.0, cdt0, &vs);
    let (mut t, mut steps, mut dt_min, mut dt_max) = (0.0, 0usize, f64::INFINITY, 0.0_f64);
    let mut work = 0.0;
    let e0 = rows[0][15];
    loop {
        let limit = fluid.stable_dt().min(shell_dt).min(coupling_dt(&fluid, &vs, &zs, &|k| fluid.node_mass(k)));
        let mut dt = safety * limit;
        let last = end - t <= dt * (1.0 + 1e-9);
        if last {
            dt = end - t;
        }
        // 1. begin: master points at xⁿ, wⁿ with v_s^{n−½} and the fluid's vⁿ.
        let pairs: Vec<_> = zs.iter().map(|&z| master(z)).collect();
        let w: Vec<f64> =
            (0..ns).map(|s| vs[s] - (pairs[s].2 * fluid.v[pairs[s].0] + pairs[s].3 * fluid.v[pairs[s].1])).collect();
        // 2. the fluid's own forces and v*.
        fluid.forces_and_velocities(dt);
        // 3. the explicit drag: −J n/Δt to the shell's buffer, N_i J n/m_i onto the fluid.
        let mut force = 0.0;
        let mut f_s = vec![0.0; ns];
        for s in 0..ns {
            let j = dt * area_s[s] * e * phi(w[s]);
            f_s[s] = -j / dt;
            let (k0, k1, n0, n1) = pairs[s];
            let (m0, m1) = (fluid.step_mass(k0), fluid.step_mass(k1));
            fluid.v[k0] += n0 * j / m0;
            fluid.v[k1] += n1 * j / m1;
            force += j / dt;
        }
        // 4. the shell: v^{n+½}, the energies at tⁿ (C13), xⁿ⁺¹.
        let v_new: Vec<f64> = (0..ns).map(|s| vs[s] + dt * f_s[s] / mass_s[s]).collect();
        let kinetic: f64 = (0..ns).map(|s| 0.5 * mass_s[s] * (0.5 * (vs[s] + v_new[s])).powi(2)).sum();
        let energies = [kinetic, work];
        for s in 0..ns {
            work += dt * f_s[s] * v_new[s];
            zs[s] += dt * v_new[s];
        }
        vs = v_new;
        // 5. the fluid's finish.
        fluid.finish(dt);
        t = if last { end } else { t + dt };
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        let disp = zs.iter().map(|z| (z - z0).abs()).fold(0.0, f64::max);
        let cdt = coupling_dt(&fluid, &vs, &zs, &|k| fluid.node_mass(k));
        push(&mut rows, t, dt, energies, disp, &fluid, force, ns as f64, cdt, &vs);
        if last {
            break;
        }
    }
    // The shell's and the coupling's columns carry their names in front (spec/scene-format.md,
    // "Column names").
    let (sh, cp) = (s["shells"][0]["name"].as_str().unwrap(), s["couplings"][0]["name"].as_str().unwrap());
    let mut names: Vec<String> = TIME_COLUMNS.iter().map(|c| c.to_string()).collect();
    names.extend(named(sh, SHELL_QUANTITIES));
    names.extend(FLUID_COLUMNS.iter().map(|c| c.to_string()));
    names.extend(named(cp, COUPLING_QUANTITIES));
    names.extend(named(cp, &["structure_normal_velocity [m/s]", "closed_form_velocity [m/s]"]));
    let cols = columns(&names, &rows);
    let worst_h = compare("fixtures/golden/porous_plate", "history", &cols);

    let lastrow = rows.last().unwrap();
    let max_err = rows.iter().map(|r| (r[22] - r[23]).abs() / v0.abs()).fold(0.0, f64::max);
    let summary = [
        ("end_time [s]".to_string(), t),
        ("steps [-]".to_string(), steps as f64),
        ("dt_min [s]".to_string(), dt_min),
        ("dt_max [s]".to_string(), dt_max),
        (format!("{sh}_elements [-]"), (mx * my) as f64),
        (format!("{sh}_stable_dt_final [s]"), shell_dt),
        (format!("{sh}_max_displacement [m]"), lastrow[8]),
        (format!("{sh}_hourglass_over_internal [-]"), 0.0),
        ("fluid_elements [-]".to_string(), nz as f64),
        ("fluid_mass_change_relative [-]".to_string(), (lastrow[9] - rows[0][9]) / rows[0][9]),
        ("fluid_energy_change_relative [-]".to_string(), (lastrow[15] - e0) / e0),
        (format!("{cp}_outside_nodes [-]"), 0.0),
        (format!("{cp}_decay_explicit_limit [s]"), 2.0 * plate_mass / (lx * ly * e * (a + 2.0 * b * v0.abs()))),
        (format!("{cp}_decay_max_error_relative [-]"), max_err),
    ];
    let cols: Vec<(String, Vec<f64>)> = summary.iter().map(|(c, v)| (c.clone(), vec![*v])).collect();
    let worst_s = compare("fixtures/golden/porous_plate", "summary", &cols);
    eprintln!("porous_plate: largest relative difference history {worst_h:.2e}, summary {worst_s:.2e}");
}
