//! `surf_env._core`: the pyo3 module behind the Python package `surf_env` (built by maturin
//! with `--features python`).
//!
//! [`EnvCore`] is one RL episode over a board scene: restored from the relaxed snapshot at each
//! reset, stepped `substeps` SPH steps per action with an external T (or the paper's ODE
//! controller), observed as what a surfer senses. `Env` wraps one core, `VecEnv` owns N and
//! steps them in one call with rayon. The GIL is released while Rust steps and every call is
//! run under `catch_unwind`, so a panic reaches Python as `SurfEnvError`, never as an abort.

use crate::dim::{Dim, Vector, D2, D3};
use crate::error::SimError;
use crate::particles::Kind;
use crate::relax;
use crate::scene::{ControlMode, SceneConfig};
use crate::sim::Simulation;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use rayon::prelude::*;
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pyo3::create_exception!(
    _core,
    SurfEnvError,
    PyException,
    "An error of the surf_env simulator."
);
pyo3::create_exception!(
    _core,
    BlowUpError,
    SurfEnvError,
    "The flow or the board diverged numerically (the Rust message says where and why)."
);

/// Number of observation entries.
pub const OBS_DIM: usize = 5;

/// Why an episode ended (or "" while it runs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reason {
    Running,
    LeftDomain,
    Capsized,
    BlowUp,
    TimeLimit,
}

impl Reason {
    fn name(self) -> &'static str {
        match self {
            Reason::Running => "",
            Reason::LeftDomain => "left_domain",
            Reason::Capsized => "capsized",
            Reason::BlowUp => "blow_up",
            Reason::TimeLimit => "time_limit",
        }
    }
}

fn is_numerical(e: &SimError) -> bool {
    matches!(
        e,
        SimError::BlowUp { .. } | SimError::Spread { .. } | SimError::NonFinite { .. }
    )
}

/// A Rust error as the Python exception of its kind.
fn to_py(e: SimError) -> PyErr {
    let msg = e.to_string();
    match e {
        SimError::Scene { .. }
        | SimError::Parse(_)
        | SimError::UnknownScene { .. }
        | SimError::Argument { .. }
        | SimError::Control(_) => PyValueError::new_err(msg),
        e if is_numerical(&e) => BlowUpError::new_err(msg),
        _ => SurfEnvError::new_err(msg),
    }
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".into()
    }
}

/// Runs `f` without the GIL, in `pool` if given, turning a panic into `SurfEnvError`.
fn guarded<T: Send>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    f: impl FnOnce() -> Result<T, SimError> + Send,
) -> PyResult<T> {
    let out = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| match pool {
            Some(p) => p.install(f),
            None => f(),
        }))
    });
    match out {
        Ok(r) => r.map_err(to_py),
        Err(payload) => Err(SurfEnvError::new_err(format!(
            "internal error (Rust panic, the environment must be reset): {}",
            panic_message(payload)
        ))),
    }
}

fn pool(threads: Option<usize>) -> PyResult<Option<Arc<rayon::ThreadPool>>> {
    match threads {
        None => Ok(None),
        Some(0) => Err(PyValueError::new_err(
            "num_threads must be at least 1 (or None for all cores)",
        )),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|p| Some(Arc::new(p)))
            .map_err(|e| SurfEnvError::new_err(format!("building a {n}-thread pool: {e}"))),
    }
}

/// Relaxed snapshots kept in memory for the life of the process, keyed by scene TOML and
/// cache directory: every env of one scene shares one copy.
static RELAXED: Mutex<Option<HashMap<String, Arc<Vec<u8>>>>> = Mutex::new(None);

fn relax_typed<D: Dim>(config: &SceneConfig, dir: &Path) -> Result<Vec<u8>, SimError> {
    let (sim, _) = relax::relaxed::<D>(config.clone(), dir, |_, _| {})?;
    sim.snapshot_bytes()
}

fn relaxed_bytes(config: &SceneConfig, dir: &Path) -> Result<Arc<Vec<u8>>, SimError> {
    let key = format!("{}\n{}", dir.display(), config.to_toml());
    let mut guard = RELAXED.lock().unwrap_or_else(|p| p.into_inner());
    let map = guard.get_or_insert_with(HashMap::new);
    if let Some(b) = map.get(&key) {
        return Ok(b.clone());
    }
    let bytes = Arc::new(match config.dimension {
        2 => relax_typed::<D2>(config, dir)?,
        _ => relax_typed::<D3>(config, dir)?,
    });
    map.insert(key, bytes.clone());
    Ok(bytes)
}

