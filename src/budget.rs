//! What a run will cost, estimated from the scene before the work starts (closures C70, C71):
//! memory against the memory actually available, checked before any part is allocated; the step
//! count against `run.max_steps`, for a fixed and for the automatic Δt; the output size against
//! `output.max_bytes`. A scene over any of them is refused (exit 2) with the estimate in the message.
//!
//! The memory constants are measured peaks (VmHWM) of whole runs divided by the part's size, with a
//! margin; `tests/hardening_budget.rs` checks the estimate against the peak of a child process.

use crate::error::FieldError;
use crate::scene::Scene;
use crate::shell::config::MeshSpec;

/// The program itself, its tables and buffers, before any part \[B\].
pub const BASE_BYTES: f64 = 16.0e6;
/// One fluid element with its share of nodes and faces \[B\] (measured 189 B per element between
/// 40³ and 80³ grids after issue 13's second round, 22 words of 8 B; was 564–593 B).
pub const FLUID_BYTES_PER_ELEMENT: f64 = 250.0;
/// One shell element with its share of nodes \[B\] (measured 398–442 B on 300² and 600² meshes).
pub const SHELL_BYTES_PER_ELEMENT: f64 = 550.0;
/// A cable node's state (about 300 B in `src/cable/`, rounded up).
pub const CABLE_BYTES_PER_NODE: f64 = 400.0;
/// One history value: 8 B in memory and the row's share of its vector header \[B\].
pub const HISTORY_BYTES_PER_VALUE: f64 = 12.0;
/// One number as CSV text, with its comma (the longest `f64` text is 24 characters) \[B\].
pub const TEXT_BYTES_PER_VALUE: f64 = 25.0;
/// Columns a history row may have, for estimates made before the parts are built.
pub const HISTORY_COLUMNS_BOUND: f64 = 64.0;

/// The memory available to this process \[B\] and where that figure comes from: the smallest of
/// `MemAvailable` (`/proc/meminfo`), the room left under the cgroup's limit (v2 `memory.max`,
/// v1 `memory.limit_in_bytes`), and `POROUS_FSI_MEMORY_LIMIT` (bytes) when set.
pub fn available_memory() -> Option<(f64, String)> {
    let mut best: Option<(f64, String)> = None;
    let mut take = |bytes: f64, from: String| {
        if bytes.is_finite() && bytes >= 0.0 && best.as_ref().map_or(true, |(b, _)| bytes < *b) {
            best = Some((bytes, from));
        }
    };
    if let Some(v) = std::env::var("POROUS_FSI_MEMORY_LIMIT").ok().and_then(|s| s.trim().parse::<f64>().ok()) {
        take(v, "POROUS_FSI_MEMORY_LIMIT".into());
    }
    if let Ok(info) = std::fs::read_to_string("/proc/meminfo") {
        if let Some(kb) = info.lines().find_map(|l| l.strip_prefix("MemAvailable:")).and_then(first_number) {
            take(kb * 1024.0, "MemAvailable in /proc/meminfo".into());
        }
    }
    for (limit, usage, from) in cgroup_files() {
        let read = |p: &str| std::fs::read_to_string(p).ok().and_then(|s| s.trim().parse::<f64>().ok());
        // "max" (v2) and the v1 "no limit" value (about 2^63) do not parse or are huge: no limit.
        if let (Some(l), Some(u)) = (read(&limit), read(&usage)) {
            if l < 1e18 {
                take((l - u).max(0.0), from);
            }
        }
    }
    best
}

fn first_number(s: &str) -> Option<f64> {
    s.split_whitespace().next()?.parse().ok()
}

