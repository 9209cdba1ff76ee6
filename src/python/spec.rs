//! `Spec`: the one argument env constructors take, checked once on the Rust side.

use super::control::PyActionMap;
use super::errors::argument;
use crate::control::ActionMap;
use crate::rl::{spec::controller_name, EnvSpec};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;
use std::sync::Arc;

/// An int argument in `[min, max]`, refused with its name and limits otherwise (Python ints
/// of any size, numpy integers; not bools or floats).
pub(crate) fn int_arg(value: &Bound<'_, PyAny>, name: &str, min: u64, max: u64) -> PyResult<u64> {
    let limits = || format!("must be an int between {min} and {max}, got {value}");
    if value.is_instance_of::<pyo3::types::PyBool>()
        || value.is_instance_of::<pyo3::types::PyFloat>()
    {
        return Err(argument(name, limits()));
    }
    let n: i128 = value
        .call_method0("__index__")
        .and_then(|i| i.extract())
        .map_err(|_| argument(name, limits()))?;
    if n < min as i128 || n > max as i128 {
        return Err(argument(name, limits()));
    }
    Ok(n as u64)
}

/// A rayon pool of `threads` threads (None: the global pool).
pub(crate) fn pool(threads: Option<usize>) -> PyResult<Option<Arc<rayon::ThreadPool>>> {
    threads
        .map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map(Arc::new)
                .map_err(|e| {
                    super::errors::SurfEnvError::new_err(format!("building a {n}-thread pool: {e}"))
                })
        })
        .transpose()
}

/// What an env is built from (`surf_env.SurfEnv`'s arguments that reach Rust), with the map
/// of its actions to T.
#[pyclass(module = "surf_env._core", frozen, name = "Spec")]
#[derive(Clone)]
pub struct PySpec {
    pub(crate) inner: EnvSpec,
    pub(crate) map: ActionMap,
}

#[pymethods]
impl PySpec {
    #[new]
    #[pyo3(signature = (scene, cache_dir, overrides=Vec::new(), controller="external", control_interval=None, episode_time=None, record_trace=false, num_threads=None, discount=0.99, t_range=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scene: String,
        cache_dir: PathBuf,
        overrides: Vec<String>,
        controller: &str,
        control_interval: Option<&Bound<'_, PyAny>>,
        episode_time: Option<f64>,
        record_trace: bool,
        num_threads: Option<&Bound<'_, PyAny>>,
        discount: f64,
        t_range: Option<(f64, f64)>,
    ) -> PyResult<Self> {
        use crate::rl::spec::{limits, max_threads};
        let control_interval = match control_interval {
            Some(v) => int_arg(
                v,
                "control_interval",
                1,
                limits::MAX_CONTROL_INTERVAL as u64,
            )? as u32,
            None => 20,
        };
        let num_threads = num_threads
            .map(|v| int_arg(v, "num_threads", 1, max_threads() as u64).map(|n| n as usize))
            .transpose()?;
        let controller = crate::rl::parse_controller(controller)?;
        let map = PyActionMap::of(t_range, controller)?;
        let inner = EnvSpec {
            scene,
            overrides,
            controller,
            control_interval,
            episode_time,
            cache_dir,
            record_trace,
            num_threads,
            discount,
        };
        inner.check()?;
        Ok(Self { inner, map })
    }

    #[getter]
    fn scene(&self) -> &str {
        &self.inner.scene
    }

    #[getter]
    fn controller(&self) -> &'static str {
        controller_name(self.inner.controller)
    }

    #[getter]
    fn control_interval(&self) -> u32 {
        self.inner.control_interval
    }

    #[getter]
    fn episode_time(&self) -> Option<f64> {
        self.inner.episode_time
    }

    /// The range of T the actions a in [-1, 1] map onto.
    #[getter]
    fn t_range(&self) -> (f64, f64) {
        (self.map.lo, self.map.hi)
    }

    #[getter]
    fn discount(&self) -> f64 {
        self.inner.discount
    }

    #[getter]
    fn num_threads(&self) -> Option<usize> {
        self.inner.num_threads
    }

    /// Pickles as its constructor's arguments.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = &slf.get().inner;
        let args = (
            s.scene.clone(),
            s.cache_dir.clone(),
            s.overrides.clone(),
            controller_name(s.controller),
            s.control_interval,
            s.episode_time,
            s.record_trace,
            s.num_threads,
            s.discount,
            slf.get().t_range(),
        )
            .into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Spec(scene={:?}, controller={:?}, control_interval={}, episode_time={:?}, overrides={:?}, num_threads={:?}, t_range={:?})",
            s.scene,
            controller_name(s.controller),
            s.control_interval,
            s.episode_time,
            s.overrides,
            s.num_threads,
            self.t_range()
        )
    }
}
