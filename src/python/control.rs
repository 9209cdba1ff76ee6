//! `OdeLaw` and `ActionMap`: the Rust controller and the action map, for policies and envs
//! outside the simulation (`baselines.ode_policy` steps the same (2.7)/(2.13) the board does).

use super::errors::argument;
use crate::control::{ActionMap, ControlError, OdeLaw, PAPER_POLES};
use crate::error::SimError;
use crate::scene::{ControlConfig, ControlMode, SceneConfig};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A float64 array handed to Python.
type Array<'py> = Bound<'py, PyArray1<f64>>;

fn control_err(e: ControlError) -> PyErr {
    SimError::from(e).into()
}

fn three_poles(poles: &[f64]) -> PyResult<[f64; 3]> {
    <[f64; 3]>::try_from(poles).map_err(|_| {
        argument(
            "poles",
            format!("must be three numbers, got {} of them", poles.len()),
        )
    })
}

fn law_of(c: &ControlConfig) -> PyResult<OdeLaw> {
    OdeLaw::new(
        c.mu,
        three_poles(&c.poles)?,
        c.theta_tilde,
        c.sigma,
        c.theta_max,
        c.target_v,
    )
    .map_err(control_err)
}

/// One array argument per env, all of length `n`.
fn same_length(n: usize, given: &[(&str, usize)]) -> PyResult<()> {
    match given.iter().find(|(_, len)| *len != n) {
        Some((name, len)) => Err(argument(
            name,
            format!("expected {n} entries (one per env), got {len}"),
        )),
        None => Ok(()),
    }
}

/// The paper's law (2.7) and (2.13), stepped by `src/control` (`OdeLaw::step`, the board's
/// own `TSource::Ode`).
#[pyclass(module = "surf_env._core", frozen, name = "OdeLaw")]
#[derive(Clone)]
pub struct PyOdeLaw {
    inner: OdeLaw,
}

#[pymethods]
impl PyOdeLaw {
    #[new]
    #[pyo3(signature = (mu=5.0, theta_tilde=-0.07, poles=PAPER_POLES.to_vec(), sigma=10.0, theta_max=-0.05, target_v=0.0))]
    fn new(
        mu: f64,
        theta_tilde: f64,
        poles: Vec<f64>,
        sigma: f64,
        theta_max: f64,
        target_v: f64,
    ) -> PyResult<Self> {
        let inner = OdeLaw::new(
            mu,
            three_poles(&poles)?,
            theta_tilde,
            sigma,
            theta_max,
            target_v,
        )
        .map_err(control_err)?;
        Ok(Self { inner })
    }

    /// The law of a scene's `[control]` section (the scene's TOML text, checked as a scene).
    #[staticmethod]
    fn from_scene_toml(text: &str) -> PyResult<Self> {
        let config = SceneConfig::from_toml(text)?;
        let c = config
            .control
            .as_ref()
            .ok_or_else(|| argument("scene", "the scene has no [control] section"))?;
        Ok(Self { inner: law_of(c)? })
    }

