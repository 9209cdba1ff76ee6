//! One controlled run of the paper's experiment: from the released board to the end time,
//! recording Z at every SPH step for (4.1) and the board's per-step row.

use crate::checks::Limit;
use crate::error::{Result, SimError};
use crate::metrics::average_positional_error;
use crate::rigid::BodyDim;
use crate::scene::steps_for;
use crate::sim::Simulation;
use serde::Serialize;

/// Why a board run stops before its time: the one rule shared by [`run_controlled`] and the
/// RL env ([`crate::rl`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The board's centre of mass left the domain.
    LeftDomain,
    /// The board turned over: |theta_hat| > pi/2.
    Capsized,
    /// The flow or the body diverged numerically.
    BlowUp,
}

impl StopReason {
    /// The name Python and the tables use.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::LeftDomain => "left_domain",
            StopReason::Capsized => "capsized",
            StopReason::BlowUp => "blow_up",
        }
    }

    /// Whether an error of a step is the flow or the body diverging (the run ends with
    /// `BlowUp`), rather than a usage error.
    pub fn is_numerical(e: &SimError) -> bool {
        matches!(
            e,
            SimError::BlowUp { .. } | SimError::Spread { .. } | SimError::NonFinite { .. }
        )
    }
}

/// Whether the board of `sim` has left the domain or capsized after the last step.
pub fn board_stop<D: BodyDim>(sim: &Simulation<D>) -> Option<StopReason> {
    let board = sim.board.as_ref()?;
    if sim.board_outside() {
        Some(StopReason::LeftDomain)
    } else if board.record.theta_hat.abs() > std::f64::consts::FRAC_PI_2 {
        Some(StopReason::Capsized)
    } else {
        None
    }
}

/// How a controlled run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// The board's centre of mass left the domain at this control time.
    LeftDomain { time: f64 },
    /// The board turned over: |theta_hat| > pi/2 at this control time.
    Capsized { time: f64 },
    /// The flow or the body diverged.
    BlowUp { step: u64, time: f64, cause: String },
}

#[derive(Clone, Debug, Serialize)]
pub struct EpisodeResult {
    pub target_z: Option<f64>,
    /// Z(m tau), m = 0..=Upsilon, from the release on.
    pub z: Vec<f64>,
    /// (4.1) over `z`, if a target is set.
    pub positional_error: Option<f64>,
    pub outcome: Outcome,
    pub wall_seconds: f64,
    /// The board's CSV rows (header: `Board::csv_header()`), time counted from the release.
    pub rows: Vec<String>,
}

/// Runs `sim` (whose board is released at or before its current time) for `duration` seconds
/// of control, calling `progress` after each step.
pub fn run_controlled<D: BodyDim>(
    sim: &mut Simulation<D>,
    duration: f64,
    mut progress: impl FnMut(&Simulation<D>),
) -> Result<EpisodeResult> {
    Limit::NonNegative
        .check(duration)
        .map_err(|e| SimError::argument("duration", e.to_string()))?;
    let board = sim.board.as_ref().ok_or_else(|| {
        SimError::argument(
            "scene",
            format!("scene `{}` has no [board]", sim.config.name),
        )
    })?;
    if !board.is_released(sim.time) {
        return Err(SimError::argument(
            "time",
            format!(
                "the board is released at t = {} but the run is at t = {}: relax first",
                board.release_time, sim.time
            ),
        ));
    }
    let target_z = sim.config.control.as_ref().map(|c| c.target_z);
    let start = sim.time;
    let started = std::time::Instant::now();
    let steps = steps_for(duration, sim.dt());
    let mut z = vec![board.z()];
    let mut rows = Vec::with_capacity(steps as usize + 1);
    let mut outcome = Outcome::Completed;
    for _ in 0..steps {
        match sim.step() {
            Ok(()) => {}
            Err(SimError::BlowUp { step, time, cause }) => {
                outcome = Outcome::BlowUp { step, time, cause };
                break;
            }
            Err(e) => return Err(e),
        }
        let board = sim.board.as_ref().expect("checked above");
        rows.push(board.csv_row(sim.time - start));
        z.push(board.z());
        progress(sim);
        let t = sim.time - start;
        match board_stop(sim) {
            Some(StopReason::LeftDomain) => {
                outcome = Outcome::LeftDomain { time: t };
                break;
            }
            Some(StopReason::Capsized) => {
                outcome = Outcome::Capsized { time: t };
                break;
            }
            _ => {}
        }
    }
    Ok(EpisodeResult {
        target_z,
        positional_error: target_z.and_then(|t| average_positional_error(&z, t)),
        z,
        outcome,
        wall_seconds: started.elapsed().as_secs_f64(),
        rows,
    })
}
