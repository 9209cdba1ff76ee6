//! N envs stepped in one call with rayon, and their results as one structure of arrays.

use super::env::{Env, Kick, StepResult};
use super::observation::RawObs;
use super::spec::{limits, EnvSpec};
use crate::cancel::Cancel;
use crate::error::{Result, SimError};
use rayon::prelude::*;
use std::sync::Arc;

/// What to do with one env in a batched call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Step with this action.
    Step(f64),
    /// Reset with (Z~, warm-up steps, start kick) instead of stepping.
    Reset {
        target_z: f64,
        warmup: u32,
        kick: Kick,
    },
    /// Leave untouched (a partial reset's other envs); its current observation is returned.
    Idle,
}

/// The results of a batched call, one entry per env. Envs that were reset or idle report their
/// current state with reward 0, both flags false, T = NaN, no substeps and reason "reset" or
/// "idle".
#[derive(Clone, Debug, Default)]
pub struct BatchResult {
    pub obs: Vec<RawObs>,
    pub reward: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub time: Vec<f64>,
    pub z: Vec<f64>,
    pub ratio: Vec<f64>,
    pub substeps: Vec<u32>,
    pub reason: Vec<&'static str>,
    pub message: Vec<String>,
    pub trace: Vec<Vec<f64>>,
    pub penalty: Vec<f64>,
    pub target_z: Vec<f64>,
}

impl BatchResult {
    fn with_capacity(n: usize) -> Self {
        Self {
            obs: Vec::with_capacity(n),
            reward: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            time: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
            ratio: Vec::with_capacity(n),
            substeps: Vec::with_capacity(n),
            reason: Vec::with_capacity(n),
            message: Vec::with_capacity(n),
            trace: Vec::with_capacity(n),
            penalty: Vec::with_capacity(n),
            target_z: Vec::with_capacity(n),
        }
    }

    fn push_step(&mut self, o: StepResult, target_z: f64) {
        self.obs.push(o.obs);
        self.reward.push(o.reward);
        self.terminated.push(o.terminated());
        self.truncated.push(o.truncated());
        self.time.push(o.time);
        self.z.push(o.z);
        self.ratio.push(o.ratio);
        self.substeps.push(o.substeps);
        self.reason.push(o.end.name());
        self.message.push(o.message);
        self.trace.push(o.trace);
        self.penalty.push(o.penalty);
        self.target_z.push(target_z);
    }

    fn push_unstepped(&mut self, env: &Env, reason: &'static str) {
        self.obs.push(env.observation());
        self.reward.push(0.0);
        self.terminated.push(false);
        self.truncated.push(false);
        // After a reset, t is the episode's start.
        self.time.push(env.time().unwrap_or(env.episode_start()));
        self.z.push(env.last_z());
        self.ratio.push(f64::NAN);
        self.substeps.push(0);
        self.reason.push(reason);
        self.message.push(String::new());
        self.trace.push(Vec::new());
        self.penalty.push(0.0);
        self.target_z.push(env.target_z());
    }
}

/// N independent envs of one spec.
pub struct Batch {
    pub envs: Vec<Env>,
}

impl Batch {
    pub fn new(spec: EnvSpec, num_envs: usize) -> Result<Self> {
        if num_envs == 0 || num_envs > limits::MAX_ENVS {
            return Err(SimError::argument(
                "num_envs",
                format!("must be between 1 and {}, got {num_envs}", limits::MAX_ENVS),
            ));
        }
        // The scene is loaded and checked once; the other envs copy it.
        let first = Env::new(spec)?;
        let mut envs: Vec<Env> = (1..num_envs).map(|_| first.fresh_copy()).collect();
        envs.insert(0, first);
        Ok(Self { envs })
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Relaxes once (or reads the cache) and shares the snapshot with every env.
    pub fn prepare(&mut self, cancel: &Cancel) -> Result<()> {
        self.relaxed(cancel).map(|_| ())
    }

    /// Uses a relaxed snapshot made elsewhere for every env ([`Env::use_relaxed`]).
    pub fn use_relaxed(&mut self, bytes: Arc<Vec<u8>>) -> Result<()> {
        self.envs[0].use_relaxed(bytes.clone())?;
        for e in &mut self.envs[1..] {
            e.share_relaxed(bytes.clone());
        }
        Ok(())
    }

    /// The relaxed snapshot the envs share (relaxing, or reading the cache, the first time).
    pub fn relaxed(&mut self, cancel: &Cancel) -> Result<Arc<Vec<u8>>> {
        let b = self.envs[0].ensure_relaxed(cancel)?;
        for e in &mut self.envs {
            e.share_relaxed(b.clone());
        }
        Ok(b)
    }

    /// One batched call: `commands[i]` for env i. With at least one env per thread the batch
    /// fills the pool by itself: each env is stepped in one task with its own loops serial
    /// (no nested jobs); with fewer envs than threads their loops are split over the idle
    /// threads as well. Results do not depend on it.
    pub fn step(&mut self, commands: &[Command], cancel: &Cancel) -> Result<BatchResult> {
        let n = self.envs.len();
        if commands.len() != n {
            return Err(SimError::argument(
                "actions",
                format!("expected {n} entries (one per env), got {}", commands.len()),
            ));
        }
        if let Some((i, a)) = commands.iter().enumerate().find_map(|(i, c)| match c {
            Command::Step(a) if !a.is_finite() => Some((i, *a)),
            _ => None,
        }) {
            return Err(SimError::argument(
                "action",
                format!("env {i}: must be finite, got {a}"),
            ));
        }
        if commands.iter().any(|c| matches!(c, Command::Reset { .. })) {
            self.prepare(cancel)?;
        }
        let serial = n >= rayon::current_num_threads();
        let results: Vec<Result<Option<StepResult>>> = self
            .envs
            .par_iter_mut()
            .zip(commands.par_iter())
            .map(|(e, c)| {
                let mut run = || match *c {
                    Command::Step(a) => e.step(a, cancel).map(Some),
                    Command::Reset {
                        target_z,
                        warmup,
                        kick,
                    } => e.reset(target_z, warmup, kick, cancel).map(|_| None),
                    Command::Idle => Ok(None),
                };
                if serial {
                    crate::exec::serially(run)
                } else {
                    run()
                }
            })
            .collect();
        let mut out = BatchResult::with_capacity(n);
        for (i, r) in results.into_iter().enumerate() {
            let env = &self.envs[i];
            match r {
                Ok(Some(step)) => out.push_step(step, env.target_z()),
                Ok(None) => out.push_unstepped(
                    env,
                    if matches!(commands[i], Command::Reset { .. }) {
                        "reset"
                    } else {
                        "idle"
                    },
                ),
                Err(SimError::Argument { name, message }) => {
                    return Err(SimError::Argument {
                        name,
                        message: format!("env {i}: {message}"),
                    })
                }
                Err(e) => return Err(e),
            }
        }
        Ok(out)
    }

    /// (t, Z, V, theta^, omega, Y) of every env's board, NaN before its first reset.
    pub fn board_states(&self) -> Vec<[f64; 6]> {
        self.envs
            .iter()
            .map(|e| e.board_state().unwrap_or([f64::NAN; 6]))
            .collect()
    }
}
