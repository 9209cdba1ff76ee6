use thiserror::Error;

/// Errors from the control module. Messages name the parameter and its limit.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    #[error("control: {name} must be {limit}, got {value}")]
    InvalidParameter {
        name: &'static str,
        limit: &'static str,
        value: String,
    },
    #[error("control: {0}")]
    Other(String),
}

pub(crate) fn invalid(
    name: &'static str,
    limit: &'static str,
    value: impl ToString,
) -> ControlError {
    ControlError::InvalidParameter {
        name,
        limit,
        value: value.to_string(),
    }
}

pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64, ControlError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(invalid(name, "finite", x))
    }
}

pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64, ControlError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(invalid(name, "finite and > 0", x))
    }
}

pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64, ControlError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(invalid(name, "finite and >= 0", x))
    }
}
