//! The ODE control (2.7) for the target inclination angle and its gains from pole placement
//! on the linearised model ((2.8)-(2.10)).

use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, positive, ControlError};

/// Gains of (2.7): theta_dot = a (Z - Z~) + b (V - V~) + c (theta - theta~).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OdeGains {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl OdeGains {
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self, ControlError> {
        finite("gain a", a)?;
        finite("gain b", b)?;
        finite("gain c", c)?;
        Ok(Self { a, b, c })
    }

    /// Gains placing the roots of (2.9), -l^3 + c l^2 - b mu l - a mu = 0, at `poles` (real,
    /// all < 0). By Vieta, with s1 = sum p_i, s2 = sum_{i<j} p_i p_j, s3 = p_1 p_2 p_3:
    /// c = s1, b = s2 / mu, a = -s3 / mu. Poles (-3, -4, -5) give a = 60/mu, b = 47/mu, c = -12
    /// (2.10).
    pub fn from_poles(poles: [f64; 3], mu: f64) -> Result<Self, ControlError> {
        finite("mu", mu)?;
        if mu == 0.0 {
            return Err(invalid("mu", "!= 0", mu));
        }
        for p in poles {
            finite("pole", p)?;
            if p >= 0.0 {
                return Err(invalid("pole", "< 0 (a stable closed loop)", p));
            }
        }
        let [p1, p2, p3] = poles;
        let s1 = p1 + p2 + p3;
        let s2 = p1 * p2 + p1 * p3 + p2 * p3;
        let s3 = p1 * p2 * p3;
        Self::new(-s3 / mu, s2 / mu, s1) // (2.9), (2.10)
    }

    /// The paper's gains for `mu`: poles -3, -4, -5 (2.10).
    pub fn paper(mu: f64) -> Result<Self, ControlError> {
        Self::from_poles([-3.0, -4.0, -5.0], mu)
    }
}

/// The ODE controller (2.7), integrated once per SPH step.
///
/// Integrator: forward Euler, theta(t+dt) = theta(t) + dt theta_dot(t) with Z(t), V(t). It
/// matches the paper's explicit time stepping, uses only + and * (bitwise reproducible across
/// machines, unlike an exp-based exact update), and at dt = 5e-4, c = -12 the factor
/// |1 + c dt| = 0.994 is far inside the stability limit |c| dt < 2.
///
/// Time level: `theta` holds theta(t) when T(t) is formed (2.13); [`Self::advance`] then moves
/// it to t + dt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OdeController {
    pub gains: OdeGains,
    /// Z~ (2.7).
    pub target_z: f64,
    /// V~ (2.7), 0 in the wave frame.
    pub target_v: f64,
    /// theta~ (2.7).
    pub theta_tilde: f64,
    /// theta(t), the state.
    pub theta: f64,
}

impl OdeController {
    /// A controller with V~ = 0. The paper does not give theta(0); the recommended choice is
    /// the board's observed angle theta_hat at the start of the controlled run, so that T
    /// starts at 0.5 (no jerk) whenever theta_hat <= theta_m.
    pub fn new(
        gains: OdeGains,
        target_z: f64,
        theta_tilde: f64,
        theta0: f64,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            gains: OdeGains::new(gains.a, gains.b, gains.c)?,
            target_z: finite("target position Z~", target_z)?,
            target_v: 0.0,
            theta_tilde: finite("target angle theta~", theta_tilde)?,
            theta: finite("initial angle theta(0)", theta0)?,
        })
    }

    /// Sets V~ (default 0).
    pub fn with_target_v(mut self, target_v: f64) -> Result<Self, ControlError> {
        self.target_v = finite("target velocity V~", target_v)?;
        Ok(self)
    }

    /// (2.7) at the current theta.
    pub fn theta_dot(&self, z: f64, v: f64) -> f64 {
        let g = self.gains;
        g.a * (z - self.target_z)
            + g.b * (v - self.target_v)
            + g.c * (self.theta - self.theta_tilde)
    }

    /// One forward-Euler step of (2.7) from t to t + dt with Z(t), V(t); returns theta(t + dt).
    pub fn advance(&mut self, z: f64, v: f64, dt: f64) -> Result<f64, ControlError> {
        finite("board position Z", z)?;
        finite("board velocity V", v)?;
        positive("time step dt", dt)?;
        self.theta += dt * self.theta_dot(z, v);
        Ok(self.theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gains() {
        for mu in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
            let g = OdeGains::paper(mu).unwrap();
            assert!((g.a - 60.0 / mu).abs() < 1e-14 * g.a.abs());
            assert!((g.b - 47.0 / mu).abs() < 1e-14 * g.b.abs());
            assert_eq!(g.c, -12.0);
        }
    }

    #[test]
    fn from_poles_rejects_bad_input() {
        let e = OdeGains::from_poles([-3.0, -4.0, -5.0], 0.0)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "control: mu must be != 0, got 0");
        let e = OdeGains::from_poles([-3.0, -4.0, -5.0], f64::NAN)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mu") && e.contains("NaN"), "{e}");
        let e = OdeGains::from_poles([-3.0, 0.0, -5.0], 1.0)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "control: pole must be < 0 (a stable closed loop), got 0");
        let e = OdeGains::from_poles([-3.0, 2.0, -5.0], 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("pole"), "{e}");
        assert!(OdeGains::from_poles([f64::INFINITY, -1.0, -5.0], 1.0).is_err());
    }

    #[test]
    fn euler_step_of_2_7() {
        let g = OdeGains::paper(5.0).unwrap(); // a = 12, b = 9.4, c = -12
        let mut c = OdeController::new(g, -0.5, -0.07, -0.05).unwrap();
        // theta_dot = 12 (-0.4 + 0.5) + 9.4 (0.1) - 12 (-0.05 + 0.07) = 1.2 + 0.94 - 0.24 = 1.9
        assert!((c.theta_dot(-0.4, 0.1) - 1.9).abs() < 1e-14);
        let th = c.advance(-0.4, 0.1, 0.01).unwrap();
        assert!((th - (-0.05 + 0.019)).abs() < 1e-15);
        assert!(c
            .advance(f64::NAN, 0.0, 0.01)
            .unwrap_err()
            .to_string()
            .contains("position Z"));
        assert!(c
            .advance(0.0, 0.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        assert!(OdeController::new(g, f64::NAN, 0.0, 0.0).is_err());
        assert!(c.clone().with_target_v(f64::INFINITY).is_err());
    }
}
