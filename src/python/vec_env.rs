//! `VecEnv`: N envs stepped in one call (`surf_env.SurfVectorEnv` wraps it). `par_iter_mut`
//! over the envs on one rayon pool (see [`crate::rl::Batch::step`]). Measured against one
//! one-thread pool per group of envs, one pool was as fast or faster (1.4x at N = 2, 1 SPH
//! step per action).

use super::control::ratios;
use super::env::{obs_array, side_view, SideView};
use super::errors::{argument, guarded, guarded_on};
use super::spec::{int_arg, pool, PySpec};
use crate::control::ActionMap;
use crate::rl::spec::limits;
use crate::rl::{self, Batch, BatchResult, Command, Kick};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::sync::Arc;

/// The result of one batched call, one entry per env (arrays of length N).
#[pyclass(module = "surf_env._core", frozen, name = "BatchStep")]
pub struct PyBatchStep {
    /// (N, 5) float32.
    #[pyo3(get)]
    obs: Py<PyAny>,
    #[pyo3(get)]
    reward: Py<PyAny>,
    #[pyo3(get)]
    terminated: Py<PyAny>,
    #[pyo3(get)]
    truncated: Py<PyAny>,
    /// Per-env info entries (the same keys as a single env's info): a dict of arrays.
    #[pyo3(get)]
    info: Py<PyAny>,
    /// Z after every SPH step per env (a list of float64 arrays), or None.
    #[pyo3(get)]
    trace: Py<PyAny>,
}

fn batch_step(py: Python<'_>, r: BatchResult, record: bool) -> PyResult<PyBatchStep> {
    let info = PyDict::new(py);
    info.set_item("t", PyArray1::from_vec(py, r.time))?;
    info.set_item("Z", PyArray1::from_vec(py, r.z))?;
    info.set_item("T", PyArray1::from_vec(py, r.ratio))?;
    info.set_item("target_z", PyArray1::from_vec(py, r.target_z))?;
    info.set_item("substeps", PyArray1::from_vec(py, r.substeps))?;
    info.set_item("early_end_penalty", PyArray1::from_vec(py, r.penalty))?;
    info.set_item("reason", PyList::new(py, r.reason)?)?;
    info.set_item("message", PyList::new(py, r.message)?)?;
    let trace = if record {
        PyList::new(py, r.trace.iter().map(|t| PyArray1::from_slice(py, t)))?.into_any()
    } else {
        py.None().into_bound(py)
    };
    Ok(PyBatchStep {
        obs: obs_array(py, &r.obs)?.into_any().unbind(),
        reward: PyArray1::from_vec(py, r.reward).into_any().unbind(),
        terminated: PyArray1::from_vec(py, r.terminated).into_any().unbind(),
        truncated: PyArray1::from_vec(py, r.truncated).into_any().unbind(),
        info: info.into_any().unbind(),
        trace: trace.unbind(),
    })
}

/// N environments of one spec.
#[pyclass(module = "surf_env._core", name = "VecEnv")]
pub struct PyVecEnv {
    batch: Batch,
    pool: Option<Arc<rayon::ThreadPool>>,
    map: ActionMap,
}

impl PyVecEnv {
    fn env(&self, index: &Bound<'_, PyAny>) -> PyResult<&rl::Env> {
        let n = self.batch.len() as u64;
        let i = int_arg(index, "index", 0, n - 1)? as usize;
        Ok(&self.batch.envs[i])
    }
}

/// One env's reset in a batched call: (Z~, warm-up steps, dZ/dt kick, pitch-rate kick, Z
/// offset, theta_hat offset).
type ResetEntry<'py> = (f64, Bound<'py, PyAny>, f64, f64, f64, f64);

