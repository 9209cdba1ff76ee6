//! Measurements against analytic and experimental references, shared by the tests and the
//! `surf-sim validate` command (docs/validation.md).

pub mod buchner;
pub mod dam_break;
pub mod elliptical_drop;
pub mod floating_box;
pub mod hydrostatic;
pub mod limits;
pub mod resolution;