/// (limit file, usage file, description) of this process's memory cgroup, v2 and v1.
fn cgroup_files() -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    let Ok(groups) = std::fs::read_to_string("/proc/self/cgroup") else { return out };
    for line in groups.lines() {
        let mut f = line.splitn(3, ':');
        let (_, controllers, path) = (f.next(), f.next().unwrap_or(""), f.next().unwrap_or(""));
        let path = path.trim_end_matches('/');
        if controllers.is_empty() {
            let d = format!("/sys/fs/cgroup{path}");
            out.push((
                format!("{d}/memory.max"),
                format!("{d}/memory.current"),
                format!("the cgroup limit {d}/memory.max"),
            ));
        } else if controllers.split(',').any(|c| c == "memory") {
            for d in [format!("/sys/fs/cgroup/memory{path}"), "/sys/fs/cgroup/memory".to_string()] {
                out.push((
                    format!("{d}/memory.limit_in_bytes"),
                    format!("{d}/memory.usage_in_bytes"),
                    format!("the cgroup limit {d}/memory.limit_in_bytes"),
                ));
            }
        }
    }
    out
}

/// Elements of a shell mesh, from its generator's parameters (saturating), without building it.
pub fn shell_elements(mesh: &MeshSpec) -> f64 {
    mesh.elements() as f64
}

/// The parts' memory \[B\] by scene key, from the scene alone (nothing is built).
pub fn parts_memory(scene: &Scene) -> Vec<(String, String, f64)> {
    let mut parts = Vec::new();
    if let Some(f) = &scene.fluid {
        let g = &f.grid;
        let cells = g.nx as f64 * g.ny as f64 * g.nz as f64;
        parts.push((
            "fluid.grid".to_string(),
            format!("{} x {} x {} = {cells:.0} elements", g.nx, g.ny, g.nz),
            cells * FLUID_BYTES_PER_ELEMENT,
        ));
    }
    for s in scene.shell_parts() {
        let e = shell_elements(&s.spec.mesh);
        parts.push((format!("{}.mesh", s.key), format!("{e:.0} elements"), e * SHELL_BYTES_PER_ELEMENT));
    }
    for (i, c) in scene.cables.iter().enumerate() {
        let n = crate::scene::cables::node_count(&c.config) as f64;
        parts.push((format!("cables[{i}]"), format!("{n:.0} nodes"), n * CABLE_BYTES_PER_NODE));
    }
    parts
}

/// Human-readable bytes: `25.3 GB`, `812 MB`.
pub fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.0} kB", b / 1e3)
    }
}

/// The estimate of the whole run's memory \[B\]: the parts plus `extra` (the history kept in memory).
pub fn memory_estimate(scene: &Scene, extra: f64) -> f64 {
    BASE_BYTES + parts_memory(scene).iter().map(|p| p.2).sum::<f64>() + extra
}

/// Refuses a scene whose estimated memory exceeds the memory available, naming its largest part.
pub fn check_memory(scene: &Scene, history_bytes: f64, errs: &mut Vec<FieldError>) {
    let total = memory_estimate(scene, history_bytes);
    let Some((avail, from)) = available_memory() else { return };
    if total <= avail {
        return;
    }
    let parts = parts_memory(scene);
    let largest = parts.iter().max_by(|a, b| a.2.total_cmp(&b.2));
    let (path, value) = match largest {
        Some((p, v, b)) if *b >= history_bytes => (p.clone(), format!("{v}, about {}", bytes(*b))),
        _ => (
            "run.history_every".to_string(),
            format!("{}, a history of about {}", scene.run.history_every, bytes(history_bytes)),
        ),
    };
    errs.push(FieldError::new(
        path,
        value,
        format!(
            "a run that fits in the memory available: the estimate is {} in all, {} is available ({from}); \
             see \"Limits and estimates\" in spec/scene-format.md",
            bytes(total),
            bytes(avail)
        ),
    ));
}

/// The output's size \[B\]: history and fields as CSV, VTK frames.
pub struct OutputEstimate {
    pub history_rows: f64,
    pub history_columns: f64,
    pub bytes: f64,
}

