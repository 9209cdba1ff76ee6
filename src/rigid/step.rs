//! The numbers a body step takes ([`StepParams`], like rapier's `IntegrationParameters`) and
//! what it reports ([`StepInfo`]).

use serde::{Deserialize, Serialize};

use super::error::{invalid, positive, RigidError};

/// The time step and the settings of Omelyan's iteration (3.18), checked once where they are
/// made: a body step takes them as they are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepParams {
    dt: f64,
    tolerance: f64,
    max_iterations: u32,
}

impl StepParams {
    /// `dt` and `tolerance` must be finite and > 0, `max_iterations` >= 1. (3.18) is iterated
    /// until the max-norm change of omega_hat is below `tolerance` (rad/s), at most
    /// `max_iterations` times; the 2D step is explicit and uses neither.
    pub fn new(dt: f64, tolerance: f64, max_iterations: u32) -> Result<Self, RigidError> {
        positive("time step dt", dt)?;
        positive("iteration tolerance", tolerance)?;
        if max_iterations == 0 {
            return Err(invalid("max_iterations", ">= 1", 0));
        }
        Ok(Self {
            dt,
            tolerance,
            max_iterations,
        })
    }

    /// The same iteration with the time step `dt` (finite and > 0): an adaptive step's.
    pub fn with_dt(self, dt: f64) -> Result<Self, RigidError> {
        positive("time step dt", dt)?;
        Ok(Self { dt, ..self })
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
    pub fn max_iterations(&self) -> u32 {
        self.max_iterations
    }
}

/// What one [`super::RigidBody::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Fixed-point iterations of (3.18) performed (0 in 2D, where none are needed).
    pub iterations: u32,
    /// Whether the last iteration changed omega_hat by less than the tolerance (always true
    /// in 2D).
    pub converged: bool,
    /// Max-norm change of omega_hat in the last iteration.
    pub last_change: f64,
}

impl StepInfo {
    /// The explicit step of the 2D slice: no iteration.
    pub(crate) const EXPLICIT: Self = Self {
        iterations: 0,
        converged: true,
        last_change: 0.0,
    };
}
