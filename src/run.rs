//! Running a scene: take the model the scene was checked with, step it to the end, and collect
//! the history and summary tables.
//!
//! The model (`src/model/`) holds the parts and the coupled step; this loop picks one Δt for all
//! (the scene's fixed one, or `safety` × the smallest limit, the couplings' included), watches
//! for growth, writes the history rows and VTK frames, and replays to the last good state after
//! a failure.

use crate::error::{Error, FieldError, LocatedFieldError, Result};
pub use crate::model::{Model, Part};
use crate::output::Table;
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::Path;

/// What a run produced. `failure` is set when the run stopped early (instability); the tables then
/// hold everything up to the last good step.
#[derive(Debug)]
pub struct RunOutput {
    pub summary: Table,
    pub history: Table,
    pub failure: Option<Error>,
    /// The estimate made before the run: memory \[B\], steps, output \[B\] (`src/budget.rs`).
    pub estimate: (f64, f64, f64),
    /// Wall-clock timing report, one line per entry (stdout only: not reproducible).
    pub timing: Vec<String>,
}

/// Runs a validated scene. VTK frames and the parts' own outputs go to `out` when given;
/// `progress` draws a progress bar on stderr when it is a terminal.
///
/// A run that goes unstable stops at the failed step; its tables, `fields.csv` and the parts' end
/// outputs then hold the last good state: the model is rebuilt and the good steps replayed (the
/// run is deterministic), which costs time only after a failure and no memory (closures C73).
/// A run that reaches `run.max_steps` before `run.end_time` is refused (exit 2, nothing kept).
pub fn run(scene: &Scene, out: Option<&Path>, progress: bool) -> Result<RunOutput> {
    let scene_error = |fields: Vec<FieldError>| Error::Scene {
        file: "scene".into(),
        fields: fields.into_iter().map(|field| LocatedFieldError { field, location: None }).collect(),
    };
    // The model the scene was checked with (built and checked now when there is none).
    let mut model = scene.take_model().map_err(scene_error)?;
    let estimate = crate::budget::estimate(scene, &model);
    let vtk_dir = match (out, scene.output.vtk_every) {
        (Some(dir), n) if n > 0 => {
            let d = dir.join("vtk");
            crate::output::table::create_dir(&d)?;
            Some(d)
        }
        _ => None,
    };
    let bar = progress_bar(progress);
    let clock = std::time::Instant::now();
    let mut sink = Sink { history: None, vtk_dir, frames: 0, bar: &bar };
    let done = advance(scene, &mut model, None, &mut sink)?;
    bar.finish_and_clear();
    let mut history = sink.history.take().expect("the loop starts the history");
    let failure = done.failure;
    if failure.is_some() {
        // Back to the last good state: the same steps again, without outputs.
        model = Model::build(scene).map_err(|e| scene_error(vec![e]))?;
        let hidden = ProgressBar::hidden();
        let mut quiet = Sink { history: None, vtk_dir: None, frames: 0, bar: &hidden };
        let again = advance(scene, &mut model, Some(done.steps), &mut quiet)?;
        debug_assert!(again.failure.is_none() && again.steps == done.steps && again.t == done.t);
        // The last good state's row, when `history_every` skipped it.
        if history.rows.last().is_some_and(|r| r[0] < done.t) {
            history.push(model.history_row(done.t, done.last_dt));
        }
    }
    let (t, step) = (done.t, done.steps);
    let mut timing = vec![format!("run loop: {step} steps in {:.3} s wall clock", clock.elapsed().as_secs_f64())];
    timing.extend(model.parts().iter().filter_map(|p| p.timing_report()));
    let mut names = vec!["end_time [s]".to_string(), "steps [-]".into(), "dt_min [s]".into(), "dt_max [s]".into()];
    let mut values = vec![t, step as f64, done.dt_min, done.dt_max];
    for p in model.parts() {
        let (n, v) = p.summary(t);
        names.extend(n);
        values.extend(v);
    }
    let (n, v) = model.coupling_summary();
    names.extend(n);
    values.extend(v);
    let mut summary = Table::new(names);
    summary.push(values);
    if let Some(dir) = out {
        for p in model.parts() {
            p.finish(dir)?;
        }
        model.finish_couplings(dir)?;
    }
    Ok(RunOutput { summary, history, failure, estimate, timing })
}

/// Where the loop's outputs go: the history table and VTK frames (none during a replay).
struct Sink<'a> {
    history: Option<Table>,
    vtk_dir: Option<std::path::PathBuf>,
    frames: usize,
    bar: &'a ProgressBar,
}

/// How far the loop got: the time and number of good steps, the Δt range, and why it stopped early.
struct Done {
    t: f64,
    steps: usize,
    dt_min: f64,
    dt_max: f64,
    /// The last good step's Δt (0 before the first).
    last_dt: f64,
    failure: Option<Error>,
}