enum AnySim {
    D2(Simulation<D2>),
    D3(Simulation<D3>),
}

macro_rules! with_sim {
    ($sim:expr, $s:ident => $body:expr) => {
        match $sim {
            AnySim::D2($s) => $body,
            AnySim::D3($s) => $body,
        }
    };
}

/// The raw (unscaled) observation: Z - Z~, V, theta^, omega, Y - Y_rest.
fn observe<D: Dim>(sim: &Simulation<D>, target_z: f64, y_rest: f64) -> [f64; OBS_DIM] {
    let b = sim.board.as_ref().expect("board scenes only");
    [
        b.z() - target_z,
        b.v(),
        b.body.inclination_angle(),
        b.body.pitch_rate(),
        b.body_position_y() - y_rest,
    ]
}

/// What one interval of substeps did.
#[derive(Clone, Debug)]
struct Interval {
    steps: u32,
    abs_error_sum: f64,
    ratio_sum: f64,
    trace: Vec<f64>,
    reason: Reason,
    message: String,
}

/// Advances `n` SPH steps with T = `ratio` (None: the scene's own source, e.g. the ODE), stopping
/// when the board leaves the domain, capsizes or the flow blows up. `last_obs` is updated after
/// every good step, so it never holds the state of a step that blew up.
fn advance<D: Dim>(
    sim: &mut Simulation<D>,
    ratio: Option<f64>,
    n: u32,
    target_z: f64,
    y_rest: f64,
    trace: bool,
    last_obs: &mut [f64; OBS_DIM],
) -> Result<Interval, SimError> {
    let mut out = Interval {
        steps: 0,
        abs_error_sum: 0.0,
        ratio_sum: 0.0,
        trace: Vec::new(),
        reason: Reason::Running,
        message: String::new(),
    };
    for _ in 0..n {
        if let Some(t) = ratio {
            sim.board
                .as_mut()
                .expect("board scenes only")
                .set_external_ratio(t)?;
        }
        match sim.step() {
            Ok(()) => {}
            Err(e) if is_numerical(&e) => {
                out.reason = Reason::BlowUp;
                out.message = e.to_string();
                break;
            }
            Err(e) => return Err(e),
        }
        let obs = observe(sim, target_z, y_rest);
        if !obs.iter().all(|x| x.is_finite()) {
            out.reason = Reason::BlowUp;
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
        if sim.board_outside() {
            out.reason = Reason::LeftDomain;
            break;
        }
        if b.body.inclination_angle().abs() > std::f64::consts::FRAC_PI_2 {
            out.reason = Reason::Capsized;
            break;
        }
    }
    Ok(out)
}

/// The result of one env step.
#[derive(Clone, Debug)]
struct StepOut {
    obs: [f64; OBS_DIM],
    reward: f64,
    terminated: bool,
    truncated: bool,
    reason: Reason,
    message: String,
    time: f64,
    z: f64,
    ratio: f64,
    substeps: u32,
    trace: Vec<f64>,
    /// The early-end penalty included in `reward` (0 unless the episode was terminated).
    penalty: f64,
}

/// One environment: scene, relaxed snapshot, the running simulation and the episode counters.
struct EnvCore {
    config: SceneConfig,
    cache_dir: PathBuf,
    relaxed: Option<Arc<Vec<u8>>>,
    sim: Option<AnySim>,
    /// Whether the action reaches the board (T for `external`, the residual for
    /// `ode_residual`); `ode` and `none` ignore it.
    takes_action: bool,
    substeps: u32,
    max_steps: u64,
    record_trace: bool,
    scale: [f64; OBS_DIM],
    target_z: f64,
    y_rest: f64,
    episode_steps: u64,
    episode_start: f64,
    last_obs: [f64; OBS_DIM],
    finished: bool,
}

impl EnvCore {
    #[allow(clippy::too_many_arguments)]
    fn new(
        scene: &str,
        overrides: &[String],
        mode: &str,
        substeps: u32,
        episode_time: Option<f64>,
        cache_dir: PathBuf,
        record_trace: bool,
    ) -> Result<Self, SimError> {
        let mut overrides = overrides.to_vec();
        let mode_enum = match mode {
            "external" => ControlMode::External,
            "ode" => ControlMode::Ode,
            "none" => ControlMode::None,
            "ode_residual" => ControlMode::OdeResidual,
            other => {
                return Err(SimError::argument(
                    "controller",
                    format!("`{other}` is not one of \"external\" (the action sets T), \"ode\" (the paper's controller (2.7)+(2.13)), \"none\" (T = 0.5), \"ode_residual\" (the action is added to the ODE controller's T)"),
                ))
            }
        };
        let base = SceneConfig::load_with(scene, &overrides)?;
        if base.board.is_none() {
            return Err(SimError::argument(
                "scene",
                format!(
                    "scene `{}` has no [board]: use a surf_board_* scene",
                    base.name
                ),
            ));
        }
        if base.control.is_none() {
            return Err(SimError::argument(
                "scene",
                format!("scene `{}` has no [control] section", base.name),
            ));
        }
        let mode_toml = match mode_enum {
            ControlMode::External => "external",
            ControlMode::Ode => "ode",
            ControlMode::None => "none",
            ControlMode::OdeResidual => "ode_residual",
        };
        overrides.push(format!("control.mode=\"{mode_toml}\""));
        let config = SceneConfig::load_with(scene, &overrides)?;
        if substeps == 0 {
            return Err(SimError::argument(
                "substeps",
                "the control interval must be at least one SPH step",
            ));
        }
        let board = config.board.as_ref().expect("checked");
        let dt = config.time.dt;
        let episode_time = episode_time.unwrap_or(config.time.end - board.release_time);
        if !(episode_time.is_finite() && episode_time > 0.0) {
            return Err(SimError::argument(
                "episode_time",
                format!("must be a positive number of seconds, got {episode_time} (the scene's time.end - board.release_time if not given)"),
            ));
        }
        let max_steps = ((episode_time / dt).round() as u64).max(1);
        let n = config.dimension;
        let (zmin, zmax) = (config.domain.min[n - 1], config.domain.max[n - 1]);
        let speed = config
            .inflows
            .first()
            .map(|i| i.velocity.iter().map(|v| v * v).sum::<f64>().sqrt())
            .filter(|s| *s > 0.0)
            .unwrap_or(1.0);
        let thickness = board.size[n - 2];
        let scale = [
            0.5 * (zmax - zmin),
            speed,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            thickness,
        ];
        let target_z = config.control.as_ref().expect("checked").target_z;
        Ok(Self {
            config,
            cache_dir,
            relaxed: None,
            sim: None,
            takes_action: matches!(mode_enum, ControlMode::External | ControlMode::OdeResidual),
            substeps,
            max_steps,
            record_trace,
            scale,
            target_z,
            y_rest: 0.0,
            episode_steps: 0,
            episode_start: 0.0,
            last_obs: [0.0; OBS_DIM],
            finished: true,
        })
    }

    fn ensure_relaxed(&mut self) -> Result<Arc<Vec<u8>>, SimError> {
        if let Some(b) = &self.relaxed {
            return Ok(b.clone());
        }
        let b = relaxed_bytes(&self.config, &self.cache_dir)?;
        self.relaxed = Some(b.clone());
        Ok(b)
    }

    fn scaled(&self, raw: &[f64; OBS_DIM]) -> [f64; OBS_DIM] {
        let mut o = [0.0; OBS_DIM];
        for i in 0..OBS_DIM {
            o[i] = raw[i] / self.scale[i];
        }
        o
    }

    /// Restores the relaxed state with target Z~ = `target_z`, then runs `warmup` SPH steps at
    /// T = 0.5 (equal feet, whatever the mode) before the episode starts.
    fn reset(&mut self, target_z: f64, warmup: u32) -> Result<[f64; OBS_DIM], SimError> {
        if !target_z.is_finite() {
            return Err(SimError::argument(
                "target_z",
                format!("must be finite, got {target_z}"),
            ));
        }
        let bytes = self.ensure_relaxed()?;
        let mut config = self.config.clone();
        config.control.as_mut().expect("checked").target_z = target_z;
        let mut sim = match config.dimension {
            2 => AnySim::D2(Simulation::from_snapshot_bytes(config, &bytes)?),
            _ => AnySim::D3(Simulation::from_snapshot_bytes(config, &bytes)?),
        };
        self.sim = None;
        self.finished = true;
        self.target_z = target_z;
        let y_rest = with_sim!(&sim, s => s.board.as_ref().expect("board").body_position_y());
        self.y_rest = y_rest;
        let mut obs = with_sim!(&sim, s => observe(s, target_z, y_rest));
        // The warm-up (start perturbation) runs at equal feet in every mode; the controller
        // starts after it, from theta(0) = theta^.
        with_sim!(&mut sim, s => s.board.as_mut().expect("board").hold_ratio(Some(0.5)));
        let w =
            with_sim!(&mut sim, s => advance(s, None, warmup, target_z, y_rest, false, &mut obs))?;
        with_sim!(&mut sim, s => s.board.as_mut().expect("board").hold_ratio(None));
        if w.reason != Reason::Running {
            return Err(SimError::argument(
                "warmup_steps",
                format!(
                    "the start perturbation of {warmup} steps already ended the episode ({}{}); use fewer warm-up steps",
                    w.reason.name(),
                    if w.message.is_empty() { String::new() } else { format!(": {}", w.message) }
                ),
            ));
        }
        self.episode_start = with_sim!(&sim, s => s.time);
        self.sim = Some(sim);
        self.episode_steps = 0;
        self.last_obs = obs;
        self.finished = false;
        Ok(self.scaled(&obs))
    }

    /// One action: `substeps` SPH steps (fewer at the time limit or when the episode ends).
    fn step(&mut self, ratio: f64) -> Result<StepOut, SimError> {
        if self.finished || self.sim.is_none() {
            return Err(SimError::argument(
                "step",
                "the episode has ended (or never started): call reset() first",
            ));
        }
        if !ratio.is_finite() {
            return Err(SimError::argument(
                "action",
                format!("the foot-force ratio T must be finite, got {ratio}"),
            ));
        }
        let n = (self.max_steps - self.episode_steps).min(self.substeps as u64) as u32;
        let ratio = self.takes_action.then_some(ratio);
        let (target, y_rest, trace) = (self.target_z, self.y_rest, self.record_trace);
        let mut last = self.last_obs;
        let sim = self.sim.as_mut().expect("checked");
        let prev_z = last[0] + target;
        let iv = with_sim!(sim, s => advance(s, ratio, n, target, y_rest, trace, &mut last));
        let iv = match iv {
            Ok(iv) => iv,
            Err(e) => {
                self.finished = true;
                self.sim = None;
                return Err(e);
            }
        };
        self.last_obs = last;
        self.episode_steps += iv.steps as u64;
        let mut reason = iv.reason;
        let terminated = reason != Reason::Running;
        let truncated = !terminated && self.episode_steps >= self.max_steps;
        if truncated {
            reason = Reason::TimeLimit;
        }
        self.finished = terminated || truncated;
        let mut reward = if iv.steps > 0 {
            -iv.abs_error_sum / iv.steps as f64
        } else {
            -(prev_z - target).abs()
        };
        // An episode cut short (left the domain, capsized, blew up) is charged its exit error
        // for every interval it did not run, as if the board stayed where it ended: otherwise
        // leaving early would be the best way to stop losing reward.
        let penalty = if terminated {
            let remaining = self.max_steps.saturating_sub(self.episode_steps) as f64;
            -(remaining / self.substeps as f64) * (last[0]).abs()
        } else {
            0.0
        };
        reward += penalty;
        let (time, rec_ratio) = with_sim!(self.sim.as_ref().expect("checked"), s => {
            (s.time, s.board.as_ref().expect("board").record.ratio)
        });
        let out = StepOut {
            obs: self.scaled(&last),
            reward,
            terminated,
            truncated,
            reason,
            message: iv.message,
            time: if reason == Reason::BlowUp {
                self.episode_start + self.episode_steps as f64 * self.config.time.dt
            } else {
                time
            },
            z: last[0] + target,
            ratio: if iv.steps > 0 {
                iv.ratio_sum / iv.steps as f64
            } else {
                rec_ratio
            },
            substeps: iv.steps,
            trace: iv.trace,
            penalty,
        };
        if reason == Reason::BlowUp {
            // The state of the failed step is not trustworthy: drop it.
            self.sim = None;
        }
        Ok(out)
    }

    /// Points for rendering: (a, b) in the side-view plane (y up, z along the flow), speed, kind.
    fn points(&self) -> Option<(Vec<f32>, Vec<u8>)> {
        let sim = self.sim.as_ref()?;
        let n = self.config.dimension;
        Some(with_sim!(sim, s => {
            let p = &s.particles;
            let mut xyz = Vec::with_capacity(p.len() * 3);
            for i in 0..p.len() {
                let r = p.pos[i];
                xyz.push(r.comp(n - 2) as f32);
                xyz.push(r.comp(n - 1) as f32);
                xyz.push(p.vel[i].length() as f32);
            }
            let kinds = p.kind.iter().map(|k| *k as u8).collect();
            (xyz, kinds)
        }))
    }

    /// (t, Z, V, theta^, omega, Y): the board's float64 state now (what the ODE reads next).
    fn board_state(&self) -> Option<[f64; 6]> {
        let sim = self.sim.as_ref()?;
        let n = self.config.dimension;
        Some(with_sim!(sim, s => {
            let b = s.board.as_ref()?;
            let (x, u) = (b.body.position(), b.body.velocity());
            [
                s.time,
                x.comp(n - 1),
                u.comp(n - 1),
                b.body.inclination_angle(),
                b.body.pitch_rate(),
                x.comp(n - 2),
            ]
        }))
    }

    /// The board's outline corners in the side view (y, z), 4 points.
    fn board_outline(&self) -> Option<Vec<f64>> {
        let sim = self.sim.as_ref()?;
        let size = &self.config.board.as_ref()?.size;
        let n = self.config.dimension;
        let (t, l) = (size[n - 2], size[n - 1]);
        Some(with_sim!(sim, s => {
            let b = s.board.as_ref().expect("board");
            let th = b.body.inclination_angle();
            let c = b.body.position();
            let (cy, cz) = (c.comp(n - 2), c.comp(n - 1));
            // Long axis direction (dy, dz) = (sin th, cos th) oriented to +z.
            let (dy, dz) = (th.sin(), th.cos());
            let (ny, nz) = (dz, -dy);
            let mut out = Vec::new();
            for (a, bb) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
                out.push(cy + a * l * dy + bb * t * ny);
                out.push(cz + a * l * dz + bb * t * nz);
            }
            out
        }))
    }
}

