//! The golden `channel_reduced` recomputed from spec/ alone (spec/fluid.md, spec/shell.md "Written
//! out for the goldens", spec/coupling.md with the implicit drag of C60, spec/cases.md
//! "Measurements"), with no code of the crate: every column of history.csv and summary.csv, cell by
//! cell, within the golden's own tolerance files. No reduction: the 10³ fluid, the 10 × 10 shell.
//! With the scheme of C98 (vector-area nodal areas) and C99 (the fabric's mass damping, which enters
//! the coupling through the predictor and the mass m (1 + cΔt/2)); every golden column must be
//! among the recomputed ones (asserted), none is left out.

mod independent_common;
use independent_common::fluid3d::{Bc, Fluid3};
use independent_common::shell::{frame, free_edge, rectangle, Shell, V3};
use independent_common::{
    arr, columns, compare, named, num, scene, COUPLING_QUANTITIES, FLUID_COLUMNS, SHELL_QUANTITIES, TIME_COLUMNS,
};

/// Nodal normals and areas from the lumped vector area a = ¼ Σ A_e ê3_e (C98): n = a/|a|, A = |a|.
fn normals_and_areas(shell: &Shell) -> (Vec<V3>, Vec<f64>) {
    let nn = shell.x.len();
    let (mut normals, mut areas) = (vec![V3::zeros(); nn], vec![0.0; nn]);
    for q in &shell.quads {
        let f = frame(&q.map(|i| shell.x[i]));
        let e3 = f.r.row(2).transpose();
        for &i in q {
            normals[i] += e3 * (0.25 * f.area);
        }
    }
    for (v, a) in normals.iter_mut().zip(areas.iter_mut()) {
        *a = v.norm();
        if *a > 0.0 {
            *v /= *a;
        }
    }
    (normals, areas)
}

/// The signed inverse of Δp = e φ(w): the w ≥ 0 root of e (a w + b w²) = |Δp|, with Δp's sign.
fn inverse_ergun(dp: f64, e: f64, a: f64, b: f64) -> f64 {
    let m = dp.abs() / e;
    (2.0 * m / (a + (a * a + 4.0 * b * m).sqrt())).copysign(dp)
}

fn fitted_theta(z: f64) -> f64 {
    if z < 1e-4 {
        0.5 + z / 12.0
    } else {
        1.0 / (-(-z).exp_m1()) - 1.0 / z
    }
}

struct Pair {
    nodes: [usize; 8],
    w: [f64; 8],
    v_rel: V3,
    normal: V3,
    area: f64,
}

