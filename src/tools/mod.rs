//! Runs about the simulation rather than of it, kept in the library because the tests and the
//! benches use them besides `surf-sim`: the step benchmark (`bench`), the stress runs (`stress`)
//! and the measurements against references (`validation`).

pub mod bench;
pub mod stress;
pub mod validation;
