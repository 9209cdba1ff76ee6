//! One RL episode over a board scene: restored from the relaxed snapshot at each reset,
//! warmed up at equal feet, then stepped `control_interval` SPH steps per action.

use super::observation::{self, scaled, RawObs};
use super::relaxed;
use super::reward::{charged_error, early_end_penalty, interval_reward, worst_error};
use super::spec::EnvSpec;
use crate::any_sim::{dispatch, AnySimulation, AnySnapshotState};
use crate::cancel::Cancel;
use crate::dim::flow_axis;
use crate::episode::{board_stop, StopReason};
use crate::error::{Result, SimError};
use crate::rigid::BodyDim;
use crate::scene::SceneConfig;
use crate::sim::Simulation;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Why a step's episode is over, or that it goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpisodeEnd {
    Running,
    /// Terminated early.
    Stopped(StopReason),
    /// Truncated at the episode's length.
    TimeLimit,
}

impl EpisodeEnd {
    /// "" while running, else the name Python shows in `info["reason"]`.
    pub fn name(self) -> &'static str {
        match self {
            EpisodeEnd::Running => "",
            EpisodeEnd::Stopped(r) => r.name(),
            EpisodeEnd::TimeLimit => "time_limit",
        }
    }
}

/// A start perturbation given to the board after the warm-up: `offset` (m) added to Z and
/// `pitch` (rad) to theta_hat (the pose, about the centre of mass), then `velocity` (m/s)
/// added to dZ/dt and `pitch_rate` (rad/s) to the angular velocity about x.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kick {
    pub velocity: f64,
    pub pitch_rate: f64,
    pub offset: f64,
    pub pitch: f64,
}

impl Kick {
    pub const NONE: Kick = Kick {
        velocity: 0.0,
        pitch_rate: 0.0,
        offset: 0.0,
        pitch: 0.0,
    };

    /// Refuses a kick that is not finite or beyond [`super::spec::limits`].
    pub fn check(self) -> Result<Self> {
        use super::spec::limits::{
            MAX_KICK_OFFSET, MAX_KICK_PITCH, MAX_KICK_PITCH_RATE, MAX_KICK_VELOCITY,
        };
        for (name, v, max, unit) in [
            ("start_velocity", self.velocity, MAX_KICK_VELOCITY, "m/s"),
            (
                "start_pitch_rate",
                self.pitch_rate,
                MAX_KICK_PITCH_RATE,
                "rad/s",
            ),
            ("start_offset", self.offset, MAX_KICK_OFFSET, "m"),
            ("start_pitch", self.pitch, MAX_KICK_PITCH, "rad"),
        ] {
            if !(v.is_finite() && v.abs() <= max) {
                return Err(SimError::argument(
                    name,
                    format!("must be finite with |value| <= {max} {unit}, got {v}"),
                ));
            }
        }
        Ok(self)
    }
}

/// The result of one action.
#[derive(Clone, Debug)]
pub struct StepResult {
    pub obs: RawObs,
    /// The interval's reward, the early-end penalty included.
    pub reward: f64,
    pub end: EpisodeEnd,
    /// The blow-up's message, if any.
    pub message: String,
    /// Simulation time after the step (for a blow-up: where the last good step ended).
    pub time: f64,
    pub z: f64,
    /// Mean T over the interval's steps.
    pub ratio: f64,
    /// SPH steps taken (fewer than the interval at the time limit or an early end).
    pub substeps: u32,
    /// Z after every SPH step, if the env records traces.
    pub trace: Vec<f64>,
    /// The early-end penalty included in `reward` (0 unless terminated).
    pub penalty: f64,
}

impl StepResult {
    pub fn terminated(&self) -> bool {
        matches!(self.end, EpisodeEnd::Stopped(_))
    }

    pub fn truncated(&self) -> bool {
        self.end == EpisodeEnd::TimeLimit
    }
}

/// What one run of SPH steps did.
struct Interval {
    steps: u32,
    abs_error_sum: f64,
    ratio_sum: f64,
    trace: Vec<f64>,
    stop: Option<StopReason>,
    message: String,
}

/// The episode's counters, kept apart from the simulation so that a pickled env restores them.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Progress {
    target_z: f64,
    y_rest: f64,
    episode_steps: u64,
    episode_start: f64,
    last_obs: RawObs,
    finished: bool,
}

impl Progress {
    /// No episode yet: Z~ is the scene's.
    fn before_reset(config: &SceneConfig) -> Self {
        Progress {
            target_z: config.control.as_ref().map_or(0.0, |c| c.target_z),
            finished: true,
            ..Default::default()
        }
    }
}

