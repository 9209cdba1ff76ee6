//! `Env`: one env (`surf_env.SurfEnv` wraps it).

use super::control::ratios;
use super::errors::guarded;
use super::spec::{int_arg, pool, PySpec};
use crate::control::ActionMap;
use crate::rl::spec::limits;
use crate::rl::{self, Kick, StepResult};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use std::sync::Arc;

/// The side view of an env for rendering: (points (N, 3) float32 y, z, speed; kinds (N,)
/// uint8; the board's outline (4, 2) float64; Z~).
pub(crate) type SideView<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray2<f64>>,
    f64,
);

/// Observations as a fresh (N, 5) float32 array that owns its memory (numpy's own buffer, so
/// that agents may keep or write it).
pub(crate) fn obs_array<'py>(
    py: Python<'py>,
    obs: &[rl::observation::RawObs],
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let out = PyArray2::<f32>::zeros(py, [obs.len(), rl::OBS_DIM], false);
    fill_f32(&out, obs.iter().flatten())?;
    Ok(out)
}

/// One observation as a fresh (5,) float32 array that owns its memory.
fn obs_vector<'py>(
    py: Python<'py>,
    obs: &rl::observation::RawObs,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let out = PyArray1::<f32>::zeros(py, rl::OBS_DIM, false);
    fill_f32(&out, obs.iter())?;
    Ok(out)
}

/// Writes `values` as float32 into an array just made by the caller.
fn fill_f32<'a, D: numpy::ndarray::Dimension>(
    out: &Bound<'_, numpy::PyArray<f32, D>>,
    values: impl Iterator<Item = &'a f64>,
) -> PyResult<()> {
    // SAFETY: `out` was just created by the caller, is contiguous and nothing else refers to it.
    let dst = unsafe { out.as_slice_mut()? };
    for (d, x) in dst.iter_mut().zip(values) {
        *d = *x as f32;
    }
    Ok(())
}

pub(crate) fn side_view<'py>(py: Python<'py>, env: &rl::Env) -> PyResult<Option<SideView<'py>>> {
    let (Some((xyz, kinds)), Some(outline)) = (env.side_view(), env.board_outline()) else {
        return Ok(None);
    };
    let n = xyz.len();
    let xyz = PyArray1::from_vec(py, xyz.into_iter().flatten().collect()).reshape([n, 3])?;
    let outline =
        PyArray1::from_vec(py, outline.into_iter().flatten().collect()).reshape([4, 2])?;
    Ok(Some((
        xyz,
        PyArray1::from_vec(py, kinds),
        outline,
        env.target_z(),
    )))
}

/// The per-step info entries that both the single and the vector env report.
fn step_info<'py>(py: Python<'py>, o: &StepResult, target_z: f64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", o.time)?;
    d.set_item("Z", o.z)?;
    d.set_item("T", o.ratio)?;
    d.set_item("target_z", target_z)?;
    d.set_item("substeps", o.substeps)?;
    d.set_item("early_end_penalty", o.penalty)?;
    d.set_item("reason", o.end.name())?;
    d.set_item("message", &o.message)?;
    Ok(d)
}

/// One environment.
#[pyclass(module = "surf_env._core", name = "Env")]
pub struct PyEnv {
    pub(crate) env: rl::Env,
    pool: Option<Arc<rayon::ThreadPool>>,
    map: ActionMap,
}

impl PyEnv {
    pub(crate) fn build(py: Python<'_>, spec: &PySpec) -> PyResult<Self> {
        let s = spec.inner.clone();
        let threads = s.num_threads;
        let env = guarded(py, None, move |_| rl::Env::new(s))?;
        Ok(Self {
            env,
            pool: pool(threads)?,
            map: spec.map,
        })
    }
}

#[pymethods]
impl PyEnv {
    #[new]
    fn new(py: Python<'_>, spec: &PySpec) -> PyResult<Self> {
        Self::build(py, spec)
    }