fn step_dict<'py>(py: Python<'py>, o: &StepOut) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", o.time)?;
    d.set_item("Z", o.z)?;
    d.set_item("T", o.ratio)?;
    d.set_item("substeps", o.substeps)?;
    d.set_item("early_end_penalty", o.penalty)?;
    d.set_item("reason", o.reason.name())?;
    d.set_item("message", &o.message)?;
    Ok(d)
}

fn obs_bytes<'py>(py: Python<'py>, obs: &[[f64; OBS_DIM]]) -> Bound<'py, PyBytes> {
    let mut buf = Vec::with_capacity(obs.len() * OBS_DIM * 4);
    for o in obs {
        for x in o {
            buf.extend_from_slice(&(*x as f32).to_le_bytes());
        }
    }
    PyBytes::new(py, &buf)
}

/// Scene facts the Python side needs (spaces, rendering, defaults).
fn scene_info<'py>(py: Python<'py>, core: &EnvCore) -> PyResult<Bound<'py, PyDict>> {
    let c = &core.config;
    let b = c.board.as_ref().expect("checked");
    let ctl = c.control.as_ref().expect("checked");
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    d.set_item("dimension", c.dimension)?;
    d.set_item("dt", c.time.dt)?;
    d.set_item("release_time", b.release_time)?;
    d.set_item("end_time", c.time.end)?;
    d.set_item("domain_min", c.domain.min.clone())?;
    d.set_item("domain_max", c.domain.max.clone())?;
    d.set_item("board_size", b.size.clone())?;
    d.set_item("board_centre", b.centre.clone())?;
    d.set_item("target_z", ctl.target_z)?;
    d.set_item("sigma", ctl.sigma)?;
    d.set_item("theta_max", ctl.theta_max)?;
    d.set_item("surfer_weight", ctl.surfer_weight)?;
    d.set_item("h", c.fluid.h)?;
    d.set_item("obs_scale", core.scale.to_vec())?;
    d.set_item("max_steps", core.max_steps)?;
    d.set_item("substeps", core.substeps)?;
    d.set_item("scene_toml", c.to_toml())?;
    Ok(d)
}

