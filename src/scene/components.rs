//! The vectors of a scene (positions, sizes, velocities, gravity): finite numbers, checked when
//! the scene is read. Their count, the scene's dimension, is checked by validation.

use crate::checks::Limit;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Deref;

/// The components of one scene vector, all finite. Reads as a slice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<f64>", into = "Vec<f64>")]
pub struct Components(Vec<f64>);

impl Deref for Components {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        &self.0
    }
}

impl<'a> IntoIterator for &'a Components {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

/// A vector with a NaN or infinite component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonFiniteComponent(pub f64);

impl fmt::Display for NonFiniteComponent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "components must be finite, got {}", self.0)
    }
}

impl TryFrom<Vec<f64>> for Components {
    type Error = NonFiniteComponent;

    fn try_from(v: Vec<f64>) -> Result<Self, Self::Error> {
        match v.iter().find(|&&x| !Limit::Finite.admits(x)) {
            Some(&x) => Err(NonFiniteComponent(x)),
            None => Ok(Components(v)),
        }
    }
}

impl From<Components> for Vec<f64> {
    fn from(c: Components) -> Vec<f64> {
        c.0
    }
}

#[cfg(test)]
mod tests {
    use super::Components;

    #[test]
    fn non_finite_components_are_refused() {
        assert_eq!(
            &*Components::try_from(vec![0.0, -9.81]).unwrap(),
            &[0.0, -9.81]
        );
        let err = Components::try_from(vec![0.0, f64::NAN]).unwrap_err();
        assert_eq!(err.to_string(), "components must be finite, got NaN");
    }
}