    /// Scene facts the Python side needs (spaces, rendering, defaults).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        super::scene_info(py, &self.env)
    }

    /// Relaxes (or loads the cached relaxation) now.
    fn prepare(&mut self, py: Python<'_>) -> PyResult<()> {
        let env = &mut self.env;
        guarded(py, self.pool.as_deref(), |c| {
            env.ensure_relaxed(c).map(|_| ())
        })
    }

    /// The relaxed snapshot (relaxing, or reading the cache, the first time), as bytes to
    /// hand to another process's `use_relaxed_snapshot`.
    fn relaxed_snapshot<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let env = &mut self.env;
        let bytes = guarded(py, self.pool.as_deref(), |c| env.ensure_relaxed(c))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Uses a relaxed snapshot made elsewhere (`relaxed_snapshot` of an env of the same
    /// scene) instead of relaxing; refused if it is not one of this scene's physics.
    fn use_relaxed_snapshot(&mut self, py: Python<'_>, snapshot: &[u8]) -> PyResult<()> {
        let env = &mut self.env;
        guarded(py, self.pool.as_deref(), |_| {
            env.use_relaxed(std::sync::Arc::new(snapshot.to_vec()))
        })
    }

    #[setter]
    fn set_record_trace(&mut self, on: bool) {
        self.env.spec.record_trace = on;
    }

    /// Starts an episode at Z~ = `target_z` after `warmup_steps` SPH steps at equal feet and
    /// a kick of the board (`start_offset` m to Z and `start_pitch` rad to theta_hat, then
    /// `start_velocity` m/s to dZ/dt and `start_pitch_rate` rad/s); returns the observation (5,)
    /// float32.
    #[pyo3(signature = (target_z, warmup_steps, start_velocity=0.0, start_pitch_rate=0.0, start_offset=0.0, start_pitch=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        target_z: f64,
        warmup_steps: &Bound<'py, PyAny>,
        start_velocity: f64,
        start_pitch_rate: f64,
        start_offset: f64,
        start_pitch: f64,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let warmup = int_arg(
            warmup_steps,
            "warmup_steps",
            0,
            limits::MAX_WARMUP_STEPS as u64,
        )? as u32;
        let env = &mut self.env;
        let kick = Kick {
            velocity: start_velocity,
            pitch_rate: start_pitch_rate,
            offset: start_offset,
            pitch: start_pitch,
        };
        let obs = guarded(py, self.pool.as_deref(), |c| {
            env.reset(target_z, warmup, kick, c)
        })?;
        obs_vector(py, &obs)
    }

    /// One action a (mapped onto T, or dT in ode_residual mode, by the spec's `t_range`):
    /// (obs, reward, terminated, truncated, info, Z after every SPH step or None).
    fn step<'py>(&mut self, py: Python<'py>, action: f64) -> PyResult<Bound<'py, PyTuple>> {
        let ratio = ratios(&self.map, &[action])?[0];
        let env = &mut self.env;
        let o = guarded(py, self.pool.as_deref(), |c| env.step(ratio, c))?;
        let trace = self
            .env
            .spec
            .record_trace
            .then(|| PyArray1::from_slice(py, &o.trace));
        (
            obs_vector(py, &o.obs)?,
            o.reward,
            o.terminated(),
            o.truncated(),
            step_info(py, &o, self.env.target_z())?,
            trace,
        )
            .into_pyobject(py)
    }

    /// The side view for rendering, or None without a state.
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Option<SideView<'py>>> {
        side_view(py, &self.env)
    }

    #[getter]
    fn time(&self) -> Option<f64> {
        self.env.time()
    }

    /// (t, Z, V, theta_hat, omega, Y) of the board in float64, or None without a state.
    fn board_state<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.env.board_state().map(|s| PyArray1::from_slice(py, &s))
    }

    #[getter]
    fn target_z(&self) -> f64 {
        self.env.target_z()
    }

    /// The env's state (simulation snapshot and episode counters) as bytes.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = guarded(py, None, |_| self.env.state_bytes())?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Puts back a state of `state()` taken from an env of the same spec.
    fn restore(&mut self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let env = &mut self.env;
        guarded(py, None, |_| env.restore(state))
    }

    /// Pickles as (spec, state): the copy is independent and continues bitwise as this env.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.borrow();
        let spec = PySpec {
            inner: this.env.spec.clone(),
            map: this.map,
        };
        let state = this.state(py)?;
        let restore = py.import("surf_env._core")?.getattr("_restore_env")?;
        Ok((restore, (spec, state).into_pyobject(py)?))
    }

    fn __copy__(&self, py: Python<'_>) -> PyResult<Self> {
        let env = guarded(py, None, |_| self.env.try_clone())?;
        Ok(Self {
            env,
            pool: pool(self.env.spec.num_threads)?,
            map: self.map,
        })
    }

    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__copy__(py)
    }
}

/// Rebuilds a pickled `Env`.
#[pyfunction]
pub(crate) fn _restore_env(py: Python<'_>, spec: &PySpec, state: &[u8]) -> PyResult<PyEnv> {
    let mut env = PyEnv::build(py, spec)?;
    env.restore(py, state)?;
    Ok(env)
}
