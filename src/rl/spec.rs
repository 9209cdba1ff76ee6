//! What an env is made of: the scene, the controller mode, the control interval and the
//! episode length, checked once here (the Python layer passes them through unchanged).

use crate::error::{Result, SimError};
use crate::scene::{ControlMode, SceneConfig};
use std::path::PathBuf;

/// The controller modes by the name users pass, with what the action does in each.
pub const CONTROLLERS: [(&str, ControlMode, &str); 4] = [
    (
        "external",
        ControlMode::External,
        "the action sets T of (2.13)",
    ),
    (
        "ode",
        ControlMode::Ode,
        "the paper's controller (2.7)+(2.13); the action is ignored",
    ),
    (
        "none",
        ControlMode::None,
        "equal feet, T = 0.5; the action is ignored",
    ),
    (
        "ode_residual",
        ControlMode::OdeResidual,
        "the action is added to the paper's controller's T",
    ),
];

/// Bounds of the integer arguments, so that a typo cannot start a million threads or an
/// unending call (each is far above any useful value).
pub mod limits {
    /// SPH steps per action.
    pub const MAX_CONTROL_INTERVAL: u32 = 1_000_000;
    /// SPH steps of a reset's warm-up.
    pub const MAX_WARMUP_STEPS: u32 = 1_000_000;
    /// Envs in one batch.
    pub const MAX_ENVS: usize = 1024;
    /// Rayon threads per env or batch, as a multiple of the machine's cores.
    pub const THREADS_PER_CORE: usize = 4;
    /// |dZ/dt| a reset may add to the board (m/s): twice the paper's inflow speed.
    pub const MAX_KICK_VELOCITY: f64 = 5.0;
    /// |pitch rate| a reset may add to the board (rad/s).
    pub const MAX_KICK_PITCH_RATE: f64 = 10.0;
    /// |Z offset| a reset may give the board (m): half the paper's board length.
    pub const MAX_KICK_OFFSET: f64 = 0.4;
    /// |theta_hat offset| a reset may give the board (rad).
    pub const MAX_KICK_PITCH: f64 = 0.5;
}

/// The most threads an env may ask for on this machine.
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    limits::THREADS_PER_CORE * cores
}

/// Parses a controller name, listing the valid ones if it is none of them.
pub fn parse_controller(name: &str) -> Result<ControlMode> {
    CONTROLLERS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, mode, _)| *mode)
        .ok_or_else(|| {
            let known: Vec<String> = CONTROLLERS
                .iter()
                .map(|(n, _, what)| format!("\"{n}\" ({what})"))
                .collect();
            SimError::argument(
                "controller",
                format!("`{name}` is not one of {}", known.join(", ")),
            )
        })
}

/// The name of a controller mode (the inverse of [`parse_controller`]).
pub fn controller_name(mode: ControlMode) -> &'static str {
    CONTROLLERS
        .iter()
        .find(|(_, m, _)| *m == mode)
        .map_or("none", |(n, _, _)| n)
}

/// Everything an env (or each env of a batch) is built from.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvSpec {
    /// A built-in scene name or a .toml path; it must have a [board] and a [control] section.
    pub scene: String,
    /// `key=value` overrides of the scene (TOML syntax), applied in order.
    pub overrides: Vec<String>,
    /// Where T comes from (replaces the scene's `control.mode`).
    pub controller: ControlMode,
    /// SPH steps per action (>= 1).
    pub control_interval: u32,
    /// Seconds of control per episode; the scene's `time.end - board.release_time` if None.
    pub episode_time: Option<f64>,
    /// Where relaxed snapshots are cached.
    pub cache_dir: PathBuf,
    /// Whether steps return Z after every SPH step.
    pub record_trace: bool,
    /// Rayon threads (None: the global pool, one per core).
    pub num_threads: Option<usize>,
    /// The discount of an early end's charge ([`super::reward::early_end_penalty`]), in
    /// [0, 1]: the agent's gamma (SB3's default 0.99); 1 charges every interval left in full.
    pub discount: f64,
}