#[test]
fn golden_channel_reduced_follows_the_written_scheme() {
    let s = scene("channel_reduced");
    let (end, safety) = (num(&s, "run.end_time").unwrap(), num(&s, "run.safety").unwrap());
    let every = num(&s, "run.history_every").unwrap() as usize;
    let (e, a, b) = (
        num(&s, "couplings.0.porous.thickness").unwrap(),
        num(&s, "couplings.0.porous.a").unwrap(),
        num(&s, "couplings.0.porous.b").unwrap(),
    );
    let mesh = &s["shells"][0]["mesh"];
    let g = |k: &str| mesh[k].as_float().or_else(|| mesh[k].as_integer().map(|i| i as f64)).unwrap();
    let off = arr(&s, "shells.0.offset").unwrap();
    let (x0, quads) = rectangle(g("lx"), g("ly"), g("nx") as usize, g("ny") as usize, V3::new(off[0], off[1], off[2]));
    let nn = x0.len();
    let mut shell = Shell::new(
        x0,
        quads,
        num(&s, "shells.0.material.young_modulus").unwrap(),
        num(&s, "shells.0.material.poisson_ratio").unwrap(),
        num(&s, "shells.0.material.density").unwrap(),
        num(&s, "shells.0.thickness").unwrap(),
        0.05, // the default `hourglass`
    );
    shell.damping = num(&s, "shells.0.damping").unwrap_or(0.0); // mass-proportional, C99
                                                                // The drilling treatment: the tie C44 unless the scene says otherwise (C53).
    let constraint = s["shells"][0].get("drill_constraint").and_then(|v| v.as_bool());
    shell.drilling_from(num(&s, "shells.0.drill_stiffness"), constraint);
    for (held, on) in shell.held.iter_mut().zip(free_edge(nn, &shell.quads)) {
        *held = [on, on]; // clamped
    }
    let len = arr(&s, "fluid.grid.lengths").unwrap();
    let ng = ["nx", "ny", "nz"].map(|k| num(&s, &format!("fluid.grid.{k}")).unwrap() as usize);
    let (rho0, p0) = (num(&s, "fluid.initial.rho").unwrap(), num(&s, "fluid.initial.p").unwrap());
    let vel0 = arr(&s, "fluid.initial.velocity").unwrap();
    let inflow = &s["fluid"]["boundaries"]["z_min"]["inflow"];
    let vin: Vec<f64> = inflow["velocity"].as_array().unwrap().iter().map(|x| x.as_float().unwrap()).collect();
    let (rin, pin) = (inflow["rho"].as_float().unwrap(), inflow["p"].as_float().unwrap());
    let pout = s["fluid"]["boundaries"]["z_max"]["outflow"]["pressure"].as_float().unwrap();
    let gamma = 1.4;
    let bc = [
        Bc::Wall,
        Bc::Wall,
        Bc::Wall,
        Bc::Wall,
        Bc::Inflow([vin[0], vin[1], vin[2]], rin, pin / ((gamma - 1.0) * rin)),
        Bc::Outflow(pout),
    ];
    let mut fluid = Fluid3::new(ng, [len[0], len[1], len[2]], gamma, bc, rho0, p0, [vel0[0], vel0[1], vel0[2]]);
    let amb = &s["fluid"]["ambient"][0];
    let v3 = |k: &str| {
        let v: Vec<f64> = amb[k].as_array().unwrap().iter().map(|x| x.as_float().unwrap()).collect();
        [v[0], v[1], v[2]]
    };
    fluid.add_ambient(v3("min"), v3("max"), amb["rho"].as_float().unwrap(), amb["p"].as_float().unwrap());

    let phi = |w: f64| e * (a * w + b * w * w.abs());
    let locate = |shell: &Shell, fluid: &Fluid3| -> Vec<Option<Pair>> {
        let (normals, areas) = normals_and_areas(shell);
        (0..shell.x.len())
            .map(|k| {
                let x = shell.x[k];
                let (_, nodes, w) = fluid.master([x.x, x.y, x.z])?;
                let mut vf = V3::zeros();
                for i in 0..8 {
                    vf += V3::from(fluid.v[nodes[i]]) * w[i];
                }
                Some(Pair { nodes, w, v_rel: shell.v[k] - vf, normal: normals[k], area: areas[k] })
            })
            .collect()
    };
    // The channel's measurements of spec/cases.md at the current state.
    let delta = 2.0 * fluid.h.iter().cloned().fold(0.0, f64::max);
    // `jn`: each node's normal impulse of the last step (0 when not active), `dt` that step's.
    let measure = |shell: &Shell, fluid: &Fluid3, force: V3, jn: &[f64], dt: f64, sweeps: f64| -> [f64; 14] {
        let (normals, areas) = normals_and_areas(shell);
        let p_at = |x: V3| fluid.master([x.x, x.y, x.z]).map(|(el, _, _)| fluid.p[el]);
        let (mut area, mut flux, mut drop_area, mut drop, mut axis) = (0.0, 0.0, 0.0, 0.0, V3::zeros());
        let mut rel = vec![None; shell.x.len()];
        for k in 0..shell.x.len() {
            let (n, ak, x) = (normals[k], areas[k], shell.x[k]);
            axis += n * ak;
            let Some((_, nodes, w)) = fluid.master([x.x, x.y, x.z]) else { continue };
            let mut vf = V3::zeros();
            for i in 0..8 {
                vf += V3::from(fluid.v[nodes[i]]) * w[i];
            }
            area += ak;
            rel[k] = Some(n.dot(&(vf - shell.v[k])));
            flux += ak * n.dot(&(vf - shell.v[k]));
            if let (Some(pu), Some(pd)) = (p_at(x - delta * n), p_at(x + delta * n)) {
                drop_area += ak;
                drop += ak * (pu - pd);
            }
        }
        let v_perm = flux / area;
        // Open faces: ρ × the mean outward normal velocity of the face's 4 nodes × its area.
        let (mut fin, mut fout, mut vout) = (0.0, 0.0, 0.0);
        for d in 0..3 {
            for side in 0..2 {
                let entering = match fluid.bc[2 * d + side] {
                    Bc::Wall => continue,
                    Bc::Inflow(_, r, _) => Some(r),
                    Bc::Outflow(_) => None,
                };
                let sign = if side == 0 { -1.0 } else { 1.0 };
                let k = if side == 0 { 0 } else { fluid.n[d] - 1 };
                let (da, db) = ((d + 1) % 3, (d + 2) % 3);
                for ia in 0..fluid.n[da] {
                    for ib in 0..fluid.n[db] {
                        let mut ijk = [0; 3];
                        (ijk[d], ijk[da], ijk[db]) = (k, ia, ib);
                        let el = fluid.elem(ijk);
                        let nodes = fluid.element_nodes(ijk);
                        let mut vn = 0.0;
                        let face_coord = fluid.h[d] * (k + side) as f64;
                        for &node in &nodes {
                            let pos = node_position(fluid, node);
                            if (pos[d] - face_coord).abs() < 1e-9 * fluid.h[d] {
                                vn += sign * fluid.v[node][d];
                            }
                        }
                        vn /= 4.0;
                        let rho = if vn < 0.0 { entering.unwrap_or(fluid.rho[el]) } else { fluid.rho[el] };
                        let q = rho * vn * fluid.area[d];
                        if q > 0.0 {
                            fout += q;
                            vout += vn * fluid.area[d];
                        } else {
                            fin -= q;
                        }
                    }
                }
            }
        }
        let dsec = (0..3).max_by(|&x, &y| axis[x].abs().total_cmp(&axis[y].abs())).unwrap();
        let sec = fluid.area[dsec] * (fluid.n[(dsec + 1) % 3] * fluid.n[(dsec + 2) % 3]) as f64;
        let ax = axis.normalize();
        // Over the located nodes: projected area, the law at each node's measured w, the spread;
        // over the nodes with J ≠ 0: the velocity the drag acted on (−J: J < 0 for flow along +n).
        let (mut projected, mut nodal, mut var, mut drag_area, mut drag_flux) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, w) in rel.iter().enumerate() {
            let Some(w) = *w else { continue };
            let along = areas[k] * normals[k].dot(&ax);
            projected += along;
            nodal += along * phi(w);
            var += areas[k] * (w - v_perm).powi(2);
            if jn[k] != 0.0 && dt > 0.0 && areas[k] > 0.0 {
                drag_area += areas[k];
                drag_flux -= areas[k] * inverse_ergun(jn[k] / (dt * areas[k]), e, a, b);
            }
        }
        [
            v_perm,
            vout / area,
            if drop_area > 0.0 { drop / drop_area } else { 0.0 },
            force.dot(&ax).abs() / sec,
            force.norm() / area,
            phi(v_perm),
            area,
            fin,
            fout,
            projected,
            nodal / sec,
            (var / area).sqrt(),
            sweeps,
            if drag_area > 0.0 { drag_flux / drag_area } else { 0.0 },
        ]
    };

    let mut depth = vec![V3::zeros(); nn];
    let mut active = vec![false; nn];
    let mut force = V3::zeros();
    // The last step's normal impulse per node, its Δt and the implicit solve's sweeps.
    let (mut jn, mut last_dt, mut sweeps) = (vec![0.0; nn], 0.0, 0usize);
    // Per history row: (t, the fabric's translational kinetic energy, mass in, mass out, fluid mass).
    let mut record: Vec<[f64; 5]> = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let row = |t: f64,
               dt: f64,
               en: [f64; 5],
               (shell, fluid): (&Shell, &Fluid3),
               (force, active, jn, last_dt, sweeps): (V3, &[bool], &[f64], f64, usize),
               record: &mut Vec<[f64; 5]>| {
        let (m, mom, ei, ek) = fluid.totals();
        let mut r = vec![t, dt, shell.stable_dt(), en[0], en[1], en[2], en[3], en[4], shell.max_displacement()];
        r.extend([m, mom[0], mom[1], mom[2], ei, ek, ei + ek, fluid.stable_dt()]);
        r.extend([force.x, force.y, force.z, active.iter().filter(|&&x| x).count() as f64, f64::INFINITY]);
        let ms = measure(shell, fluid, force, jn, last_dt, sweeps as f64);
        r.extend(ms);
        let ke = 0.5 * (0..shell.x.len()).map(|k| shell.mass[k] * shell.v[k].norm_squared()).sum::<f64>();
        record.push([t, ke, ms[7], ms[8], m]);
        r
    };
    rows.push(row(0.0, 0.0, [0.0; 5], (&shell, &fluid), (force, &active, &jn, last_dt, sweeps), &mut record));
    let (mut t, mut steps, mut dt_min, mut dt_max) = (0.0, 0usize, f64::INFINITY, 0.0_f64);
    let mut en_n: [f64; 5];
    loop {
        let mut dt = (safety * shell.stable_dt()).min(safety * fluid.stable_dt());
        let last = end - t <= dt * (1.0 + 1e-9);
        if last {
            dt = end - t;
        }
        // 1. begin: pairs at xⁿ, Eq 18, activation (one side).
        let pairs = locate(&shell, &fluid);
        for (k, p) in pairs.iter().enumerate() {
            let Some(p) = p else { continue };
            depth[k] += p.v_rel * dt;
            active[k] = p.normal.dot(&depth[k]) < 0.0;
        }
        // 2. the fluid's own forces and v*.
        fluid.forces_and_velocities(dt);
        // 3. the implicit drag (C60) with C15's masses.
        let vstar = shell.predictor(dt);
        // C125: W̃ᵢ = Σ_s N_is |Pᵢ n_s|, the held components of a node count as infinitely heavy.
        let mut total = std::collections::BTreeMap::new();
        for p in pairs.iter().flatten() {
            for i in 0..8 {
                *total.entry(p.nodes[i]).or_insert(0.0) += p.w[i] * free(p.normal, held(&fluid, p.nodes[i]));
            }
        }
        struct Row {
            k: usize,
            inv_ms: f64,
            m_r: f64,
            explicit: f64,
            theta_dt: f64,
            w_star: f64,
        }
        let mut rws = Vec::new();
        for (k, p) in pairs.iter().enumerate() {
            let Some(p) = p else { continue };
            if !active[k] {
                continue;
            }
            let inv_mf: f64 = (0..8)
                .map(|i| {
                    p.w[i] * free(p.normal, held(&fluid, p.nodes[i])) * total[&p.nodes[i]] / fluid.mass[p.nodes[i]]
                })
                .sum();
            // The damped update's mass m̃ = m (1 + cΔt/2) (spec/coupling.md, C15).
            let m_eff = shell.mass[k] * (1.0 + 0.5 * shell.damping * dt);
            let inv_ms = if shell.held[k][0] { 0.0 } else { p.normal.norm_squared() / m_eff };
            let m_r = 1.0 / (inv_ms + inv_mf);
            let w0 = p.v_rel.dot(&p.normal);
            let z = dt * p.area * e * (a + 2.0 * b * w0.abs()) / m_r;
            let th = fitted_theta(z);
            let mut vf = V3::zeros();
            for i in 0..8 {
                vf += V3::from(fluid.v[p.nodes[i]]) * p.w[i];
            }
            let w_star = (vstar[k] - vf).dot(&p.normal);
            rws.push(Row { k, inv_ms, m_r, explicit: (1.0 - th) * dt * p.area * phi(w0), theta_dt: th * dt, w_star });
        }
        let mut j = vec![0.0; rws.len()];
        let mut dv: std::collections::HashMap<usize, V3> = std::collections::HashMap::new();
        sweeps = 0;
        while sweeps < 200 && !rws.is_empty() {
            sweeps += 1;
            let w_now: Vec<f64> = rws
                .iter()
                .enumerate()
                .map(|(q, r)| {
                    let p = pairs[r.k].as_ref().unwrap();
                    let mut dvf = V3::zeros();
                    for i in 0..8 {
                        dvf += dv.get(&p.nodes[i]).copied().unwrap_or_else(V3::zeros) * p.w[i];
                    }
                    r.w_star - r.inv_ms * j[q] - p.normal.dot(&dvf)
                })
                .collect();
            let (mut change, mut scale) = (0.0_f64, 0.0_f64);
            for (q, r) in rws.iter().enumerate() {
                let p = pairs[r.k].as_ref().unwrap();
                let u = w_now[q] + (j[q] - r.explicit) / r.m_r;
                let c = p.area * e / r.m_r;
                let qq = 1.0 + c * a * r.theta_dt;
                let wn = (2.0 * u.abs() / (qq + (qq * qq + 4.0 * c * b * r.theta_dt * u.abs()).sqrt())).copysign(u);
                let new = r.explicit + r.m_r * (u - wn);
                let d = new - j[q];
                if d != 0.0 {
                    for i in 0..8 {
                        *dv.entry(p.nodes[i]).or_insert_with(V3::zeros) +=
                            project(p.normal, held(&fluid, p.nodes[i])) * (d * p.w[i] / fluid.mass[p.nodes[i]]);
                    }
                }
                j[q] = new;
                change = change.max(d.abs());
                scale = scale.max(new.abs());
            }
            if change <= 1e-13 * scale {
                break;
            }
        }
        let mut buffer = vec![V3::zeros(); nn];
        force = V3::zeros();
        jn = vec![0.0; nn];
        for (q, r) in rws.iter().enumerate() {
            jn[r.k] = j[q];
        }
        last_dt = dt;
        for (q, r) in rws.iter().enumerate() {
            if j[q] == 0.0 {
                continue;
            }
            let p = pairs[r.k].as_ref().unwrap();
            let jn = p.normal * j[q];
            buffer[r.k] -= jn / dt;
            for i in 0..8 {
                let node = p.nodes[i];
                let imp = jn * p.w[i];
                for c in 0..3 {
                    fluid.v[node][c] += imp[c] / fluid.mass[node];
                }
            }
            force += jn / dt;
        }
        // 4. the shell's step; 5. the fluid's finish.
        en_n = shell.step(dt, &buffer);
        fluid.finish(dt);
        t = if last { end } else { t + dt };
        steps += 1;
        dt_min = dt_min.min(dt);
        dt_max = dt_max.max(dt);
        if steps % every == 0 || last {
            rows.push(row(t, dt, en_n, (&shell, &fluid), (force, &active, &jn, last_dt, sweeps), &mut record));
        }
        if last {
            break;
        }
    }
    // Our own names, in the order computed (spec/shell.md, spec/fluid.md, spec/coupling.md,
    // spec/cases.md), each part's with its name in front (spec/scene-format.md, "Column names");
    // every golden column must be among them.
    let (sh, cp) = (s["shells"][0]["name"].as_str().unwrap(), s["couplings"][0]["name"].as_str().unwrap());
    let mut history_names: Vec<String> = TIME_COLUMNS.iter().map(|c| c.to_string()).collect();
    history_names.extend(named(sh, SHELL_QUANTITIES));
    history_names.extend(FLUID_COLUMNS.iter().map(|c| c.to_string()));
    history_names.extend(named(cp, COUPLING_QUANTITIES));
    let measured = named(
        cp,
        &[
            "permeability_velocity [m/s]",
            "permeability_velocity_mass [m/s]",
            "pressure_drop [Pa]",
            "force_over_section [Pa]",
            "drag_over_area [Pa]",
            "ergun_at_permeability_velocity [Pa]",
            "area [m^2]",
            "mass_flux_in [kg/s]",
            "mass_flux_out [kg/s]",
            "projected_area [m^2]",
            "ergun_nodal_over_section [Pa]",
            "permeability_velocity_spread [m/s]",
            "sweeps [-]",
            "permeability_velocity_drag [m/s]",
        ],
    );
    let first_measured = history_names.len();
    history_names.extend(measured.iter().cloned());
    assert!(rows.iter().all(|r| r.len() == history_names.len()));
    let golden = independent_common::Table::read("fixtures/golden/channel_reduced/history.csv");
    for c in &golden.header {
        assert!(history_names.contains(c), "history: golden column {c} is not recomputed");
    }
    let cols = columns(&history_names, &rows);
    let worst_h = compare("fixtures/golden/channel_reduced", "history", &cols);

    let (r0, rl) = (&rows[0], rows.last().unwrap());
    let peak = record.iter().map(|r| r[1]).fold(0.0, f64::max);
    let t_last = record.last().unwrap()[0];
    // The last quarter: the rows with t ≥ ¾ t_last.
    let quarter = record.iter().filter(|r| r[0] >= 0.75 * t_last).map(|r| r[1]).fold(0.0, f64::max);
    // The last window: the rows with t ≥ t_last − W; trapezoid time means of the fluxes.
    let window = num(&s, "couplings.0.reference.channel.window").unwrap();
    let wr: Vec<&[f64; 5]> = record.iter().filter(|r| r[0] >= t_last - window).collect();
    let (mut win, mut wout) = (0.0, 0.0);
    for p in wr.windows(2) {
        let h = p[1][0] - p[0][0];
        win += 0.5 * (p[0][2] + p[1][2]) * h;
        wout += 0.5 * (p[0][3] + p[1][3]) * h;
    }
    let stored = wr[wr.len() - 1][4] - wr[0][4];
    let (of_shell, of_coupling) = (|q: &str| format!("{sh}_{q}"), |q: &str| format!("{cp}_{q}"));
    let mut summary = vec![
        ("end_time [s]".to_string(), t),
        ("steps [-]".to_string(), steps as f64),
        ("dt_min [s]".to_string(), dt_min),
        ("dt_max [s]".to_string(), dt_max),
        (of_shell("elements [-]"), shell.quads.len() as f64),
        (of_shell("stable_dt_final [s]"), shell.stable_dt()),
        (of_shell("max_displacement [m]"), shell.max_displacement()),
        (of_shell("hourglass_over_internal [-]"), if en_n[1] > 0.0 { en_n[2] / en_n[1] } else { 0.0 }),
        ("fluid_elements [-]".to_string(), fluid.num_elements() as f64),
        ("fluid_mass_change_relative [-]".to_string(), (rl[9] - r0[9]) / r0[9]),
        ("fluid_energy_change_relative [-]".to_string(), (rl[15] - r0[15]) / r0[15]),
        (of_coupling("outside_nodes [-]"), 0.0),
    ];
    for (k, name) in measured.iter().enumerate() {
        summary.push((name.clone(), rl[first_measured + k]));
    }
    summary.extend([
        (of_coupling("steady_reached [-]"), 0.0),
        (of_coupling("steady_time [s]"), t),
        (of_shell("kinetic_energy_peak [J]"), peak),
        (of_shell("kinetic_energy_end_over_peak [-]"), record.last().unwrap()[1] / peak),
        (of_shell("kinetic_energy_last_quarter_over_peak [-]"), quarter / peak),
        (of_coupling("mass_flux_out_over_in_window [-]"), wout / win),
        (of_coupling("mass_balance_window [-]"), (wout + stored) / win - 1.0),
    ]);
    let golden_s = independent_common::Table::read("fixtures/golden/channel_reduced/summary.csv");
    for c in &golden_s.header {
        assert!(summary.iter().any(|(n, _)| n == c), "summary: golden column {c} is not recomputed");
    }
    let cols: Vec<(String, Vec<f64>)> = summary.iter().map(|(c, v)| (c.clone(), vec![*v])).collect();
    let worst_s = compare("fixtures/golden/channel_reduced", "summary", &cols);
    eprintln!("channel_reduced: largest relative difference history {worst_h:.2e}, summary {worst_s:.2e}");
}