/// One environment.
pub struct Env {
    pub spec: EnvSpec,
    config: SceneConfig,
    relaxed: Option<Arc<Vec<u8>>>,
    /// The relaxed snapshot decoded, which every reset restarts the simulation from.
    start: Option<Arc<AnySnapshotState>>,
    sim: Option<AnySimulation>,
    max_steps: u64,
    scale: RawObs,
    progress: Progress,
}

impl Env {
    pub fn new(spec: EnvSpec) -> Result<Self> {
        let config = spec.scene_config()?;
        let max_steps = spec.max_steps(&config);
        let scale = observation::obs_scale(&config);
        Ok(Self {
            spec,
            progress: Progress::before_reset(&config),
            config,
            relaxed: None,
            start: None,
            sim: None,
            max_steps,
            scale,
        })
    }

    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }

    pub fn obs_scale(&self) -> RawObs {
        self.scale
    }

    pub fn target_z(&self) -> f64 {
        self.progress.target_z
    }

    /// Simulation time now (None before the first reset or after a blow-up).
    pub fn time(&self) -> Option<f64> {
        self.sim.as_ref().map(|s| s.time())
    }

    /// The scaled observation of the current state.
    pub fn observation(&self) -> RawObs {
        scaled(&self.progress.last_obs, &self.scale)
    }

    /// The largest |Z - Z~| a board inside the domain can have at this episode's target:
    /// the error a capsize or a blow-up is charged with.
    pub fn worst_error(&self) -> f64 {
        let (d, axis) = (&self.config.domain, flow_axis(self.config.dimension));
        worst_error(d.min[axis], d.max[axis], self.progress.target_z)
    }

    /// Z where the board last stood (after the last good step).
    pub fn last_z(&self) -> f64 {
        self.progress.last_obs[0] + self.progress.target_z
    }

    /// Simulation time at the episode's start (after the warm-up).
    pub fn episode_start(&self) -> f64 {
        self.progress.episode_start
    }

    /// The relaxed snapshot (relaxing the scene, or reading the cache, the first time).
    pub fn ensure_relaxed(&mut self, cancel: &Cancel) -> Result<Arc<Vec<u8>>> {
        if let Some(b) = &self.relaxed {
            return Ok(b.clone());
        }
        let b = relaxed::relaxed_bytes(&self.config, &self.spec.cache_dir, cancel)?;
        self.relaxed = Some(b.clone());
        Ok(b)
    }

    /// Shares a relaxed snapshot already made (every env of a batch uses one copy).
    pub fn share_relaxed(&mut self, bytes: Arc<Vec<u8>>) {
        self.relaxed = Some(bytes);
        self.start = None;
    }

    /// The relaxed snapshot decoded (decoding it the first time).
    fn start_state(&mut self, cancel: &Cancel) -> Result<Arc<AnySnapshotState>> {
        if let Some(s) = &self.start {
            return Ok(s.clone());
        }
        let bytes = self.ensure_relaxed(cancel)?;
        let state = Arc::new(AnySnapshotState::decode(&bytes, &self.config)?);
        self.start = Some(state.clone());
        Ok(state)
    }

    /// Uses `bytes`, a relaxed snapshot made elsewhere (another process or machine, e.g. sent
    /// through a cluster's object store), instead of relaxing; refused, with the reason, if it
    /// is not a snapshot of this scene's physics.
    pub fn use_relaxed(&mut self, bytes: Arc<Vec<u8>>) -> Result<()> {
        self.restore_sim(&bytes, self.progress.target_z)?;
        self.relaxed = Some(bytes);
        self.start = None;
        Ok(())
    }

    /// Restores the relaxed state with target Z~ = `target_z`, then runs `warmup` SPH steps at
    /// T = 0.5 (equal feet, whatever the mode) and gives the board `kick` before the episode
    /// starts; the controller starts after it, from theta(0) = theta^. Returns the scaled
    /// observation.
    pub fn reset(
        &mut self,
        target_z: f64,
        warmup: u32,
        kick: Kick,
        cancel: &Cancel,
    ) -> Result<RawObs> {
        let kick = kick.check()?;
        if !target_z.is_finite() {
            return Err(SimError::argument(
                "target_z",
                format!("must be finite, got {target_z}"),
            ));
        }
        if warmup > super::spec::limits::MAX_WARMUP_STEPS {
            return Err(SimError::argument(
                "warmup_steps",
                format!(
                    "must be at most {} SPH steps, got {warmup}",
                    super::spec::limits::MAX_WARMUP_STEPS
                ),
            ));
        }
        let start = self.start_state(cancel)?;
        // The last episode's simulation restarts in place, keeping its buffers: the same
        // trajectory as a new one restored from the snapshot, without building the scene.
        let mut sim = match self.sim.take() {
            Some(mut sim) => {
                dispatch!(&mut sim, s => aim(&mut s.config, target_z));
                sim.restart(&start)?;
                sim
            }
            None => {
                let mut config = self.config.clone();
                aim(&mut config, target_z);
                AnySimulation::from_state(config, &start)?
            }
        };
        self.progress.finished = true;
        self.progress.target_z = target_z;
        let (obs, w, start) = dispatch!(&mut sim, s => {
            let y_rest = s.board.as_ref().expect("board").body_position_y();
            self.progress.y_rest = y_rest;
            let mut obs = observation::observe(s, target_z, y_rest);
            board_mut(s).hold_ratio(Some(0.5));
            let w = advance(s, warmup, target_z, y_rest, false, &mut obs, cancel)?;
            board_mut(s).hold_ratio(None);
            if kick != Kick::NONE {
                let board = s.board.as_mut().expect("board");
                let Kick { offset, pitch, velocity, pitch_rate } = kick;
                board.perturb(&mut s.particles, offset, pitch, velocity, pitch_rate)?;
                obs = observation::observe(s, target_z, y_rest);
            }
            (obs, w, s.time)
        });
        if let Some(stop) = w.stop {
            return Err(SimError::argument(
                "warmup_steps",
                format!(
                    "the start perturbation of {warmup} steps already ended the episode ({}{}); use fewer warm-up steps",
                    stop.name(),
                    if w.message.is_empty() { String::new() } else { format!(": {}", w.message) }
                ),
            ));
        }
        self.progress.episode_start = start;
        self.sim = Some(sim);
        self.progress.episode_steps = 0;
        self.progress.last_obs = obs;
        self.progress.finished = false;
        Ok(scaled(&obs, &self.scale))
    }

    /// One action: `control_interval` SPH steps (fewer at the time limit or when the episode
    /// ends). `action` is T in `external` mode, the residual dT in `ode_residual`, ignored
    /// otherwise.
    pub fn step(&mut self, action: f64, cancel: &Cancel) -> Result<StepResult> {
        if self.progress.finished || self.sim.is_none() {
            return Err(SimError::argument(
                "step",
                "the episode has ended (or never started): call reset() first",
            ));
        }
        if !action.is_finite() {
            return Err(SimError::argument(
                "action",
                format!("must be finite, got {action}"),
            ));
        }
        let n = (self.max_steps - self.progress.episode_steps)
            .min(self.spec.control_interval as u64) as u32;
        let worst = self.worst_error();
        let p = &mut self.progress;
        let (target, y_rest, trace) = (p.target_z, p.y_rest, self.spec.record_trace);
        let prev_z = p.last_obs[0] + target;
        let mut last = p.last_obs;
        let takes_action = self.spec.takes_action();
        let sim = self.sim.as_mut().expect("checked");
        let iv = dispatch!(sim, s => {
            if takes_action {
                board_mut(s).set_external_ratio(action)?;
            }
            advance(s, n, target, y_rest, trace, &mut last, cancel)
        });
        let iv = match iv {
            Ok(iv) => iv,
            Err(e) => {
                p.finished = true;
                self.sim = None;
                return Err(e);
            }
        };
        p.last_obs = last;
        p.episode_steps += iv.steps as u64;
        let end = match iv.stop {
            Some(r) => EpisodeEnd::Stopped(r),
            None if p.episode_steps >= self.max_steps => EpisodeEnd::TimeLimit,
            None => EpisodeEnd::Running,
        };
        p.finished = end != EpisodeEnd::Running;
        let mut reward = interval_reward(iv.abs_error_sum, iv.steps, prev_z - target);
        let penalty = match iv.stop {
            Some(reason) => {
                let left = self.max_steps.saturating_sub(p.episode_steps);
                let error = charged_error(reason, last[0], worst);
                early_end_penalty(left, self.spec.control_interval, error, self.spec.discount)
            }
            None => 0.0,
        };
        reward += penalty;
        let sim = self.sim.as_ref().expect("checked");
        let blew_up = iv.stop == Some(StopReason::BlowUp);
        let out = StepResult {
            obs: scaled(&last, &self.scale),
            reward,
            end,
            message: iv.message,
            time: if blew_up {
                p.episode_start + p.episode_steps as f64 * self.config.time.dt
            } else {
                sim.time()
            },
            z: last[0] + target,
            ratio: if iv.steps > 0 {
                iv.ratio_sum / iv.steps as f64
            } else {
                dispatch!(sim, s => s.board.as_ref().expect("board").record.ratio)
            },
            substeps: iv.steps,
            trace: iv.trace,
            penalty,
        };
        if blew_up {
            // The state of the failed step is not trustworthy: drop it.
            self.sim = None;
        }
        Ok(out)
    }

    /// (t, Z, V, theta^, omega, Y) of the board now, None without a state.
    pub fn board_state(&self) -> Option<[f64; 6]> {
        dispatch!(self.sim.as_ref()?, s => observation::board_state(s))
    }

    /// The board's outline in the side view, None without a state.
    pub fn board_outline(&self) -> Option<[[f64; 2]; 4]> {
        dispatch!(self.sim.as_ref()?, s => observation::board_outline(s))
    }

    /// Every point in the side view (y, z, speed) and its kind, None without a state.
    pub fn side_view(&self) -> Option<(Vec<[f32; 3]>, Vec<u8>)> {
        Some(dispatch!(self.sim.as_ref()?, s => observation::side_view(s)))
    }

    /// The env's state: the simulation's snapshot and the episode's counters, from which
    /// [`Env::restore`] continues bitwise as this env would.
    pub fn state_bytes(&self) -> Result<Vec<u8>> {
        let sim = self.sim.as_ref().map(|s| s.snapshot_bytes()).transpose()?;
        postcard::to_stdvec(&(&self.progress, sim))
            .map_err(|e| SimError::Snapshot(format!("encoding the env's state failed: {e}")))
    }

    /// Puts back a state of [`Env::state_bytes`] taken from an env of the same spec.
    pub fn restore(&mut self, state: &[u8]) -> Result<()> {
        let (progress, sim): (Progress, Option<Vec<u8>>) = postcard::from_bytes(state)
            .map_err(|e| SimError::Snapshot(format!("the env's state is damaged: {e}")))?;
        self.sim = sim
            .map(|bytes| self.restore_sim(&bytes, progress.target_z))
            .transpose()?;
        self.progress = progress;
        Ok(())
    }

    /// A simulation restored from snapshot `bytes` of this env's scene, aiming at `target_z`.
    fn restore_sim(&self, bytes: &[u8], target_z: f64) -> Result<AnySimulation> {
        let mut config = self.config.clone();
        aim(&mut config, target_z);
        AnySimulation::from_snapshot_bytes(config, bytes)
    }

    /// A new env of the same spec and (already loaded) scene, sharing the relaxed snapshot,
    /// before its first reset.
    pub fn fresh_copy(&self) -> Env {
        Env {
            spec: self.spec.clone(),
            config: self.config.clone(),
            relaxed: self.relaxed.clone(),
            start: self.start.clone(),
            sim: None,
            max_steps: self.max_steps,
            scale: self.scale,
            progress: Progress::before_reset(&self.config),
        }
    }

    /// An independent env in this env's state: it continues bitwise as this one would.
    pub fn try_clone(&self) -> Result<Env> {
        let mut copy = self.fresh_copy();
        copy.restore(&self.state_bytes()?)?;
        Ok(copy)
    }
}

