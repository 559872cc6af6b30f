//! Running a scene: build the parts it declares, check the time step, step to the end, and collect
//! the history and summary tables.

use crate::error::{Error, FieldError, Result};
use crate::output::Table;
use crate::scene::{DragUpdate, Scene};
use crate::sheet::Sheet;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// What a run produced. `failure` is set when the run stopped early (instability); the tables then
/// hold everything up to the last good step.
#[derive(Debug)]
pub struct RunOutput {
    pub summary: Table,
    pub history: Table,
    pub failure: Option<Error>,
}

/// Errors in the scene that only show once its parts are built: a fixed Δt above the stable limit.
pub fn check_time_step(scene: &Scene) -> Vec<FieldError> {
    let mut errs = Vec::new();
    let Some(sheet) = build_sheet(scene) else { return errs };
    let run = &scene.run;
    if let Some(dt) = run.dt {
        let limit = sheet.stable_dt();
        if dt > limit && !run.allow_unstable_dt {
            errs.push(FieldError::new(
                "run.dt",
                format!("{dt:e} s"),
                format!(
                    "<= {limit:.4e} s, the explicit Ergun drag limit 2m/k of the sheet at its initial velocity \
                     (k = A e (a + 2b|v|)); or sheet.drag_update = \"implicit\"; or run.allow_unstable_dt = true \
                     to study the instability"
                ),
            ));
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

fn build_sheet(scene: &Scene) -> Option<Sheet> {
    let layer = scene.porous.as_ref()?.layer().ok()?;
    Some(Sheet::new(scene.sheet.as_ref()?, layer))
}

const SHEET_HISTORY: [&str; 9] = [
    "time [s]",
    "dt [s]",
    "velocity [m/s]",
    "exact_velocity [m/s]",
    "position [m]",
    "exact_position [m]",
    "pressure_drop [Pa]",
    "drag_force [N]",
    "kinetic_energy [J]",
];

/// Runs a validated scene. `progress` draws a progress bar on stderr when it is a terminal.
pub fn run(scene: &Scene, progress: bool) -> Result<RunOutput> {
    let errs = check_time_step(scene);
    if !errs.is_empty() {
        return Err(Error::Scene {
            file: "scene".into(),
            fields: errs.into_iter().map(|field| crate::error::LocatedFieldError { field, location: None }).collect(),
        });
    }
    let mut sheet = build_sheet(scene).ok_or_else(|| Error::Read {
        file: "scene".into(),
        message: "the scene has no part to run (validate it first)".into(),
    })?;
    let run = &scene.run;
    let bar = progress_bar(progress, run.end_time);
    let mut history = Table::new(SHEET_HISTORY);
    let record = |h: &mut Table, s: &Sheet, t: f64, dt: f64| {
        let v = s.velocity;
        h.push(vec![
            t,
            dt,
            v,
            s.exact_velocity(t),
            s.position,
            s.exact_position(t),
            s.layer.pressure_drop(v),
            s.force(v),
            0.5 * s.mass * v * v,
        ]);
    };
    record(&mut history, &sheet, 0.0, 0.0);
    let (mut t, mut step) = (0.0_f64, 0_usize);
    let (mut dt_min, mut dt_max, mut err_max) = (f64::INFINITY, 0.0_f64, 0.0_f64);
    let mut failure = None;
    while t < run.end_time * (1.0 - 1e-14) {
        if step as u64 >= run.max_steps {
            failure = Some(Error::Scene {
                file: "scene".into(),
                fields: vec![crate::error::LocatedFieldError {
                    field: FieldError::new(
                        "run.max_steps",
                        run.max_steps,
                        format!("enough steps to reach t = {} s", run.end_time),
                    ),
                    location: None,
                }],
            });
            break;
        }
        let dt = step_length(run.dt.unwrap_or_else(|| sheet.auto_dt(run.safety)), run.end_time - t);
        if let Err(e) = sheet.step(dt, t, step) {
            failure = Some(e);
            break;
        }
        t = if run.end_time - t - dt < 1e-9 * dt { run.end_time } else { t + dt };
        step += 1;
        (dt_min, dt_max) = (dt_min.min(dt), dt_max.max(dt));
        err_max = err_max.max((sheet.velocity - sheet.exact_velocity(t)).abs() / sheet.v0.abs());
        if step as u64 % run.history_every == 0 || t >= run.end_time {
            record(&mut history, &sheet, t, dt);
        }
        bar.set_position(progress_units(t, run.end_time));
    }
    bar.finish_and_clear();
    let limit0 = sheet.explicit_limit(sheet.v0);
    let mut summary = Table::new([
        "end_time [s]",
        "steps [-]",
        "dt_min [s]",
        "dt_max [s]",
        "explicit_dt_limit_initial [s]",
        "implicit_drag [-]",
        "final_velocity [m/s]",
        "exact_final_velocity [m/s]",
        "max_velocity_error_relative [-]",
        "final_position [m]",
        "exact_final_position [m]",
    ]);
    summary.push(vec![
        t,
        step as f64,
        dt_min,
        dt_max,
        limit0,
        f64::from(u8::from(sheet.update == DragUpdate::Implicit)),
        sheet.velocity,
        sheet.exact_velocity(t),
        err_max,
        sheet.position,
        sheet.exact_position(t),
    ]);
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

fn progress_units(t: f64, end: f64) -> u64 {
    (1000.0 * t / end).round() as u64
}

fn progress_bar(enabled: bool, _end: f64) -> ProgressBar {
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
