//! Outputs: CSV tables (written whole or not at all) and PNG plots.

pub mod plot;
pub mod table;

pub use table::Table;
