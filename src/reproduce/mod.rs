//! Reproductions of the paper's tables: each prints the paper's numbers beside ours, with the
//! difference, and writes them as CSV with a plot.

pub mod ergun;
pub mod table1;
pub mod table1_closed;

use crate::error::{Error, FieldError, Result};
use std::path::Path;

/// The names `porous-fsi reproduce` accepts.
pub const NAMES: [&str; 2] = ["ergun", "table1"];

/// Runs the reproduction `name` into `out`; returns the text to print. `ways` (table1 only): which
/// of [`table1::Way`] to run, comma-separated or `all`; default the implicit drag.
pub fn reproduce(name: &str, out: &Path, ways: Option<&str>) -> Result<String> {
    match (name, ways) {
        ("ergun", None) => ergun::reproduce(out),
        ("table1", None) => table1::reproduce(out),
        ("table1", Some(w)) => table1::reproduce_ways(out, &table1::Way::parse_list(w)?),
        ("ergun", Some(w)) => {
            Err(Error::Domain(FieldError::new("--way", w, "no --way with ergun (it applies to table1 only)")))
        }
        (other, _) => Err(Error::Domain(FieldError::new("NAME", other, format!("one of: {}", NAMES.join(", "))))),
    }
}

/// Signed relative difference `(ours − reference) / reference` in percent.
pub fn percent(ours: f64, reference: f64) -> f64 {
    100.0 * (ours - reference) / reference
}
