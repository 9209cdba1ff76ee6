//! `surf_env._core`: the pyo3 module behind the Python package `surf_env` (built by maturin
//! with `--features python`). A thin layer over [`crate::rl`] and, for the action map and
//! the paper's law outside a board, [`crate::control`]: it converts arguments and
//! results (numpy arrays), runs every call without the GIL under [`errors::guarded`] (no panic
//! crosses into Python; Ctrl-C stops a long call), and maps errors once (`From<SimError>`).

mod control;
mod env;
mod errors;
mod spec;
mod vec_env;

use crate::particles::Kind;
use crate::rl;
use errors::{guarded, BlowUpError, SurfEnvError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Scene facts the Python side needs (spaces, rendering, defaults).
fn scene_info<'py>(py: Python<'py>, env: &rl::Env) -> PyResult<Bound<'py, PyDict>> {
    let c = env.config();
    let b = c.board.as_ref().expect("checked by the spec");
    let ctl = c.control.as_ref().expect("checked by the spec");
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    d.set_item("dimension", c.dimension)?;
    d.set_item("dt", c.time.dt)?;
    d.set_item("release_time", b.release_time)?;
    d.set_item("end_time", c.time.end)?;
    d.set_item("domain_min", c.domain.min.to_vec())?;
    d.set_item("domain_max", c.domain.max.to_vec())?;
    d.set_item("board_size", b.size.to_vec())?;
    d.set_item("board_centre", b.centre.to_vec())?;
    d.set_item("target_z", ctl.target_z)?;
    d.set_item("sigma", ctl.sigma)?;
    d.set_item("theta_max", ctl.theta_max)?;
    d.set_item("surfer_weight", ctl.surfer_weight)?;
    d.set_item("h", c.fluid.h)?;
    d.set_item("profile", c.numerics.profile.name())?;
    d.set_item("artificial_viscosity", c.numerics.artificial_viscosity)?;
    d.set_item("obs_scale", env.obs_scale().to_vec())?;
    d.set_item("max_steps", env.max_steps())?;
    d.set_item("substeps", env.spec.control_interval)?;
    d.set_item("scene_toml", c.to_toml())?;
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
    let config = crate::scene::SceneConfig::load_with_named(scene, &overrides, "overrides")?;
    Ok(crate::relax::snapshot_path(&cache_dir, &config))
}

/// A scene with `overrides` applied, resolved (every profile's values in force), as TOML: what
/// an env of these arguments runs, read without building it.
#[pyfunction]
fn scene_toml(scene: &str, overrides: Vec<String>) -> PyResult<String> {
    Ok(crate::scene::SceneConfig::load_with_named(scene, &overrides, "overrides")?.to_toml())
}

/// Test hook: panics inside the guarded region, to check that no panic crosses into Python.
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    guarded(py, None, |_| -> Result<(), crate::SimError> {
        panic!("deliberate test panic")
    })
}

/// Test hook: a call that runs until interrupted (or `seconds` pass), polling the cancel
/// flag as the SPH loops do; returns the seconds it ran.
#[pyfunction]
fn _sleep_for_test(py: Python<'_>, seconds: f64) -> PyResult<f64> {
    guarded(py, None, |c| {
        let start = std::time::Instant::now();
        while start.elapsed().as_secs_f64() < seconds {
            c.check("the test sleep")?;
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        Ok(start.elapsed().as_secs_f64())
    })
}

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    errors::note_import();
    m.add_class::<spec::PySpec>()?;
    m.add_class::<env::PyEnv>()?;
    m.add_class::<vec_env::PyVecEnv>()?;
    m.add_class::<vec_env::PyBatchStep>()?;
    m.add_class::<control::PyOdeLaw>()?;
    m.add_class::<control::PyActionMap>()?;
    m.add_function(wrap_pyfunction!(env::_restore_env, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scenes, m)?)?;
    m.add_function(wrap_pyfunction!(snapshot_path, m)?)?;
    m.add_function(wrap_pyfunction!(scene_toml, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(_sleep_for_test, m)?)?;
    m.add("SurfEnvError", py.get_type::<SurfEnvError>())?;
    m.add("BlowUpError", py.get_type::<BlowUpError>())?;
    m.add("OBS_DIM", rl::OBS_DIM)?;
    m.add("OBS_NAMES", rl::OBS_LAYOUT.map(|(n, _)| n).to_vec())?;
    m.add("OBS_MEANINGS", rl::OBS_LAYOUT.map(|(_, w)| w).to_vec())?;
    m.add("BOARD_KEYS", rl::BOARD_KEYS.to_vec())?;
    let controllers = PyDict::new(py);
    for (name, _, what) in rl::CONTROLLERS {
        controllers.set_item(name, what)?;
    }
    m.add("CONTROLLERS", controllers)?;
    let t_ranges = PyDict::new(py);
    t_ranges.set_item("external", crate::control::ActionMap::EXTERNAL)?;
    t_ranges.set_item("ode_residual", crate::control::ActionMap::RESIDUAL)?;
    m.add("DEFAULT_T_RANGE", t_ranges)?;
    let limits = PyDict::new(py);
    limits.set_item("control_interval", rl::spec::limits::MAX_CONTROL_INTERVAL)?;
    limits.set_item("warmup_steps", rl::spec::limits::MAX_WARMUP_STEPS)?;
    limits.set_item("num_envs", rl::spec::limits::MAX_ENVS)?;
    limits.set_item("num_threads", rl::spec::max_threads())?;
    limits.set_item("start_velocity", rl::spec::limits::MAX_KICK_VELOCITY)?;
    limits.set_item("start_pitch_rate", rl::spec::limits::MAX_KICK_PITCH_RATE)?;
    limits.set_item("start_offset", rl::spec::limits::MAX_KICK_OFFSET)?;
    limits.set_item("start_pitch", rl::spec::limits::MAX_KICK_PITCH)?;
    m.add("LIMITS", limits)?;
    let kinds = PyDict::new(py);
    for k in Kind::ALL {
        kinds.set_item(k.name(), k as u8)?;
    }
    m.add("KINDS", kinds)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