/// Sets the scene's target Z~ (its `[control]`, which the spec requires).
fn aim(config: &mut SceneConfig, target_z: f64) {
    config
        .control
        .as_mut()
        .expect("checked by the spec")
        .target_z = target_z;
}

fn board_mut<D: BodyDim>(s: &mut Simulation<D>) -> &mut crate::coupling::Board<D> {
    s.board.as_mut().expect("board scenes only")
}

/// Advances up to `n` SPH steps, stopping when the board leaves the domain, capsizes or the
/// flow blows up. `last_obs` is updated after every good step, so it never holds the state
/// of a step that blew up.
fn advance<D: BodyDim>(
    sim: &mut Simulation<D>,
    n: u32,
    target_z: f64,
    y_rest: f64,
    trace: bool,
    last_obs: &mut RawObs,
    cancel: &Cancel,
) -> Result<Interval> {
    let mut out = Interval {
        steps: 0,
        abs_error_sum: 0.0,
        ratio_sum: 0.0,
        trace: Vec::new(),
        stop: None,
        message: String::new(),
    };
    for _ in 0..n {
        cancel.check("the env step")?;
        match sim.step() {
            Ok(()) => {}
            Err(e) if StopReason::is_numerical(&e) => {
                out.stop = Some(StopReason::BlowUp);
                out.message = e.to_string();
                break;
            }
            Err(e) => return Err(e),
        }
        let obs = observation::observe(sim, target_z, y_rest);
        if !obs.iter().all(|x| x.is_finite()) {
            out.stop = Some(StopReason::BlowUp);
            out.message = format!(
                "non-finite board state at step {} (t = {:.6} s)",
                sim.step, sim.time
            );
            break;
        }
        *last_obs = obs;
        let b = sim.board.as_ref().expect("board scenes only");
        out.steps += 1;
        out.abs_error_sum += (b.z() - target_z).abs();
        out.ratio_sum += b.record.ratio;
        if trace {
            out.trace.push(b.z());
        }
        if let Some(stop) = board_stop(sim) {
            out.stop = Some(stop);
            break;
        }
    }
    Ok(out)
}
