//! The surfer's control (paper Section 2.3): the ODE controller (2.7), the foot-force law
//! (2.11)-(2.13), the source of the ratio T (ODE, external / RL, none), the linearised
//! model (2.8) used to choose the gains, and the map from an agent's action to T.

mod action_map;
mod error;
mod foot_forces;
mod linear_model;
mod ode_controller;
mod ode_law;
mod t_source;

pub use action_map::ActionMap;
pub use error::ControlError;
pub use foot_forces::{FootForceParams, FootLoads};
pub use linear_model::{LinearModel, LinearSample, DEFAULT_MU_0};
pub use ode_controller::{OdeController, OdeGains};
pub use ode_law::{OdeLaw, PAPER_POLES};
pub use t_source::TSource;
