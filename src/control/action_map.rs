//! The agent's action a in [-1, 1] as the foot ratio T of (2.11)-(2.12): the one map every
//! front (the Python envs, the baselines' exact inverse) uses.

use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, ControlError};

/// How many ulps either side of the rounded inverse [`ActionMap::exact_action`] tries.
const SEARCH_ULPS: usize = 4;

/// T = T_lo + (a + 1) / 2 (T_hi - T_lo), a clipped to [-1, 1] first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionMap {
    pub lo: f64,
    pub hi: f64,
}

impl ActionMap {
    /// The range of T in `external` mode: both feet loaded and beyond (T < 0 or > 1 pulls).
    pub const EXTERNAL: (f64, f64) = (-1.0, 2.0);
    /// The range of the residual added to the ODE's T in `ode_residual` mode (a = 0 is the
    /// paper's controller unchanged).
    pub const RESIDUAL: (f64, f64) = (-0.5, 0.5);

    pub fn new(lo: f64, hi: f64) -> Result<Self, ControlError> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
            return Err(invalid(
                "t_range",
                "finite with low < high",
                format!("({lo}, {hi})"),
            ));
        }
        Ok(Self { lo, hi })
    }

    /// T of the action `a`; a non-finite action is refused (it is the one check of the
    /// action's value on its way in).
    pub fn ratio(&self, a: f64) -> Result<f64, ControlError> {
        if !a.is_finite() {
            return Err(invalid(
                "action",
                "finite (it is clipped to [-1, 1], then mapped onto t_range)",
                a,
            ));
        }
        Ok(self.image(a))
    }

    /// The map itself, for a finite `a`.
    fn image(&self, a: f64) -> f64 {
        let a = a.clamp(-1.0, 1.0);
        self.lo + (a + 1.0) * 0.5 * (self.hi - self.lo)
    }

    /// The inverse map T -> a, rounded, not clipped.
    pub fn action(&self, t: f64) -> f64 {
        2.0 * (t - self.lo) / (self.hi - self.lo) - 1.0
    }

    /// The action in [-1, 1] whose image [`Self::ratio`] is nearest `t`.
    ///
    /// Not every float64 T is an image: `a + 1` rounds a to the ulp of 1 and the product with
    /// (T_hi - T_lo) / 2 rounds again, so the reachable T - T_lo are a subset of the float64
    /// grid. The neighbours of the rounded inverse are searched; the residual |T_applied - T|
    /// is at most one ulp of T - T_lo. Outside the range the ends are exact (the map clips).
    pub fn exact_action(&self, t: f64) -> Result<f64, ControlError> {
        finite("foot ratio T to invert", t)?;
        if t < self.lo {
            return Ok(-1.0);
        }
        if t > self.hi {
            return Ok(1.0);
        }
        let a0 = self.action(t);
        let (mut best, mut best_err) = (a0, (self.image(a0) - t).abs());
        for up in [true, false] {
            let mut a = a0;
            for _ in 0..SEARCH_ULPS {
                if best_err == 0.0 {
                    return Ok(best);
                }
                a = if up { a.next_up() } else { a.next_down() };
                if !(-1.0..=1.0).contains(&a) {
                    break;
                }
                let err = (self.image(a) - t).abs();
                if err < best_err {
                    (best, best_err) = (a, err);
                }
            }
        }
        Ok(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_clip_and_inverse() {
        let m = ActionMap::new(-1.0, 2.0).unwrap();
        assert_eq!(m.ratio(0.5).unwrap(), 1.25);
        assert_eq!(m.ratio(-1.0).unwrap(), -1.0);
        assert_eq!(m.ratio(7.0).unwrap(), 2.0);
        assert_eq!(m.ratio(-7.0).unwrap(), -1.0);
        assert_eq!(m.action(1.25), 0.5);
        assert_eq!(m.exact_action(0.5).unwrap(), 0.0);
        assert_eq!(m.exact_action(-7.0).unwrap(), -1.0);
        assert_eq!(m.exact_action(9.0).unwrap(), 1.0);
        // The search never does worse than the plain inverse and stays within one ulp.
        for k in 0..2000 {
            let t = 0.5 + 1.4 * (k as f64).sin();
            let ours = (m.ratio(m.exact_action(t).unwrap()).unwrap() - t).abs();
            let plain = (m.ratio(m.action(t)).unwrap() - t).abs();
            assert!(ours <= plain, "{t}");
            let ulp = ((t - m.lo).next_up() - (t - m.lo)).abs();
            assert!(ours <= ulp, "{t}: {ours} > {ulp}");
        }
    }

    #[test]
    fn bad_inputs_are_named() {
        let e = ActionMap::new(1.0, 1.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "control: t_range must be finite with low < high, got (1, 1)"
        );
        assert!(ActionMap::new(f64::NAN, 1.0).is_err());
        assert!(ActionMap::new(-f64::MAX, f64::MAX).is_err());
        let m = ActionMap::new(-0.5, 0.5).unwrap();
        let e = m.ratio(f64::NAN).unwrap_err().to_string();
        assert_eq!(
            e,
            "control: action must be finite (it is clipped to [-1, 1], then mapped onto t_range), got NaN"
        );
        assert!(m.ratio(f64::INFINITY).is_err());
        assert!(m.exact_action(f64::NAN).is_err());
    }
}