/// Estimates the outputs of `steps` steps.
pub fn output_estimate(scene: &Scene, steps: f64, history_columns: usize) -> OutputEstimate {
    let run = &scene.run;
    let rows = (steps / run.history_every as f64).floor() + 2.0;
    let cols = history_columns as f64;
    let mut b = rows * cols * TEXT_BYTES_PER_VALUE;
    let fluid_cells = scene.fluid.as_ref().map_or(0.0, |f| f.grid.nx as f64 * f.grid.ny as f64 * f.grid.nz as f64);
    let shell_elements: f64 = scene.shell_parts().iter().map(|s| shell_elements(&s.spec.mesh)).sum();
    b += fluid_cells * 9.0 * TEXT_BYTES_PER_VALUE;
    if scene.output.vtk_every > 0 {
        let frames = (steps / scene.output.vtk_every as f64).floor() + 2.0;
        // Binary VTK: 4 cell values and a velocity per fluid cell; a shell's points, quads and
        // a few fields, all as 4- or 8-byte numbers.
        let cable_nodes: f64 = scene.cables.iter().map(|c| crate::scene::cables::node_count(&c.config) as f64).sum();
        b += frames * (fluid_cells * 64.0 + shell_elements * 160.0 + cable_nodes * 80.0);
    }
    OutputEstimate { history_rows: rows, history_columns: cols, bytes: b }
}

/// Largest magnitude a history value may reach \[SI\]: far above any quantity of a parachute scene
/// (energies of a 10⁴ m² canopy at 10³ m/s are about 10¹⁰ J), far below the f64 overflow, so that
/// finite but absurd growth is caught before it turns into inf and NaN.
pub const RUNAWAY: f64 = 1e60;

/// True for columns where +inf means "no limit" (a stable step that does not exist): a time [s]
/// named a step or a limit. The unit is part of the test because the part's name comes first
/// (`width_kinetic_energy [J]`, `bandwidth_max_tension [N]` must stay watched).
fn may_be_infinite(column: &str) -> bool {
    column.ends_with("[s]") && (column.contains("dt") || column.contains("limit"))
}

/// Watches the history rows for values that are not finite or beyond [`RUNAWAY`].
pub struct Runaway {
    columns: Vec<String>,
}

impl Runaway {
    pub fn new(columns: &[String]) -> Self {
        Self { columns: columns.to_vec() }
    }

    /// The diagnosis of the first bad value of a row, if any.
    pub fn check(&self, row: &[f64]) -> Option<String> {
        for (c, &v) in self.columns.iter().zip(row) {
            if v.is_nan() || (v.is_infinite() && !(v > 0.0 && may_be_infinite(c))) {
                return Some(format!("`{c}` = {v} at the end of the step (not a finite number)"));
            }
            if v.is_finite() && v.abs() > RUNAWAY {
                return Some(format!(
                    "`{c}` = {v:e} at the end of the step: runaway growth beyond {RUNAWAY:e} (a finite but absurd value)"
                ));
            }
        }
        None
    }
}

/// Growth of one step beyond which an energy is a runaway: more than [`GROWTH`] times its value of
/// the step before, and more than [`GROWTH_OVER_SCALE`] times every energy of that step.
pub const GROWTH: f64 = 100.0;
pub const GROWTH_OVER_SCALE: f64 = 10.0;

/// Watches the energies of the parts' rows step by step (closures C73): an explicit instability
/// multiplies them by orders of magnitude per step, physics does not (a start from rest grows
/// like t², a factor 4 from the first step to the second). An energy that jumps by more than
/// [`GROWTH`] in one step to more than [`GROWTH_OVER_SCALE`] times the largest energy of the step
/// before stops the run, long before it reaches [`RUNAWAY`]. An energy is judged only from a
/// value at or above the watch's floor (closures C120): below it, it is too small beside the
/// model's own energies to judge (a threshold set well above round-off).
pub struct Growth {
    energies: Vec<(usize, String)>,
    previous: Option<Vec<f64>>,
    floor: f64,
}

impl Growth {
    /// Every energy judged (floor 0).
    pub fn new(columns: &[String]) -> Self {
        Self::with_floor(columns, 0.0)
    }

    /// An energy is judged only when its value of the step before is at least `floor` \[J\].
    pub fn with_floor(columns: &[String], floor: f64) -> Self {
        let energies =
            columns.iter().enumerate().filter(|(_, c)| c.ends_with("[J]")).map(|(j, c)| (j, c.clone())).collect();
        Self { energies, previous: None, floor }
    }

