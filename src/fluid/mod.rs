//! The paper's weakly compressible fluid equations, one file per equation.

pub mod artificial_viscosity;
pub mod continuity;
pub mod momentum;
pub mod tait;

pub use tait::Tait;
