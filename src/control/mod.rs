//! The surfer's control (paper Section 2.3): the ODE controller (2.7), the foot-force law
//! (2.11)-(2.13), the source of the ratio T (ODE, external / RL, none) and the linearised
//! model (2.8) used to choose the gains.

mod error;
mod foot_forces;
mod linear_model;
mod ode_controller;
mod t_source;

pub use error::ControlError;
pub use foot_forces::{FootForceParams, FootLoads};
pub use linear_model::{LinearModel, LinearSample, DEFAULT_MU_0};
pub use ode_controller::{OdeController, OdeGains};
pub use t_source::TSource;
