//! Shared by the `independent_*` tests: read a golden table with its tolerance file and compare an
//! independently computed table with it, cell by cell, with the rule of spec/closures.md C9
//! (`|c − g| ≤ abs + rel·|g|`, the column's row or the `*` row). No code of the crate is used.
#![allow(dead_code)]

use std::collections::HashMap;

/// A table: header and rows of numbers.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(path: &str) -> Table {
        let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let header = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows = r.records().map(|rec| rec.unwrap().iter().map(|c| c.parse().unwrap()).collect()).collect();
        Table { header, rows }
    }

    pub fn col(&self, name: &str) -> usize {
        self.header.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"))
    }
}

/// The tolerances of `NAME.tol.csv`: (abs, rel) per column, `*` the default.
pub fn tolerances(path: &str) -> HashMap<String, (f64, f64)> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            (rec[0].to_string(), (rec[1].parse().unwrap(), rec[2].parse().unwrap()))
        })
        .collect()
}

/// Compares the named columns of `ours` (one row per golden row, or one row for a summary) with
/// the golden `dir/file.csv` under `dir/file.tol.csv`; panics at the first cell outside, naming it.
/// Returns the largest relative difference |c − g| / |g| over the cells with |g| above the
/// column's absolute tolerance (below it the value is round-off and only the absolute bound
/// means anything), and prints each column's.
pub fn compare(dir: &str, file: &str, ours: &[(String, Vec<f64>)]) -> f64 {
    let golden = Table::read(&format!("{dir}/{file}.csv"));
    let tol = tolerances(&format!("{dir}/{file}.tol.csv"));
    let mut worst = 0.0_f64;
    let mut failures = Vec::new();
    for (name, values) in ours {
        let j = golden.col(name);
        assert_eq!(values.len(), golden.rows.len(), "{file}: column {name}: row count");
        let (abs, rel) = tol.get(name.as_str()).or_else(|| tol.get("*")).copied().unwrap();
        let (mut col_worst, mut col_abs) = (0.0_f64, 0.0_f64);
        for (k, (row, &c)) in golden.rows.iter().zip(values).enumerate() {
            let g = row[j];
            let d = (c - g).abs();
            // Written so that a NaN fails.
            let pass = c == g || d <= abs + rel * g.abs(); // c == g: also ±inf (no limit)
            if !pass {
                failures.push(format!("{file} row {k} `{name}`: golden {g:e}, independent {c:e} (diff {d:.3e})"));
            }
            if g.abs() > abs && d > 0.0 && g.is_finite() {
                if std::env::var("INDEPENDENT_ROWS").is_ok() && d / g.abs() > 1e-13 {
                    eprintln!("    row {k} `{name}`: golden {g:e}, independent {c:e}, relative {:.2e}", d / g.abs());
                }
                col_worst = col_worst.max(d / g.abs());
            }
            col_abs = col_abs.max(d);
        }
        eprintln!("  {file} `{name}`: largest |diff| {col_abs:.2e}, relative {col_worst:.2e}");
        worst = worst.max(col_worst);
    }
    assert!(
        failures.is_empty(),
        "{} cells outside the tolerance:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
    worst
}

/// The scene TOML as a value.
pub fn scene(name: &str) -> toml::Value {
    let text = std::fs::read_to_string(format!("fixtures/scenes/{name}.toml")).unwrap();
    toml::Value::Table(toml::from_str::<toml::Table>(&text).unwrap())
}

/// The value at a dotted path, a number a list's index (`shells.0.thickness`); None when absent.
pub fn at<'a>(v: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    let mut cur = v;
    for k in path.split('.') {
        cur = match k.parse::<usize>() {
            Ok(i) => cur.get(i)?,
            Err(_) => cur.get(k)?,
        };
    }
    Some(cur)
}

/// A number at a dotted path (integers read as numbers); None when absent.
pub fn num(v: &toml::Value, path: &str) -> Option<f64> {
    let cur = at(v, path)?;
    cur.as_float().or_else(|| cur.as_integer().map(|i| i as f64))
}

pub fn arr(v: &toml::Value, path: &str) -> Option<Vec<f64>> {
    let cur = at(v, path)?;
    Some(cur.as_array()?.iter().map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)).unwrap()).collect())
}
/// The history columns each part writes, as spec/scene-format.md and the part pages name them, in
/// the order of the row (time and Δt first, then shell, fluid, coupling). A shell's and a
/// coupling's columns carry the part's name in front ("Column names").
pub const TIME_COLUMNS: &[&str] = &["time [s]", "dt [s]"];
pub const SHELL_QUANTITIES: &[&str] = &[
    "stable_dt [s]",
    "kinetic_energy [J]",
    "internal_energy [J]",
    "hourglass_energy [J]",
    "external_work [J]",
    "damped_energy [J]",
    "max_displacement [m]",
];
pub const FLUID_COLUMNS: &[&str] = &[
    "fluid_mass [kg]",
    "fluid_momentum_x [kg m/s]",
    "fluid_momentum_y [kg m/s]",
    "fluid_momentum_z [kg m/s]",
    "fluid_internal_energy [J]",
    "fluid_kinetic_energy [J]",
    "fluid_total_energy [J]",
    "fluid_stable_dt [s]",
];
pub const COUPLING_QUANTITIES: &[&str] = &["force_x [N]", "force_y [N]", "force_z [N]", "active [-]", "stable_dt [s]"];

/// `part`'s columns of `quantities`: `PART_quantity`.
pub fn named(part: &str, quantities: &[&str]) -> Vec<String> {
    quantities.iter().map(|q| format!("{part}_{q}")).collect()
}

/// Named columns of row-major `rows` (`names[j]` is entry j of every row), for [`compare`].
pub fn columns<S: AsRef<str>>(names: &[S], rows: &[Vec<f64>]) -> Vec<(String, Vec<f64>)> {
    names.iter().enumerate().map(|(j, c)| (c.as_ref().to_string(), rows.iter().map(|r| r[j]).collect())).collect()
}

pub mod fluid1d;
pub mod fluid3d;
pub mod shell;