/// One environment (`surf_env.SurfEnv` wraps it).
#[pyclass(module = "surf_env._core")]
struct Env {
    core: EnvCore,
    pool: Option<Arc<rayon::ThreadPool>>,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (scene, overrides, controller, substeps, episode_time, cache_dir, record_trace=false, num_threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scene: &str,
        overrides: Vec<String>,
        controller: &str,
        substeps: u32,
        episode_time: Option<f64>,
        cache_dir: PathBuf,
        record_trace: bool,
        num_threads: Option<usize>,
    ) -> PyResult<Self> {
        let core = catch_unwind(AssertUnwindSafe(|| {
            EnvCore::new(
                scene,
                &overrides,
                controller,
                substeps,
                episode_time,
                cache_dir,
                record_trace,
            )
        }))
        .map_err(|p| SurfEnvError::new_err(format!("internal error: {}", panic_message(p))))?
        .map_err(to_py)?;
        Ok(Self {
            core,
            pool: pool(num_threads)?,
        })
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        scene_info(py, &self.core)
    }

    /// Relaxes (or loads the cached relaxation) now.
    fn prepare(&mut self, py: Python<'_>) -> PyResult<()> {
        let core = &mut self.core;
        guarded(py, self.pool.as_deref(), || {
            core.ensure_relaxed().map(|_| ())
        })
    }