impl EnvSpec {
    /// Checks the arguments that do not need the scene.
    pub fn check(&self) -> Result<()> {
        if self.control_interval == 0 || self.control_interval > limits::MAX_CONTROL_INTERVAL {
            return Err(SimError::argument(
                "control_interval",
                format!(
                    "must be between 1 and {} SPH steps per action, got {}",
                    limits::MAX_CONTROL_INTERVAL,
                    self.control_interval
                ),
            ));
        }
        if let Some(t) = self.episode_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(SimError::argument(
                    "episode_time",
                    format!("must be a positive number of seconds, got {t} (the scene's time.end - board.release_time if not given)"),
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.discount) {
            return Err(SimError::argument(
                "discount",
                format!(
                    "must be in [0, 1] (the agent's gamma), got {}",
                    self.discount
                ),
            ));
        }
        if let Some(n) = self.num_threads {
            let max = max_threads();
            if n == 0 || n > max {
                return Err(SimError::argument(
                    "num_threads",
                    format!(
                        "must be between 1 and {max} ({} x this machine's cores), or None for one per core; got {n}",
                        limits::THREADS_PER_CORE
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The scene with its overrides and this spec's controller, checked for a board and a
    /// controller section.
    pub fn scene_config(&self) -> Result<SceneConfig> {
        self.check()?;
        let mut config = SceneConfig::load_with_named(&self.scene, &self.overrides, "overrides")?;
        if config.board.is_none() {
            return Err(SimError::argument(
                "scene",
                format!(
                    "scene `{}` has no [board]: use a surf_board_* scene",
                    config.name
                ),
            ));
        }
        let Some(control) = config.control.as_mut() else {
            return Err(SimError::argument(
                "scene",
                format!("scene `{}` has no [control] section", config.name),
            ));
        };
        control.mode = self.controller;
        config.validate()?;
        Ok(config)
    }

    /// How many SPH steps one episode lasts in `config` (at least one).
    pub fn max_steps(&self, config: &SceneConfig) -> u64 {
        let release = config.board.as_ref().map_or(0.0, |b| b.release_time);
        let seconds = self.episode_time.unwrap_or(config.time.end - release);
        crate::scene::steps_for(seconds, config.time.dt).max(1)
    }

    /// Whether the action reaches the board in this mode.
    pub fn takes_action(&self) -> bool {
        matches!(
            self.controller,
            ControlMode::External | ControlMode::OdeResidual
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> EnvSpec {
        EnvSpec {
            scene: "surf_board_2d".into(),
            overrides: vec![],
            controller: ControlMode::External,
            control_interval: 20,
            episode_time: None,
            cache_dir: PathBuf::from("/nonexistent"),
            record_trace: false,
            num_threads: None,
            discount: 0.99,
        }
    }

    #[test]
    fn controller_names_round_trip_and_a_bad_one_lists_the_valid_ones() {
        for (name, mode, _) in CONTROLLERS {
            assert_eq!(parse_controller(name).unwrap(), mode);
            assert_eq!(controller_name(mode), name);
        }
        let e = parse_controller("pid").unwrap_err().to_string();
        assert!(e.starts_with("invalid argument `controller`: `pid` is not one of"));
        for (name, _, _) in CONTROLLERS {
            assert!(e.contains(&format!("\"{name}\"")), "{e}");
        }
    }

    #[test]
    fn integer_arguments_are_bounded_with_the_limit_named() {
        let mut s = spec();
        s.control_interval = 0;
        assert!(s.check().unwrap_err().to_string().contains("between 1 and"));
        s.control_interval = limits::MAX_CONTROL_INTERVAL + 1;
        assert!(s.check().is_err());
        let mut s = spec();
        s.num_threads = Some(max_threads() + 1);
        let e = s.check().unwrap_err().to_string();
        assert!(e.contains("`num_threads`") && e.contains(&max_threads().to_string()));
        s.num_threads = Some(0);
        assert!(s.check().is_err());
        let mut s = spec();
        s.episode_time = Some(f64::NAN);
        assert!(s.check().unwrap_err().to_string().contains("episode_time"));
        for bad in [-0.1, 1.5, f64::NAN] {
            let mut s = spec();
            s.discount = bad;
            let e = s.check().unwrap_err().to_string();
            assert!(e.contains("`discount`") && e.contains("[0, 1]"), "{e}");
        }
    }

    #[test]
    fn the_controller_replaces_the_scene_mode_without_reparsing() {
        let mut s = spec();
        s.controller = ControlMode::OdeResidual;
        let c = s.scene_config().unwrap();
        assert_eq!(c.control.unwrap().mode, ControlMode::OdeResidual);
        let mut s = spec();
        s.scene = "dam_break_2d".into();
        assert!(s
            .scene_config()
            .unwrap_err()
            .to_string()
            .contains("no [board]"));
    }
}
