//! A simulation of either dimension, chosen by the scene at run time.

use crate::diagnostics::Diagnostics;
use crate::dim::{D2, D3};
use crate::error::{Result, SimError};
use crate::output;
use crate::scene::SceneConfig;
use crate::sim::{PhaseTimings, Simulation};
use crate::snapshot::SnapshotState;
use std::path::Path;

pub enum AnySimulation {
    D2(Simulation<D2>),
    D3(Simulation<D3>),
}

/// A decoded snapshot ([`SnapshotState`]) of either dimension.
#[derive(Clone, Debug)]
pub enum AnySnapshotState {
    D2(SnapshotState<D2>),
    D3(SnapshotState<D3>),
}

impl AnySnapshotState {
    /// Decodes snapshot `bytes` of a scene with the physics of `scene` (see
    /// [`SnapshotState::decode`]).
    pub fn decode(bytes: &[u8], scene: &SceneConfig) -> Result<Self> {
        Ok(match scene.dimension {
            2 => AnySnapshotState::D2(SnapshotState::decode(bytes, scene)?),
            _ => AnySnapshotState::D3(SnapshotState::decode(bytes, scene)?),
        })
    }
}

/// Runs `$body` with `$s` bound to the simulation of whichever dimension `$self` holds.
macro_rules! dispatch {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            $crate::any_sim::AnySimulation::D2($s) => $body,
            $crate::any_sim::AnySimulation::D3($s) => $body,
        }
    };
}
pub(crate) use dispatch;

impl AnySimulation {
    pub fn new(config: SceneConfig) -> Result<Self> {
        config.validate()?;
        Ok(match config.dimension {
            2 => AnySimulation::D2(Simulation::new(config)?),
            _ => AnySimulation::D3(Simulation::new(config)?),
        })
    }

    /// Restores a snapshot (see [`Simulation::from_snapshot_bytes`]) in the scene's dimension.
    pub fn from_snapshot_bytes(config: SceneConfig, bytes: &[u8]) -> Result<Self> {
        Ok(match config.dimension {
            2 => AnySimulation::D2(Simulation::from_snapshot_bytes(config, bytes)?),
            _ => AnySimulation::D3(Simulation::from_snapshot_bytes(config, bytes)?),
        })
    }

    /// A simulation of `config` in `state` (as [`Self::from_snapshot_bytes`] of its bytes).
    pub fn from_state(config: SceneConfig, state: &AnySnapshotState) -> Result<Self> {
        let mut sim = Self::new(config)?;
        sim.restart(state)?;
        dispatch!(&mut sim, s => s.expect_moved_flow());
        Ok(sim)
    }

    /// Puts the simulation in `state` ([`Simulation::restart`]).
    pub fn restart(&mut self, state: &AnySnapshotState) -> Result<()> {
        match (self, state) {
            (AnySimulation::D2(s), AnySnapshotState::D2(t)) => s.restart(t),
            (AnySimulation::D3(s), AnySnapshotState::D3(t)) => s.restart(t),
            (s, t) => Err(SimError::Snapshot(format!(
                "the snapshot is {}D, the scene is {}D",
                match t {
                    AnySnapshotState::D2(_) => 2,
                    AnySnapshotState::D3(_) => 3,
                },
                s.config().dimension
            ))),
        }
    }

    pub fn snapshot_bytes(&self) -> Result<Vec<u8>> {
        dispatch!(self, s => s.snapshot_bytes())
    }

    pub fn step(&mut self) -> Result<()> {
        dispatch!(self, s => s.step())
    }

    pub fn time(&self) -> f64 {
        dispatch!(self, s => s.time)
    }

    pub fn steps(&self) -> u64 {
        dispatch!(self, s => s.step)
    }

    pub fn dt(&self) -> f64 {
        dispatch!(self, s => s.dt())
    }

    pub fn config(&self) -> &SceneConfig {
        dispatch!(self, s => &s.config)
    }

    pub fn point_count(&self) -> usize {
        dispatch!(self, s => s.particles.len())
    }

    pub fn diagnostics(&self) -> Diagnostics {
        dispatch!(self, s => s.diagnostics())
    }

    pub fn timings(&self) -> PhaseTimings {
        dispatch!(self, s => s.timings)
    }

    /// The board's CSV header and its last row (time since the release), if there is a board.
    pub fn board_row(&self) -> Option<(&'static str, String)> {
        dispatch!(self, s => s.board.as_ref().map(|b| (b.header(), b.csv_row(s.time - b.release_time))))
    }

    pub fn board_outside(&self) -> bool {
        dispatch!(self, s => s.board_outside())
    }

    /// The scene's pressure probes: the header of `probes.csv` and the row of the present state;
    /// `None` for a scene without probes.
    pub fn probe_row(&self) -> Option<(String, String)> {
        dispatch!(self, s => {
            let probes = output::Probes::from_scene(&s.config);
            (!probes.is_empty()).then(|| (probes.csv_header(), probes.csv_row(s)))
        })
    }

    pub fn write_vtu(&self, path: &Path) -> Result<()> {
        dispatch!(self, s => output::write_vtu(path, &s.particles, s.eos(), s.config.plane))
    }
}