    /// This law with some parameters changed (keywords as the constructor's).
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let l = &self.inner;
        let (mut mu, mut theta_tilde, mut poles) = (l.mu, l.theta_tilde, l.poles.to_vec());
        let (mut sigma, mut theta_max, mut target_v) = (l.sigma(), l.theta_max(), l.target_v);
        for (key, value) in changes.into_iter().flatten() {
            let key: String = key.extract()?;
            match key.as_str() {
                "mu" => mu = value.extract()?,
                "theta_tilde" => theta_tilde = value.extract()?,
                "poles" => poles = value.extract()?,
                "sigma" => sigma = value.extract()?,
                "theta_max" => theta_max = value.extract()?,
                "target_v" => target_v = value.extract()?,
                _ => {
                    return Err(PyTypeError::new_err(format!(
                        "OdeLaw has no parameter `{key}` (mu, theta_tilde, poles, sigma, theta_max, target_v)"
                    )))
                }
            }
        }
        Self::new(mu, theta_tilde, poles, sigma, theta_max, target_v)
    }

    #[getter]
    fn mu(&self) -> f64 {
        self.inner.mu
    }

    #[getter]
    fn theta_tilde(&self) -> f64 {
        self.inner.theta_tilde
    }

    #[getter]
    fn poles(&self) -> (f64, f64, f64) {
        let [a, b, c] = self.inner.poles;
        (a, b, c)
    }

    #[getter]
    fn sigma(&self) -> f64 {
        self.inner.sigma()
    }

    #[getter]
    fn theta_max(&self) -> f64 {
        self.inner.theta_max()
    }

    #[getter]
    fn target_v(&self) -> f64 {
        self.inner.target_v
    }

    /// (a, b, c) of (2.7), from the poles (2.9)-(2.10).
    #[getter]
    fn gains(&self) -> (f64, f64, f64) {
        let g = self.inner.gains();
        (g.a, g.b, g.c)
    }

    /// (2.13), not clipped.
    fn ratio(&self, theta_hat: f64, theta: f64) -> f64 {
        self.inner.ratio(theta_hat, theta)
    }

    /// (2.7) at theta; theta~ is an argument so that a policy can move it.
    fn theta_dot(
        &self,
        z: f64,
        v: f64,
        theta: f64,
        target_z: f64,
        theta_tilde: f64,
    ) -> PyResult<f64> {
        let c = self
            .inner
            .controller(target_z, theta_tilde, theta)
            .map_err(control_err)?;
        Ok(c.theta_dot(z, v))
    }

    /// One step of `dt` s for each env i: T_i(t) by (2.13) with theta_i(t), then theta_i moved
    /// by one forward-Euler step of (2.7). Returns (T, theta(t + dt)) as float64 arrays.
    /// `theta_tilde` (per env) replaces the law's theta~ when given.
    #[pyo3(signature = (theta, z, target_z, v, theta_hat, dt, theta_tilde=None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray1<'py, f64>,
        z: PyReadonlyArray1<'py, f64>,
        target_z: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        theta_hat: PyReadonlyArray1<'py, f64>,
        dt: f64,
        theta_tilde: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        let (theta, z, target_z) = (theta.as_slice()?, z.as_slice()?, target_z.as_slice()?);
        let (v, theta_hat) = (v.as_slice()?, theta_hat.as_slice()?);
        let tilde = theta_tilde.as_ref().map(|t| t.as_slice()).transpose()?;
        let n = theta.len();
        same_length(
            n,
            &[
                ("z", z.len()),
                ("target_z", target_z.len()),
                ("v", v.len()),
                ("theta_hat", theta_hat.len()),
                ("theta_tilde", tilde.map_or(n, <[f64]>::len)),
            ],
        )?;
        let mut ratios = Vec::with_capacity(n);
        let mut next = Vec::with_capacity(n);
        for i in 0..n {
            let tt = tilde.map_or(self.inner.theta_tilde, |t| t[i]);
            let (t, th) = self
                .inner
                .step(theta[i], z[i], target_z[i], v[i], theta_hat[i], dt, tt)
                .map_err(control_err)?;
            ratios.push(t);
            next.push(th);
        }
        Ok((PyArray1::from_vec(py, ratios), PyArray1::from_vec(py, next)))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __hash__(&self) -> u64 {
        let l = &self.inner;
        let mut h = 0u64;
        for x in [l.mu, l.theta_tilde, l.sigma(), l.theta_max(), l.target_v]
            .into_iter()
            .chain(l.poles)
        {
            h = h.rotate_left(7) ^ x.to_bits();
        }
        h
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let l = &slf.get().inner;
        let args = (
            l.mu,
            l.theta_tilde,
            l.poles.to_vec(),
            l.sigma(),
            l.theta_max(),
            l.target_v,
        )
            .into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        format!(
            "OdeLaw(mu={:?}, theta_tilde={:?}, poles=({:?}, {:?}, {:?}), sigma={:?}, theta_max={:?}, target_v={:?})",
            l.mu,
            l.theta_tilde,
            l.poles[0],
            l.poles[1],
            l.poles[2],
            l.sigma(),
            l.theta_max(),
            l.target_v
        )
    }
}

/// The map from the agent's action a in [-1, 1] to T (`src/control/action_map.rs`).
#[pyclass(module = "surf_env._core", frozen, name = "ActionMap")]
#[derive(Clone)]
pub struct PyActionMap {
    pub(crate) inner: ActionMap,
}

impl PyActionMap {
    /// The map of a spec's `t_range`, or the controller's default range.
    pub(crate) fn of(t_range: Option<(f64, f64)>, controller: ControlMode) -> PyResult<ActionMap> {
        let (lo, hi) = t_range.unwrap_or(match controller {
            ControlMode::OdeResidual => ActionMap::RESIDUAL,
            _ => ActionMap::EXTERNAL,
        });
        ActionMap::new(lo, hi).map_err(control_err)
    }
}

#[pymethods]
impl PyActionMap {
    #[new]
    fn new(lo: f64, hi: f64) -> PyResult<Self> {
        Ok(Self {
            inner: ActionMap::new(lo, hi).map_err(control_err)?,
        })
    }

    #[getter]
    fn t_range(&self) -> (f64, f64) {
        (self.inner.lo, self.inner.hi)
    }

    /// T for each action (clipped to [-1, 1] first); a ValueError naming the first action
    /// that is not finite.
    fn ratios<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = ratios(&self.inner, actions.as_slice()?)?;
        Ok(PyArray1::from_vec(py, t))
    }

    /// The inverse map T -> a for each T (rounded, not clipped).
    fn actions<'py>(
        &self,
        py: Python<'py>,
        ratios: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let a = ratios
            .as_array()
            .iter()
            .map(|&t| self.inner.action(t))
            .collect();
        PyArray1::from_vec(py, a)
    }

    /// For each T the action in [-1, 1] whose image is nearest it (within one ulp of
    /// T - T_lo; the range's ends outside it).
    fn exact_actions<'py>(
        &self,
        py: Python<'py>,
        ratios: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = ratios
            .as_array()
            .iter()
            .map(|&t| self.inner.exact_action(t).map_err(control_err))
            .collect::<PyResult<Vec<f64>>>()?;
        Ok(PyArray1::from_vec(py, a))
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let m = slf.get().inner;
        Ok((
            slf.get_type().into_any(),
            (m.lo, m.hi).into_pyobject(slf.py())?,
        ))
    }

    fn __repr__(&self) -> String {
        format!("ActionMap({:?}, {:?})", self.inner.lo, self.inner.hi)
    }
}

/// T of each action: the one check of the actions' values. With more than one action the
/// error names the env.
pub(crate) fn ratios(map: &ActionMap, actions: &[f64]) -> PyResult<Vec<f64>> {
    actions
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            map.ratio(a).map_err(|e| match actions.len() {
                1 => control_err(e),
                _ => pyo3::exceptions::PyValueError::new_err(format!("env {i}: {e}")),
            })
        })
        .collect()
}