    #[setter]
    fn set_record_trace(&mut self, on: bool) {
        self.core.record_trace = on;
    }

    /// Returns the observation (float32 bytes).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        target_z: f64,
        warmup_steps: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let core = &mut self.core;
        let obs = guarded(py, self.pool.as_deref(), || {
            core.reset(target_z, warmup_steps)
        })?;
        Ok(obs_bytes(py, &[obs]))
    }

    /// Returns (obs bytes, reward, terminated, truncated, info dict, Z trace or None).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ratio: f64,
    ) -> PyResult<(
        Bound<'py, PyBytes>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
        Option<Vec<f64>>,
    )> {
        let core = &mut self.core;
        let o = guarded(py, self.pool.as_deref(), || core.step(ratio))?;
        let trace = self.core.record_trace.then(|| o.trace.clone());
        Ok((
            obs_bytes(py, &[o.obs]),
            o.reward,
            o.terminated,
            o.truncated,
            step_dict(py, &o)?,
            trace,
        ))
    }

    /// (side-view xyz-speed float32 bytes, kind bytes, board outline) or None without a state.
    #[allow(clippy::type_complexity)]
    fn points<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, Vec<f64>, f64)> {
        points_of(py, &self.core)
    }

    #[getter]
    fn time(&self) -> Option<f64> {
        self.core.sim.as_ref().map(|s| with_sim!(s, s => s.time))
    }

    /// (t, Z, V, theta_hat, omega, Y) of the board in float64, or None before the first reset.
    fn board_state(&self) -> Option<[f64; 6]> {
        self.core.board_state()
    }

    #[getter]
    fn target_z(&self) -> f64 {
        self.core.target_z
    }
}

