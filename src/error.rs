//! The crate's error type: every failure names what went wrong and where.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum SimError {
    /// A scene parameter is missing, malformed or out of range; `key` is its TOML path.
    #[error("scene parameter `{key}`: {message}")]
    Scene { key: String, message: String },

    #[error("scene file could not be parsed: {0}")]
    Parse(String),

    #[error("unknown scene `{name}`; built-in scenes are: {known}")]
    UnknownScene { name: String, known: String },

    /// The run diverged; it stops instead of writing garbage.
    #[error("numerical blow-up at step {step} (t = {time:.6} s): {cause}")]
    BlowUp { step: u64, time: f64, cause: String },

    #[error("non-finite {what}")]
    NonFinite { what: String },

    #[error("points are spread over more than {limit} grid cells (grid {dims:?}): the run has blown up or the scene is far too large")]
    Spread { dims: [usize; 3], limit: usize },

    #[error(transparent)]
    Rigid(#[from] crate::rigid::RigidError),

    /// Its message already says "control: ...".
    #[error(transparent)]
    Control(#[from] crate::control::ControlError),

    /// A long run stopped at a caller's request (Ctrl-C), between two SPH steps.
    #[error("interrupted: {what} stopped at the caller's request")]
    Interrupted { what: String },

    #[error("snapshot: {0}")]
    Snapshot(String),

    #[error("invalid argument `{name}`: {message}")]
    Argument { name: String, message: String },

    #[error("{context}: {source}")]
    Io {
        context: String,
        #[source]
        source: std::io::Error,
    },
}

impl SimError {
    pub fn scene(key: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::Scene {
            key: key.into(),
            message: message.into(),
        }
    }

    pub fn argument(name: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::Argument {
            name: name.into(),
            message: message.into(),
        }
    }

    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        SimError::Io {
            context: context.into(),
            source,
        }
    }
}

pub type Result<T, E = SimError> = std::result::Result<T, E>;
