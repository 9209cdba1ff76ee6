//! Snapshots: the full state of a simulation, saved once (e.g. after the paper's relaxation)
//! and restored for every controlled run. Restoring and stepping gives bitwise the trajectory of
//! a run that never stopped.
//!
//! Format (version 1): the 8 bytes `SURFSNAP`, then a postcard-encoded [`SnapshotFile`]:
//! format version, crate version, dimension, scene name, the scene as TOML, and the state
//! (time, step, counters, the leapfrog start flag, every point, the board). A snapshot is
//! refused if its format version differs, its dimension differs, or the physics of the scene it
//! was taken from (everything but `time.end`, `output` and `[control]`) differs from the scene
//! it is restored into. `[control]` may differ, so one relaxed flow serves every controlled run.

use crate::boundary::BoundaryCounters;
use crate::coupling::Board;
use crate::error::{Result, SimError};
use crate::particles::Particles;
use crate::rigid::BodyDim;
use crate::scene::{ControlConfig, SceneConfig};
use crate::sim::Simulation;
use serde::{Deserialize, Serialize};
use std::path::Path;

const MAGIC: &[u8; 8] = b"SURFSNAP";
pub const FORMAT_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
struct SnapshotFile<D: BodyDim> {
    format_version: u32,
    crate_version: String,
    dimension: u32,
    scene_name: String,
    scene_toml: String,
    /// Postcard writes a nested struct as its fields in order: the same bytes as when these
    /// fields stood here one by one.
    state: SavedState<D>,
}

/// What a snapshot holds of a simulation's state.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
struct SavedState<D: BodyDim> {
    time: f64,
    step: u64,
    counters: BoundaryCounters,
    started: bool,
    /// The step taken last (differs from the scene's with `[time.adaptive]`).
    dt_last: f64,
    particles: Particles<D>,
    board: Option<Board<D>>,
}

/// The scene with what does not change the state removed.
fn physics_of(scene: &SceneConfig) -> SceneConfig {
    let mut s = scene.clone();
    s.time.end = 0.0;
    s.output = Default::default();
    s.control = None;
    s.probes.clear();
    s.description.clear();
    s
}

/// A digest of what a snapshot must share with a scene to be restored into it (`physics_of`):
/// FNV-1a over its TOML, stable across runs and builds. Names the cached relaxed snapshot, so
/// scenes that differ in physics (`--set` overrides) keep separate files instead of evicting
/// each other's.
pub fn physics_digest(scene: &SceneConfig) -> u64 {
    physics_of(scene)
        .to_toml()
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
}

/// The refusal of a snapshot of scene `saved` for scene `scene` with other physics.
fn physics_differ(saved: &str, scene: &str) -> SimError {
    SimError::Snapshot(format!(
        "taken from scene `{saved}` whose physics differs from scene `{scene}` (only time.end, output and [control] may differ)"
    ))
}

/// A snapshot decoded and checked against a scene once: [`Simulation::restart`] puts a
/// simulation of that scene in its state again and again without decoding it (an env's
/// reset).
#[derive(Clone, Debug)]
pub struct SnapshotState<D: BodyDim> {
    /// The physics of the scene it was taken from (`physics_of`).
    physics: SceneConfig,
    /// The `[control]` of that scene: the board's controller state holds under it only.
    control: Option<ControlConfig>,
    state: SavedState<D>,
}