#[allow(clippy::type_complexity)]
fn points_of<'py>(
    py: Python<'py>,
    core: &EnvCore,
) -> Option<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, Vec<f64>, f64)> {
    let (xyz, kinds) = core.points()?;
    let mut buf = Vec::with_capacity(xyz.len() * 4);
    for x in xyz {
        buf.extend_from_slice(&x.to_le_bytes());
    }
    Some((
        PyBytes::new(py, &buf),
        PyBytes::new(py, &kinds),
        core.board_outline()?,
        core.target_z,
    ))
}

/// N environments stepped in one call (`surf_env.SurfVectorEnv` wraps it): `par_iter_mut` over
/// the envs on one rayon pool. With N >= threads each env's SPH loops run serially inside its
/// task ([`crate::neighbours::serially`]); with fewer envs they are nested in the same pool (an
/// idle thread steals them). Measured against one one-thread pool per group of envs, one pool
/// was as fast or faster (1.4x at N = 2, 1 SPH step per action). Results do not depend on it.
#[pyclass(module = "surf_env._core")]
struct VecEnv {
    envs: Vec<EnvCore>,
    pool: Option<Arc<rayon::ThreadPool>>,
}

fn one_env(
    e: &mut EnvCore,
    ratio: f64,
    reset: &Option<(f64, u32)>,
    active: bool,
) -> Result<BatchItem, SimError> {
    match reset {
        Some((tz, w)) => e.reset(*tz, *w).map(BatchItem::Reset),
        None if active => e.step(ratio).map(BatchItem::Step),
        None => Ok(BatchItem::Idle(e.scaled(&e.last_obs))),
    }
}