    /// The round-off floor of a model (C120): [`f64::EPSILON`] × the largest |energy| of its
    /// history row `row` (columns `columns`) at t = 0. A fabric at rest in a fluid at rest first
    /// moves by round-off of the fluid's energies, from 1e-33 J up by orders of magnitude a step.
    pub fn round_off_floor(columns: &[String], row: &[f64]) -> f64 {
        let largest = columns
            .iter()
            .zip(row)
            .filter(|(c, v)| c.ends_with("[J]") && v.is_finite())
            .map(|(_, v)| v.abs())
            .fold(0.0, f64::max);
        f64::EPSILON * largest
    }

    /// The diagnosis when an energy of `row` grew like a runaway since the last row given.
    pub fn check(&mut self, row: &[f64]) -> Option<String> {
        let now: Vec<f64> = self.energies.iter().map(|&(j, _)| row[j].abs()).collect();
        let verdict = self.previous.as_ref().and_then(|prev| {
            let scale = prev.iter().copied().fold(0.0, f64::max);
            self.energies.iter().zip(now.iter().zip(prev)).find_map(|((_, c), (&e, &p))| {
                (p > 0.0 && p >= self.floor && e > GROWTH * p && e > GROWTH_OVER_SCALE * scale).then(|| {
                    format!(
                        "`{c}` grew from {p:e} to {e:e} in one step (more than {GROWTH}x, and {GROWTH_OVER_SCALE}x every energy of the step before): runaway growth"
                    )
                })
            })
        });
        self.previous = Some(now);
        verdict
    }
}

/// Refuses a part whose stable step is 0 or NaN at t = 0: some value of its section overflows or
/// underflows f64, and every Δt would be "too large".
pub fn check_limits(model: &crate::model::Model, errs: &mut Vec<FieldError>) {
    let mut limits: Vec<(String, f64, String)> =
        model.parts().iter().map(|p| (p.name().to_string(), p.stable_dt(), p.limit_name())).collect();
    for (c, limit) in model.couplings.iter().zip(model.coupling_limits()) {
        limits.push((c.name.clone(), limit, "the coupling's explicit drag limit 2 m_r / k".into()));
    }
    for (name, limit, what) in limits {
        // NaN is refused with 0.
        if limit.is_nan() || limit <= 0.0 {
            errs.push(FieldError::new(
                name.clone(),
                format!("a stable time step of {limit:e} s at t = 0"),
                format!("values whose stable step is a positive time ({what}): a value of [{name}] overflows or underflows 64-bit floats"),
            ));
        }
    }
}

/// The initial state: every fluid element with ρ > 0, p > 0 and finite energies, every history
/// value at t = 0 finite (a bad initial state is bad input, exit 2, not an unstable run).
pub fn check_initial(scene: &Scene, model: &mut crate::model::Model, errs: &mut Vec<FieldError>) {
    if let Some(f) = &model.fluid {
        let key = if scene.fluid.as_ref().is_some_and(|s| !s.perturbations.is_empty()) {
            "fluid.perturbations"
        } else {
            "fluid.initial"
        };
        let bad = f.fluid.element_fields().enumerate().find(|(_, r)| {
            let (rho, p, e) = (r[3], r[4], r[5]);
            let speed2 = r[6] * r[6] + r[7] * r[7] + r[8] * r[8];
            !(rho.is_finite() && rho > 0.0 && p.is_finite() && p > 0.0 && e.is_finite())
                || !((rho * e).is_finite() && speed2.is_finite())
        });
        if let Some((k, r)) = bad {
            errs.push(FieldError::new(
                key,
                format!(
                    "rho = {:e} kg/m^3, p = {:e} Pa, e = {:e} J/kg at t = 0 in element {k} ({:e}, {:e}, {:e}) m",
                    r[3], r[4], r[5], r[0], r[1], r[2]
                ),
                "an initial state with rho > 0, p > 0 and finite energies in every element (fluid.initial, fluid.regions, fluid.perturbations together)",
            ));
            return;
        }
    }
    let columns = model.history_columns();
    let row = model.history_preview(0.0, 0.0);
    if let Some(d) = Runaway::new(&columns).check(&row) {
        let part = columns
            .iter()
            .zip(&row)
            .find(|(c, v)| Runaway::new(&[c.to_string()]).check(&[**v]).is_some())
            .map_or("(initial state)".to_string(), |(c, _)| {
                // The part (or coupling) whose column it is.
                let parts = model.parts().into_iter().map(|p| (p.name().to_string(), p.history_columns()));
                let couplings = model.couplings.iter().map(|k| (k.name.clone(), k.history_columns()));
                parts.chain(couplings).find(|(_, cols)| cols.contains(c)).map_or("(initial state)".into(), |p| p.0)
            });
        errs.push(FieldError::new(
            part,
            d.replace("at the end of the step", "at t = 0"),
            "an initial state of finite, representable values",
        ));
    }
}

