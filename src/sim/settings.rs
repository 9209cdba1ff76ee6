//! The step's parameters, resolved once from the scene when the simulation is built: what the
//! step would otherwise read from the scene's sections, or write as bare literals, every step.
//!
//! The chunk and task sizes of the step's loops are [`crate::exec`]'s (`exec/chunks.rs`): they
//! are compile-time constants, as the chunks of the pair sums fix the order their partial sums
//! are added in. The split tuner's periods and margin are in `exec/split_choice.rs`.

use crate::error::Result;
use crate::rigid::StepParams;
use crate::scene::{AdaptiveStep, BoundaryDensity, SceneConfig};

/// Relative tolerance (1e-12) of landing on the scene's end with an adaptive step: the last
/// step is shortened to end at `time.end` unless what is left is below this fraction of it (a
/// rounding remainder of the sum of the steps, not a step to take).
pub const END_TOLERANCE: f64 = 1e-12;

/// The parameters of one SPH step, the same for every step of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSettings {
    /// tau of (3.13)-(3.16) (`time.dt`), or with `[time.adaptive]` the largest step taken.
    pub dt: f64,
    /// The adaptive step's criteria (`[time.adaptive]`), or None for the fixed tau.
    pub adaptive: Option<AdaptiveStep>,
    /// The run's end (`time.end`): an adaptive step lands on it ([`END_TOLERANCE`]).
    pub end: f64,
    /// Relative tolerance of landing on `end` ([`END_TOLERANCE`]).
    pub end_tolerance: f64,
    /// Whether (3.9) is summed with u(t + tau/2) after the kick (`numerics.density_update =
    /// "staggered"`), rather than with u(t) before the accelerations.
    pub staggered: bool,
    /// Whether the arrays are reordered by cell every step (`numerics.reorder`): the same
    /// results, with the list build reading the points in slot order.
    pub reorder: bool,
    /// Whether walls and board points have neighbour lists, as they take their density from
    /// the fluid (`numerics.boundary_density` other than "reference").
    pub walls_see_fluid: bool,
    /// Whether walls and board points integrate their density (`numerics.boundary_density =
    /// "dynamic"`).
    pub dynamic_boundaries: bool,
    /// The blow-up check's density bound: |rho / rho0 - 1| above this fails the step
    /// (`numerics.max_density_error`).
    pub max_density_error: f64,
    /// Neighbours a fluid point needs for the density bound to apply to it
    /// (`numerics.density_check_min_neighbours`): a splash's lone point is not a blow-up.
    pub density_check_min_neighbours: usize,
    /// The board's body step: the scene's tau, and Omelyan's iteration (3.18) run until the
    /// max-norm change of omega_hat is below `board.tolerance` (rad/s), at most
    /// `board.max_iterations` times; None without a board. An adaptive step replaces tau
    /// ([`StepParams::with_dt`]).
    pub body: Option<StepParams>,
}

impl StepSettings {
    /// The settings of a validated scene.
    pub fn of_scene(config: &SceneConfig) -> Result<Self> {
        let numerics = &config.numerics;
        let body = match &config.board {
            Some(b) => Some(StepParams::new(
                config.time.dt,
                b.tolerance,
                b.max_iterations,
            )?),
            None => None,
        };
        Ok(Self {
            dt: config.time.dt,
            adaptive: config.time.adaptive,
            end: config.time.end,
            end_tolerance: END_TOLERANCE,
            staggered: numerics.density_update == crate::leapfrog::DensityUpdate::Staggered,
            reorder: numerics.reorder,
            walls_see_fluid: numerics.walls_see_fluid(),
            dynamic_boundaries: numerics.boundary_density == BoundaryDensity::Dynamic,
            max_density_error: numerics.max_density_error,
            density_check_min_neighbours: numerics.density_check_min_neighbours,
            body,
        })
    }
}