/// Per-env result of a batched call.
enum BatchItem {
    Reset([f64; OBS_DIM]),
    Step(StepOut),
    /// Neither stepped nor reset (`active[i]` false): its current observation.
    Idle([f64; OBS_DIM]),
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (num_envs, scene, overrides, controller, substeps, episode_time, cache_dir, record_trace=false, num_threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        scene: &str,
        overrides: Vec<String>,
        controller: &str,
        substeps: u32,
        episode_time: Option<f64>,
        cache_dir: PathBuf,
        record_trace: bool,
        num_threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let first = EnvCore::new(
            scene,
            &overrides,
            controller,
            substeps,
            episode_time,
            cache_dir.clone(),
            record_trace,
        )
        .map_err(to_py)?;
        let mut envs = Vec::with_capacity(num_envs);
        for _ in 1..num_envs {
            envs.push(
                EnvCore::new(
                    scene,
                    &overrides,
                    controller,
                    substeps,
                    episode_time,
                    cache_dir.clone(),
                    record_trace,
                )
                .map_err(to_py)?,
            );
        }
        envs.insert(0, first);
        Ok(Self {
            envs,
            pool: pool(num_threads)?,
        })
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        scene_info(py, &self.envs[0])
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    #[setter]
    fn set_record_trace(&mut self, on: bool) {
        for e in &mut self.envs {
            e.record_trace = on;
        }
    }

    fn prepare(&mut self, py: Python<'_>) -> PyResult<()> {
        let envs = &mut self.envs;
        guarded(py, self.pool.as_deref(), || {
            let b = envs[0].ensure_relaxed()?;
            for e in envs.iter_mut() {
                e.relaxed = Some(b.clone());
            }
            Ok(())
        })
    }

    /// One batched call. `ratios[i]` is env i's T; `resets[i]` = (target_z, warmup_steps)
    /// resets env i instead of stepping it; `active[i]` = false (default all true) leaves an
    /// env that is not reset untouched (a partial reset). Returns (obs bytes (N x 5 float32), rewards,
    /// terminated, truncated, t, Z, T, substeps, reasons, messages, traces or None, Z~).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (ratios, resets, active=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ratios: Vec<f64>,
        resets: Vec<Option<(f64, u32)>>,
        active: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let n = self.envs.len();
        let active = active.unwrap_or_else(|| vec![true; n]);
        if active.len() != n {
            return Err(PyValueError::new_err(format!(
                "expected {n} active flags, got {}",
                active.len()
            )));
        }
        if ratios.len() != n || resets.len() != n {
            return Err(PyValueError::new_err(format!(
                "expected {n} ratios and {n} reset entries, got {} and {}",
                ratios.len(),
                resets.len()
            )));
        }
        if let Some((i, r)) = ratios
            .iter()
            .enumerate()
            .find(|(i, r)| resets[*i].is_none() && active[*i] && !r.is_finite())
        {
            return Err(PyValueError::new_err(format!(
                "invalid argument `action`: env {i}: the foot-force ratio T must be finite, got {r}"
            )));
        }
        let envs = &mut self.envs;
        let items = guarded(py, self.pool.as_deref(), || {
            if resets.iter().any(|r| r.is_some()) {
                let b = envs[0].ensure_relaxed()?;
                for e in envs.iter_mut() {
                    e.relaxed = Some(b.clone());
                }
            }
            // With at least one env per thread the batch fills the pool by itself: each env is
            // stepped in one task with its own loops serial (no nested jobs). With fewer envs
            // than threads the envs' loops are split over the idle threads as well.
            let serial = envs.len() >= rayon::current_num_threads();
            let results: Vec<_> = envs
                .par_iter_mut()
                .zip(ratios.par_iter())
                .zip(resets.par_iter())
                .zip(active.par_iter())
                .map(|(((e, &r), z), &a)| {
                    if serial {
                        crate::neighbours::serially(|| one_env(e, r, z, a))
                    } else {
                        one_env(e, r, z, a)
                    }
                })
                .collect();
            let mut out = Vec::with_capacity(results.len());
            for (i, r) in results.into_iter().enumerate() {
                match r {
                    Ok(item) => out.push(item),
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
        })?;
        let record = self.envs[0].record_trace;
        let mut obs = Vec::with_capacity(n);
        let mut rewards = Vec::with_capacity(n);
        let mut term = Vec::with_capacity(n);
        let mut trunc = Vec::with_capacity(n);
        let mut ts = Vec::with_capacity(n);
        let mut zs = Vec::with_capacity(n);
        let mut ratios_out = Vec::with_capacity(n);
        let mut subs = Vec::with_capacity(n);
        let mut reasons = Vec::with_capacity(n);
        let mut messages = Vec::with_capacity(n);
        let mut traces = Vec::with_capacity(n);
        let targets: Vec<f64> = self.envs.iter().map(|e| e.target_z).collect();
        for (i, item) in items.into_iter().enumerate() {
            let is_reset = matches!(item, BatchItem::Reset(_));
            match item {
                BatchItem::Reset(o) | BatchItem::Idle(o) => {
                    // Not stepped: the env's current state (after a reset, t is the episode's start).
                    let e = &self.envs[i];
                    obs.push(o);
                    rewards.push(0.0);
                    term.push(false);
                    trunc.push(false);
                    ts.push(
                        e.sim
                            .as_ref()
                            .map_or(e.episode_start, |s| with_sim!(s, s => s.time)),
                    );
                    zs.push(e.last_obs[0] + e.target_z);
                    ratios_out.push(f64::NAN);
                    subs.push(0u32);
                    reasons.push(if is_reset { "reset" } else { "idle" });
                    messages.push(String::new());
                    traces.push(Vec::new());
                }
                BatchItem::Step(o) => {
                    obs.push(o.obs);
                    rewards.push(o.reward);
                    term.push(o.terminated);
                    trunc.push(o.truncated);
                    ts.push(o.time);
                    zs.push(o.z);
                    ratios_out.push(o.ratio);
                    subs.push(o.substeps);
                    reasons.push(o.reason.name());
                    messages.push(o.message);
                    traces.push(o.trace);
                }
            }
        }
        let tuple = (
            obs_bytes(py, &obs),
            rewards,
            term,
            trunc,
            ts,
            zs,
            ratios_out,
            subs,
            reasons,
            messages,
            record.then_some(traces),
            targets,
        );
        tuple.into_pyobject(py)
    }

    #[allow(clippy::type_complexity)]
    fn points<'py>(
        &self,
        py: Python<'py>,
        index: usize,
    ) -> PyResult<Option<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, Vec<f64>, f64)>> {
        let e = self.envs.get(index).ok_or_else(|| {
            PyValueError::new_err(format!(
                "env index {index} out of range 0..{}",
                self.envs.len()
            ))
        })?;
        Ok(points_of(py, e))
    }

