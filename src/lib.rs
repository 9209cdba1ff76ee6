//! surf_env: weakly compressible SPH with a rigid surfboard and the ODE foot-force controller of
//! Septiawan (2018), "An ODE control system of a rigid body on an ocean wave for a surfer
//! simulation in the SPH method". See `docs/paper-mapping.md` for equation -> code.

// Structure-of-arrays loops index several arrays with one point index.
#![allow(clippy::needless_range_loop)]

pub mod adaptive_step;
pub mod any_sim;
pub mod bench;
pub mod boundary;
pub mod cancel;
pub mod checks;
pub mod control;
pub mod coupling;
pub mod diagnostics;
pub mod dim;
pub mod episode;
pub mod error;
pub mod fluid;
pub mod kernel;
pub mod leapfrog;
pub mod metrics;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod relax;
pub mod report;
pub mod rigid;
pub mod rl;
pub mod scene;
pub mod sim;
pub mod snapshot;
pub mod stability;
pub mod stress;
pub mod validation;

#[cfg(feature = "python")]
mod python;

pub use any_sim::AnySimulation;
pub use dim::{Dim, Vector, D2, D3};
pub use error::{Result, SimError};
pub use particles::{Kind, Particles};
pub use scene::SceneConfig;
pub use sim::Simulation;
