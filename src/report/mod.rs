//! Reports of the command line's experiments: the rows, tables and CSV files that `surf-sim`
//! prints and writes, kept in the library so that tests and the Python baselines can reach them.

pub mod baseline;

pub use baseline::{BaselineRow, BaselineRun};
