//! Reproductions of the paper's tables: each prints the paper's numbers beside ours, with the
//! difference, and writes them as CSV with a plot.

pub mod ergun;

use crate::error::{Error, FieldError, Result};
use std::path::Path;

/// The names `porous-fsi reproduce` accepts.
pub const NAMES: [&str; 1] = ["ergun"];

/// Runs the reproduction `name` into `out`; returns the text to print.
pub fn reproduce(name: &str, out: &Path) -> Result<String> {
    match name {
        "ergun" => ergun::reproduce(out),
        other => Err(Error::Domain(FieldError::new("NAME", other, format!("one of: {}", NAMES.join(", "))))),
    }
}

/// Signed relative difference `(ours − reference) / reference` in percent.
pub fn percent(ours: f64, reference: f64) -> f64 {
    100.0 * (ours - reference) / reference
}