impl<D: BodyDim> SnapshotState<D> {
    /// Decodes snapshot `bytes`, refused (with the reason) unless they are a snapshot of this
    /// format and dimension whose scene has the physics of `scene`.
    pub fn decode(bytes: &[u8], scene: &SceneConfig) -> Result<Self> {
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(SimError::Snapshot(
                "not a surf_env snapshot (bad magic bytes)".into(),
            ));
        }
        let version = postcard::take_from_bytes::<u32>(&bytes[MAGIC.len()..])
            .map(|(v, _)| v)
            .ok();
        if version != Some(FORMAT_VERSION) {
            return Err(SimError::Snapshot(format!(
                "format version {version:?} is not the supported version {FORMAT_VERSION}; re-create the snapshot"
            )));
        }
        let file: SnapshotFile<D> = postcard::from_bytes(&bytes[MAGIC.len()..]).map_err(|e| {
            SimError::Snapshot(format!(
                "the snapshot is damaged or of another dimension: {e}"
            ))
        })?;
        if file.dimension as usize != D::N {
            return Err(SimError::Snapshot(format!(
                "the snapshot is {}D, the scene is {}",
                file.dimension,
                D::NAME
            )));
        }
        let saved = SceneConfig::from_toml(&file.scene_toml)?;
        let physics = physics_of(&saved);
        if physics != physics_of(scene) {
            return Err(physics_differ(&file.scene_name, &scene.name));
        }
        Ok(Self {
            physics,
            control: saved.control,
            state: file.state,
        })
    }
}

impl<D: BodyDim> Simulation<D> {
    /// The state as snapshot bytes.
    pub fn snapshot_bytes(&self) -> Result<Vec<u8>> {
        let file = SnapshotFile::<D> {
            format_version: FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            dimension: D::N as u32,
            scene_name: self.config.name.clone(),
            scene_toml: self.config.to_toml(),
            state: SavedState {
                time: self.time,
                step: self.step,
                counters: self.counters,
                started: self.started,
                dt_last: self.dt_last,
                particles: self.particles.clone(),
                board: self.board.clone(),
            },
        };
        let mut out = MAGIC.to_vec();
        out.extend(
            postcard::to_stdvec(&file)
                .map_err(|e| SimError::Snapshot(format!("encoding failed: {e}")))?,
        );
        Ok(out)
    }

    pub fn save_snapshot(&self, path: &Path) -> Result<()> {
        let bytes = self.snapshot_bytes()?;
        std::fs::write(path, bytes)
            .map_err(|e| SimError::io(format!("writing snapshot {}", path.display()), e))
    }

    /// A simulation of `config` in the state of the snapshot. If `config`'s `[control]` equals
    /// the snapshot's, the controller state is restored too (an exact continuation); otherwise
    /// the new control starts fresh at the restored time.
    pub fn from_snapshot_bytes(config: SceneConfig, bytes: &[u8]) -> Result<Self> {
        let state = SnapshotState::decode(bytes, &config)?;
        let mut sim = Simulation::<D>::new(config)?;
        sim.restart(&state)?;
        sim.expect_moved_flow();
        Ok(sim)
    }

    /// Puts this simulation in the state of `state`, as [`Self::from_snapshot_bytes`] of its
    /// scene would: the same trajectory from here, bit for bit. What the step keeps between
    /// steps (buffers, the list build's choices) stays, so a restart allocates little (an
    /// env's reset). Refused if this scene's physics differs from the snapshot's.
    pub fn restart(&mut self, snapshot: &SnapshotState<D>) -> Result<()> {
        if physics_of(&self.config) != snapshot.physics {
            return Err(physics_differ(&snapshot.physics.name, &self.config.name));
        }
        let same_control = snapshot.control == self.config.control;
        let state = &snapshot.state;
        match (&mut self.board, &state.board) {
            (Some(board), Some(saved)) => {
                if same_control {
                    board.clone_from(saved);
                } else {
                    // The scene's control afresh, as a new board of this scene has it.
                    board.reset_control(&self.config)?;
                    board.adopt_body_state(saved);
                }
            }
            (None, None) => {}
            _ => {
                return Err(SimError::Snapshot(
                    "board presence differs between snapshot and scene".into(),
                ))
            }
        }
        self.time = state.time;
        self.step = state.step;
        self.counters = state.counters;
        self.started = state.started;
        self.dt_last = state.dt_last;
        self.particles.clone_from(&state.particles);
        self.timings = Default::default();
        Ok(())
    }

    pub fn load_snapshot(config: SceneConfig, path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| SimError::io(format!("reading snapshot {}", path.display()), e))?;
        Self::from_snapshot_bytes(config, &bytes)
    }
}
