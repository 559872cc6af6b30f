//! Running a scene: build the parts it declares, check the time step, step them together to the
//! end, and collect the history and summary tables.
//!
//! Each part (the 0-D sheet, a shell; the fluid and the coupling in later issues) offers the same
//! few things to the loop through [`Part`]: its stable step, one step, a history row, a summary.
//! The loop takes one Δt for all parts: the scene's fixed one, or `safety` × the smallest limit.

use crate::error::{Error, FieldError, LocatedFieldError, Result};
use crate::output::Table;
use crate::scene::Scene;
use crate::sheet::Sheet;
use crate::shell::part::ShellPart;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::Path;

/// What the step loop needs of a part of the model.
pub trait Part {
    /// What the part is: `"sheet"`, `"shell"` (later `"fluid"`, `"coupling"`).
    fn name(&self) -> &'static str;
    /// The largest stable step now [s] (∞ when there is none).
    fn stable_dt(&self) -> f64;
    /// The step the automatic control takes with the scene's safety factor [s].
    fn auto_dt(&self, safety: f64) -> f64 {
        safety * self.stable_dt()
    }
    /// What the stable limit is, in words, for messages.
    fn limit_name(&self) -> String;
    /// One step of length `dt` from `time`; an error stops the run with a diagnosis.
    fn step(&mut self, dt: f64, time: f64, step: usize) -> Result<()>;
    /// Names (with units) of this part's history columns, after `time [s]` and `dt [s]`.
    fn history_columns(&self) -> Vec<String>;
    fn history_row(&self, time: f64) -> Vec<f64>;
    /// Names and values of this part's summary, after the loop's own columns.
    fn summary(&self, time: f64) -> (Vec<String>, Vec<f64>);
    /// Writes frame `k` for ParaView into `dir` (parts without a mesh write nothing).
    fn write_frame(&self, _dir: &Path, _k: usize) -> Result<()> {
        Ok(())
    }
    /// Writes the part's own end-of-run outputs (profiles, plots) into `dir`.
    fn finish(&self, _dir: &Path) -> Result<()> {
        Ok(())
    }
}

/// What a run produced. `failure` is set when the run stopped early (instability); the tables then
/// hold everything up to the last good step.
#[derive(Debug)]
pub struct RunOutput {
    pub summary: Table,
    pub history: Table,
    pub failure: Option<Error>,
}

/// The parts a validated scene declares, and only those.
pub fn build(scene: &Scene) -> std::result::Result<Vec<Box<dyn Part>>, FieldError> {
    let mut parts: Vec<Box<dyn Part>> = Vec::new();
    if let (Some(sheet), Some(porous)) = (&scene.sheet, &scene.porous) {
        let layer = porous.layer().map_err(|e| match e {
            Error::Domain(f) => f,
            other => FieldError::new("porous", other, "a valid porous law"),
        })?;
        parts.push(Box::new(Sheet::new(sheet, layer)));
    }
    if let Some(shell) = &scene.shell {
        parts.push(Box::new(ShellPart::new(shell)?));
    }
    Ok(parts)
}

/// Errors in the scene that only show once its parts are built: a selection that holds no node,
/// a fixed Δt above a stable limit, too many steps.
pub fn check_time_step(scene: &Scene) -> Vec<FieldError> {
    let parts = match build(scene) {
        Ok(p) => p,
        Err(e) => return vec![e],
    };
    let mut errs = Vec::new();
    let run = &scene.run;
    if let Some(dt) = run.dt {
        for p in &parts {
            let limit = p.stable_dt();
            if dt > limit && !run.allow_unstable_dt {
                errs.push(FieldError::new(
                    "run.dt",
                    format!("{dt:e} s"),
                    format!(
                        "<= {limit:.4e} s, {}; or run.allow_unstable_dt = true to study the instability",
                        p.limit_name()
                    ),
                ));
            }
        }
        let steps = (run.end_time / dt).ceil();
        if steps > run.max_steps as f64 {
            errs.push(FieldError::new(
                "run.dt",
                format!("{dt:e} s ({steps:.0} steps)"),
                format!("at most run.max_steps = {} steps over run.end_time", run.max_steps),
            ));
        }
    }
    errs
}

