//! CSV numbers read back to the same 64-bit float, so golden files lose nothing and another
//! implementation reading them sees our exact values.

use porous_fsi::output::table::{format_number, Table};
use quickcheck::quickcheck;

quickcheck! {
    /// Any finite f64 written by the tables parses back to the identical bits.
    fn number_text_round_trips(x: f64) -> bool {
        !x.is_finite() || format_number(x).parse::<f64>().map(|y| y.to_bits() == x.to_bits()).unwrap_or(false)
    }
}

#[test]
fn extreme_magnitudes_use_exponent_form() {
    assert_eq!(format_number(1e-300), "1e-300");
    assert_eq!(format_number(2.5e20), "2.5e20");
    assert_eq!(format_number(0.0001016), "0.0001016");
    assert_eq!(format_number(794.5848), "794.5848");
    assert_eq!(format_number(f64::NAN), "NaN");
}

#[test]
fn table_written_and_read_back_is_the_same() {
    let mut t = Table::new(["time [s]", "value [Pa]"]);
    t.push(vec![0.0, 1.0 / 3.0]);
    t.push(vec![1e-7, -2.0e12]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.csv");
    t.write(&path).unwrap();
    let mut r = csv::Reader::from_path(&path).unwrap();
    assert_eq!(r.headers().unwrap().iter().collect::<Vec<_>>(), vec!["time [s]", "value [Pa]"]);
    let rows: Vec<Vec<f64>> =
        r.records().map(|rec| rec.unwrap().iter().map(|s| s.parse().unwrap()).collect()).collect();
    assert_eq!(rows, t.rows);
}