/// Checks that need the parts built: the step count with the automatic Δt, the output size and
/// the memory with the history included.
pub fn check_built(scene: &Scene, model: &mut crate::model::Model, errs: &mut Vec<FieldError>) {
    let run = &scene.run;
    let columns = model.history_columns();
    let dt0 = run.dt.unwrap_or_else(|| model.auto_dt(run.safety));
    let steps = if dt0.is_infinite() { 1.0 } else { (run.end_time / dt0).ceil() };
    // NaN steps (a NaN step) are refused too.
    if run.dt.is_none() && (steps.is_nan() || steps > run.max_steps as f64) {
        errs.push(FieldError::new(
            "run.end_time",
            format!(
                "{:e} s: about {steps:.3e} steps at the automatic step {dt0:.4e} s (run.safety = {:e} x the smallest stable limit at t = 0)",
                run.end_time, run.safety
            ),
            format!(
                "at most run.max_steps = {} steps: a shorter run.end_time, a larger run.safety or a larger run.max_steps",
                run.max_steps
            ),
        ));
        return;
    }
    let out = output_estimate(scene, steps.min(run.max_steps as f64), columns.len());
    if out.bytes > scene.output.max_bytes {
        let history = out.history_rows * out.history_columns * TEXT_BYTES_PER_VALUE;
        let key = if history >= out.bytes / 2.0 { "run.history_every" } else { "output.vtk_every" };
        let value = if key == "run.history_every" { run.history_every } else { scene.output.vtk_every };
        errs.push(FieldError::new(
            key,
            format!(
                "{value}: about {} of output ({:.3e} history rows of {} columns over about {steps:.3e} steps)",
                bytes(out.bytes),
                out.history_rows,
                out.history_columns
            ),
            format!(
                "at most output.max_bytes = {:e} B of output: a larger {key}, fewer steps, or a larger output.max_bytes",
                scene.output.max_bytes
            ),
        ));
        return;
    }
    let history_memory = out.history_rows * (out.history_columns * HISTORY_BYTES_PER_VALUE + 24.0);
    check_memory(scene, history_memory, errs);
}

/// The peak resident memory of this process so far \[B\] (VmHWM of /proc/self/status).
pub fn peak_memory() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb = status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(first_number)?;
    Some(kb * 1024.0)
}

/// The estimate of a scene's run, for the run report: memory \[B\], steps, output \[B\].
pub fn estimate(scene: &Scene, model: &crate::model::Model) -> (f64, f64, f64) {
    let run = &scene.run;
    let dt0 = run.dt.unwrap_or_else(|| model.auto_dt(run.safety));
    let steps = if dt0.is_infinite() { 1.0 } else { (run.end_time / dt0).ceil() };
    let cols = model.history_columns().len();
    let out = output_estimate(scene, steps.min(run.max_steps as f64), cols);
    let history_memory = out.history_rows * (out.history_columns * HISTORY_BYTES_PER_VALUE + 24.0);
    (memory_estimate(scene, history_memory), steps, out.bytes)
}