/// Runs a validated scene. VTK frames and the parts' own outputs go to `out` when given;
/// `progress` draws a progress bar on stderr when it is a terminal.
pub fn run(scene: &Scene, out: Option<&Path>, progress: bool) -> Result<RunOutput> {
    let scene_error = |fields: Vec<FieldError>| Error::Scene {
        file: "scene".into(),
        fields: fields.into_iter().map(|field| LocatedFieldError { field, location: None }).collect(),
    };
    let errs = check_time_step(scene);
    if !errs.is_empty() {
        return Err(scene_error(errs));
    }
    let mut parts = build(scene).map_err(|e| scene_error(vec![e]))?;
    let run = &scene.run;
    let vtk_dir = match (out, scene.output.vtk_every) {
        (Some(dir), n) if n > 0 => {
            let d = dir.join("vtk");
            crate::output::table::create_dir(&d)?;
            Some(d)
        }
        _ => None,
    };
    let mut frames = 0;
    let mut write_frames = |parts: &[Box<dyn Part>]| -> Result<()> {
        if let Some(d) = &vtk_dir {
            for p in parts {
                p.write_frame(d, frames)?;
            }
            frames += 1;
        }
        Ok(())
    };
    let mut columns = vec!["time [s]".to_string(), "dt [s]".to_string()];
    for p in &parts {
        columns.extend(p.history_columns());
    }
    let mut history = Table::new(columns);
    let record = |h: &mut Table, parts: &[Box<dyn Part>], t: f64, dt: f64| {
        let mut row = vec![t, dt];
        for p in parts {
            row.extend(p.history_row(t));
        }
        h.push(row);
    };
    record(&mut history, &parts, 0.0, 0.0);
    write_frames(&parts)?;
    let bar = progress_bar(progress);
    let (mut t, mut step) = (0.0_f64, 0_usize);
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0_f64);
    let mut failure = None;
    'time: while t < run.end_time * (1.0 - 1e-14) {
        if step as u64 >= run.max_steps {
            failure = Some(scene_error(vec![FieldError::new(
                "run.max_steps",
                run.max_steps,
                format!("enough steps to reach t = {} s", run.end_time),
            )]));
            break;
        }
        let wanted =
            run.dt.unwrap_or_else(|| parts.iter().map(|p| p.auto_dt(run.safety)).fold(f64::INFINITY, f64::min));
        let dt = step_length(wanted, run.end_time - t);
        for p in parts.iter_mut() {
            if let Err(e) = p.step(dt, t, step) {
                failure = Some(e);
                break 'time;
            }
        }
        t = if run.end_time - t - dt < 1e-9 * dt { run.end_time } else { t + dt };
        step += 1;
        (dt_min, dt_max) = (dt_min.min(dt), dt_max.max(dt));
        let last = t >= run.end_time;
        if step as u64 % run.history_every == 0 || last {
            record(&mut history, &parts, t, dt);
        }
        if vtk_dir.is_some() && (step as u64 % scene.output.vtk_every == 0 || last) {
            write_frames(&parts)?;
        }
        bar.set_position((1000.0 * t / run.end_time).round() as u64);
    }
    bar.finish_and_clear();
    let mut names = vec!["end_time [s]".to_string(), "steps [-]".into(), "dt_min [s]".into(), "dt_max [s]".into()];
    let mut values = vec![t, step as f64, dt_min, dt_max];
    for p in &parts {
        let (n, v) = p.summary(t);
        names.extend(n);
        values.extend(v);
    }
    let mut summary = Table::new(names);
    summary.push(values);
    if let Some(dir) = out {
        for p in &parts {
            p.finish(dir)?;
        }
    }
    Ok(RunOutput { summary, history, failure })
}

/// The step to take with `remaining` time left: the last step ends exactly at the end time, and a
/// remainder within round-off of `dt` is taken as `dt` itself.
fn step_length(dt: f64, remaining: f64) -> f64 {
    if remaining < dt * (1.0 - 1e-9) {
        remaining
    } else {
        dt
    }
}

fn progress_bar(enabled: bool) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    // Hidden automatically when stderr is not a terminal (CI, pipes).
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% of simulated time, eta {eta}").expect("valid template"),
    );
    bar
}
