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

pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64, RigidError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(invalid(name, "finite", x))
    }
}

/// Checks that a rotation matrix, given as its entries' max |R^T R - I| and its determinant, is
/// a proper rotation to 1e-9.
pub(crate) fn check_rotation(max_error: f64, determinant: f64) -> Result<(), RigidError> {
    if !(max_error <= 1e-9 && determinant > 0.0) {
        return Err(invalid(
            "rotation",
            "orthonormal to 1e-9 with det +1",
            format!("max|R^T R - I| = {max_error:e}, det = {determinant}"),
        ));
    }
    Ok(())
}