#[pymethods]
impl PyVecEnv {
    #[new]
    fn new(py: Python<'_>, spec: &PySpec, num_envs: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n = int_arg(num_envs, "num_envs", 1, limits::MAX_ENVS as u64)? as usize;
        let s = spec.inner.clone();
        let threads = s.num_threads;
        let batch = guarded(py, None, move |_| Batch::new(s, n))?;
        Ok(Self {
            batch,
            pool: pool(threads)?,
            map: spec.map,
        })
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        super::scene_info(py, &self.batch.envs[0])
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    #[setter]
    fn set_record_trace(&mut self, on: bool) {
        for e in &mut self.batch.envs {
            e.spec.record_trace = on;
        }
    }

    fn prepare(&mut self, py: Python<'_>) -> PyResult<()> {
        let batch = &mut self.batch;
        guarded(py, self.pool.as_deref(), |c| batch.prepare(c))
    }

    /// The relaxed snapshot the envs share, as bytes (see `Env.relaxed_snapshot`).
    fn relaxed_snapshot<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let batch = &mut self.batch;
        let bytes = guarded(py, self.pool.as_deref(), |c| batch.relaxed(c))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Uses a relaxed snapshot made elsewhere for every env (see `Env.use_relaxed_snapshot`).
    fn use_relaxed_snapshot(&mut self, py: Python<'_>, snapshot: &[u8]) -> PyResult<()> {
        let batch = &mut self.batch;
        guarded(py, self.pool.as_deref(), |_| {
            batch.use_relaxed(std::sync::Arc::new(snapshot.to_vec()))
        })
    }

    /// One batched call. `actions[i]` is env i's action a (mapped onto T by the spec's
    /// `t_range`; all are checked before any env steps); `resets[i]` = (target_z,
    /// warmup_steps, start_velocity, start_pitch_rate, start_offset, start_pitch) resets env i instead of stepping it; `active[i]` = False (default all
    /// True) leaves an env that is not reset untouched (a partial reset).
    #[pyo3(signature = (actions, resets, active=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f64>,
        resets: Vec<Option<ResetEntry<'py>>>,
        active: Option<Vec<bool>>,
    ) -> PyResult<PyBatchStep> {
        let n = self.batch.len();
        let actions = actions.as_slice()?;
        let active = active.unwrap_or_else(|| vec![true; n]);
        if actions.len() != n || resets.len() != n || active.len() != n {
            return Err(argument(
                "actions",
                format!(
                    "expected {n} actions, reset entries and active flags, got {}, {} and {}",
                    actions.len(),
                    resets.len(),
                    active.len()
                ),
            ));
        }
        let mut commands = Vec::with_capacity(n);
        let t = ratios(&self.map, actions)?;
        for i in 0..n {
            commands.push(match &resets[i] {
                Some((target_z, w, velocity, pitch_rate, offset, pitch)) => Command::Reset {
                    target_z: *target_z,
                    warmup: int_arg(w, "warmup_steps", 0, limits::MAX_WARMUP_STEPS as u64)? as u32,
                    kick: Kick {
                        velocity: *velocity,
                        pitch_rate: *pitch_rate,
                        offset: *offset,
                        pitch: *pitch,
                    },
                },
                None if active[i] => Command::Step(t[i]),
                None => Command::Idle,
            });
        }
        let batch = &mut self.batch;
        // The envs run in pool tasks: the calling thread waits and looks at the signals.
        let result = guarded_on(py, self.pool.as_deref(), |c| batch.step(&commands, c))?;
        let record = self.batch.envs[0].spec.record_trace;
        batch_step(py, result, record)
    }

    fn points<'py>(
        &self,
        py: Python<'py>,
        index: &Bound<'py, PyAny>,
    ) -> PyResult<Option<SideView<'py>>> {
        side_view(py, self.env(index)?)
    }

    fn time(&self, index: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
        Ok(self.env(index)?.time())
    }

    fn target_z(&self, index: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.env(index)?.target_z())
    }

    /// (N, 6) float64: (t, Z, V, theta_hat, omega, Y) of every env's board, NaN before its
    /// first reset: the exact state after the last call.
    fn board_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.batch.board_states();
        let n = s.len();
        PyArray1::from_vec(py, s.into_iter().flatten().collect()).reshape([n, rl::BOARD_KEYS.len()])
    }
}
