//! Range checks on real parameters, one set for the whole crate. A check returns the value or
//! the [`OutOfRange`] that says which limit it broke; the caller wraps that in its own error
//! with the parameter's name (a scene key, a command-line argument, a controller parameter).

use std::fmt;

/// A limit a real parameter must satisfy. NaN and the infinities break every one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    Finite,
    Positive,
    NonNegative,
    Negative,
    NonZero,
}

impl Limit {
    pub fn admits(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Limit::Finite => true,
                Limit::Positive => x > 0.0,
                Limit::NonNegative => x >= 0.0,
                Limit::Negative => x < 0.0,
                Limit::NonZero => x != 0.0,
            }
    }

    /// The limit as error messages spell it.
    pub fn as_str(self) -> &'static str {
        match self {
            Limit::Finite => "finite",
            Limit::Positive => "finite and > 0",
            Limit::NonNegative => "finite and >= 0",
            Limit::Negative => "finite and < 0",
            Limit::NonZero => "finite and non-zero",
        }
    }

    pub fn check(self, x: f64) -> Result<f64, OutOfRange> {
        if self.admits(x) {
            Ok(x)
        } else {
            Err(OutOfRange {
                limit: self,
                value: x,
            })
        }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A value outside its limit; displays as "must be finite and > 0, got 0".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfRange {
    pub limit: Limit,
    pub value: f64,
}

impl fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "must be {}, got {}", self.limit, self.value)
    }
}

#[cfg(test)]
mod tests {
    use super::Limit;

    #[test]
    fn every_limit_refuses_nan_and_infinities() {
        for limit in [
            Limit::Finite,
            Limit::Positive,
            Limit::NonNegative,
            Limit::Negative,
            Limit::NonZero,
        ] {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!limit.admits(x), "{limit} admits {x}");
            }
        }
    }

    #[test]
    fn limits_at_their_bounds() {
        assert!(Limit::NonNegative.admits(0.0) && !Limit::Positive.admits(0.0));
        assert!(!Limit::Negative.admits(0.0) && Limit::Negative.admits(-1e-300));
        assert!(!Limit::NonZero.admits(0.0) && !Limit::NonZero.admits(-0.0));
        assert_eq!(
            Limit::Positive.check(0.0).unwrap_err().to_string(),
            "must be finite and > 0, got 0"
        );
        assert_eq!(Limit::Finite.check(-3.5), Ok(-3.5));
    }
}
