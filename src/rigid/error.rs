use std::fmt::Display;
use thiserror::Error;

/// Errors from building or stepping a rigid body. Messages name the parameter and its limit.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RigidError {
    #[error("rigid body: {name} must be {limit}, got {value}")]
    InvalidParameter {
        name: &'static str,
        limit: &'static str,
        value: String,
    },
    #[error("rigid body: {0}")]
    Numerical(String),
}

pub(crate) fn invalid(name: &'static str, limit: &'static str, value: impl ToString) -> RigidError {
    RigidError::InvalidParameter {
        name,
        limit,
        value: value.to_string(),
    }
}

/// Checks `x > 0` and finite.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64, RigidError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(invalid(name, "finite and > 0", x))
    }
}

/// `x` if `is_finite` (its every component is finite), else the error naming `name`.
pub(crate) fn finite<T: Display>(
    name: &'static str,
    x: T,
    is_finite: bool,
) -> Result<T, RigidError> {
    if is_finite {
        Ok(x)
    } else {
        Err(invalid(name, "finite", x))
    }
}