/// The velocity components the fluid's conditions hold at a node (spec/coupling.md, "Held fluid
/// components", C125): all three on an inflow face, the normal one on a wall face.
fn held(f: &Fluid3, node: usize) -> [bool; 3] {
    let (n0, n1) = (f.n[0] + 1, f.n[1] + 1);
    let ijk = [node % n0, (node / n0) % n1, node / (n0 * n1)];
    let mut h = [false; 3];
    for d in 0..3 {
        for (side, on) in [(0, ijk[d] == 0), (1, ijk[d] == f.n[d])] {
            match f.bc[2 * d + side] {
                Bc::Inflow(..) if on => h = [true; 3],
                Bc::Wall if on => h[d] = true,
                _ => {}
            }
        }
    }
    h
}

/// P n: the normal with a node's held components dropped.
fn project(n: V3, h: [bool; 3]) -> V3 {
    V3::new(if h[0] { 0.0 } else { n.x }, if h[1] { 0.0 } else { n.y }, if h[2] { 0.0 } else { n.z })
}

/// |P n|, 1 exactly where nothing is held (C125).
fn free(n: V3, h: [bool; 3]) -> f64 {
    if h.iter().any(|&x| x) {
        project(n, h).norm()
    } else {
        1.0
    }
}

fn node_position(f: &Fluid3, node: usize) -> [f64; 3] {
    let (n0, n1) = (f.n[0] + 1, f.n[1] + 1);
    let (i, j, k) = (node % n0, (node / n0) % n1, node / (n0 * n1));
    [i as f64 * f.h[0], j as f64 * f.h[1], k as f64 * f.h[2]]
}