    fn time(&self, index: usize) -> PyResult<Option<f64>> {
        self.envs
            .get(index)
            .map(|e| e.sim.as_ref().map(|s| with_sim!(s, s => s.time)))
            .ok_or_else(|| PyValueError::new_err(format!("env index {index} out of range")))
    }

    /// (t, Z, V, theta_hat, omega, Y) of every env's board in float64, NaN before its first
    /// reset: the exact state after the last step, read in one call.
    fn board_states(&self) -> Vec<[f64; 6]> {
        self.envs
            .iter()
            .map(|e| e.board_state().unwrap_or([f64::NAN; 6]))
            .collect()
    }

    fn target_z(&self, index: usize) -> PyResult<f64> {
        self.envs
            .get(index)
            .map(|e| e.target_z)
            .ok_or_else(|| PyValueError::new_err(format!("env index {index} out of range")))
    }
}

/// The kinds' codes, for rendering: {name: code}.
fn kind_codes<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for k in Kind::ALL {
        d.set_item(k.name(), k as u8)?;
    }
    Ok(d)
}

/// The built-in scene names.
#[pyfunction]
fn builtin_scenes() -> Vec<&'static str> {
    crate::scene::builtin_names()
}

/// Where a scene's relaxed snapshot is cached in `cache_dir` (the file may not exist yet).
#[pyfunction]
fn snapshot_path(scene: &str, overrides: Vec<String>, cache_dir: PathBuf) -> PyResult<PathBuf> {
    let config = SceneConfig::load_with(scene, &overrides).map_err(to_py)?;
    Ok(relax::snapshot_path(&cache_dir, &config))
}

/// Test hook: panics inside the guarded region, to check that no panic crosses into Python.
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    guarded(py, None, || -> Result<(), SimError> {
        panic!("deliberate test panic")
    })
}

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VecEnv>()?;
    m.add_function(wrap_pyfunction!(builtin_scenes, m)?)?;
    m.add_function(wrap_pyfunction!(snapshot_path, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add("SurfEnvError", m.py().get_type::<SurfEnvError>())?;
    m.add("BlowUpError", m.py().get_type::<BlowUpError>())?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("KINDS", kind_codes(m.py())?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