impl Sink<'_> {
    fn frame(&mut self, model: &Model) -> Result<()> {
        if let Some(d) = &self.vtk_dir {
            for p in model.parts() {
                p.write_frame(d, self.frames)?;
            }
            self.frames += 1;
        }
        Ok(())
    }
}

/// The step loop, from t = 0 to the end time, or to `stop_after` steps (a replay). The same calls in
/// the same order either way, so that a replay reaches the same state bit for bit.
fn advance(scene: &Scene, model: &mut Model, stop_after: Option<usize>, sink: &mut Sink) -> Result<Done> {
    let run = &scene.run;
    let replay = stop_after.is_some();
    let record = !replay;
    let row = model.history_row(0.0, 0.0);
    // Energies below round-off of the model's own at t = 0 are not judged (C120).
    let floor = crate::budget::Growth::round_off_floor(&model.history_columns(), &row);
    if record {
        let mut history = Table::new(model.history_columns());
        history.push(row);
        sink.history = Some(history);
        sink.frame(model)?;
    }
    let watch = crate::budget::Runaway::new(&model.history_columns());
    // The parts' own rows every step (no side effects, unlike the coupling's): for the growth watch.
    // Not the fluid's: its totals and CFL sweep cost a fair share of a step, and its own check of
    // every element (rho, p > 0) runs after each step anyway.
    fn watched(p: &&&dyn Part) -> bool {
        p.name() != "fluid"
    }
    let part_columns: Vec<String> = model.parts().iter().filter(watched).flat_map(|p| p.history_columns()).collect();
    let mut growth = crate::budget::Growth::with_floor(&part_columns, floor);
    let part_watch = crate::budget::Runaway::new(&part_columns);
    let part_row =
        |m: &Model, t: f64| -> Vec<f64> { m.parts().iter().filter(watched).flat_map(|p| p.history_row(t)).collect() };
    let _ = growth.check(&part_row(model, 0.0));
    let (mut t, mut step) = (0.0_f64, 0_usize);
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0_f64);
    let mut failure = None;
    let mut last_dt = 0.0;
    while t < run.end_time * (1.0 - 1e-14) {
        if stop_after == Some(step) {
            break;
        }
        if step as u64 >= run.max_steps && !replay {
            return Err(Error::Scene {
                file: "scene".into(),
                fields: vec![LocatedFieldError {
                    field: FieldError::new(
                        "run.max_steps",
                        format!(
                            "{} (reached at t = {t:.6e} s: the automatic step shrank during the run)",
                            run.max_steps
                        ),
                        format!("enough steps to reach run.end_time = {} s; nothing was written", run.end_time),
                    ),
                    location: None,
                }],
            });
        }
        let dt = step_length(run.dt.unwrap_or_else(|| model.auto_dt(run.safety)), run.end_time - t);
        let next_t = if run.end_time - t - dt < 1e-9 * dt { run.end_time } else { t + dt };
        if let Err(e) = model.step(dt, t, step) {
            // One convention for every part (conventions.md): the failed step's start and number.
            failure = Some(match e {
                Error::Unstable { diagnosis, .. } => Error::Unstable { time: t, step: step + 1, diagnosis },
                other => other,
            });
            break;
        }
        let last = next_t >= run.end_time;
        let row = part_row(model, next_t);
        if let Some(diagnosis) = part_watch.check(&row).or_else(|| growth.check(&row)) {
            failure = Some(Error::Unstable { time: t, step: step + 1, diagnosis });
            break;
        }
        // Rows only at the written steps: a row may update a part's own record (the coupling's
        // decay reference), so a replay makes the same calls.
        if (step as u64 + 1) % run.history_every == 0 || last {
            let row = model.history_row(next_t, dt);
            if let Some(diagnosis) = watch.check(&row) {
                failure = Some(Error::Unstable { time: t, step: step + 1, diagnosis });
                break;
            }
            if record {
                sink.history.as_mut().expect("started above").push(row);
            }
            // A channel's steady-state detector ends the run (spec/cases.md).
            if model.steady() {
                t = next_t;
                step += 1;
                (dt_min, dt_max) = (dt_min.min(dt), dt_max.max(dt));
                last_dt = dt;
                break;
            }
        }
        t = next_t;
        step += 1;
        (dt_min, dt_max) = (dt_min.min(dt), dt_max.max(dt));
        if record && sink.vtk_dir.is_some() && (step as u64 % scene.output.vtk_every == 0 || last) {
            sink.frame(model)?;
        }
        sink.bar.set_position((1000.0 * t / run.end_time).round() as u64);
        last_dt = dt;
    }
    Ok(Done { t, steps: step, dt_min, dt_max, last_dt, failure })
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
