//! The paper's law as a value outside a board: the parameters of (2.7) and (2.13), stepped
//! through the same [`TSource::Ode`] the board steps, so that a policy outside the simulation
//! (the Python baselines) forms the board's T bitwise from the same inputs.

use serde::{Deserialize, Serialize};

use super::error::{finite, ControlError};
use super::foot_forces::FootForceParams;
use super::ode_controller::{OdeController, OdeGains};
use super::t_source::TSource;
use glam::DVec3;

/// (2.7) with its gains from the poles (2.9)-(2.10), and (2.13).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OdeLaw {
    /// mu of (2.8)-(2.10).
    pub mu: f64,
    /// The closed-loop poles of (2.9).
    pub poles: [f64; 3],
    /// theta~ of (2.7) (a policy may move it per step, see [`Self::step`]).
    pub theta_tilde: f64,
    /// V~ of (2.7).
    pub target_v: f64,
    gains: OdeGains,
    feet: FootForceParams,
}

/// The paper's poles (2.10).
pub const PAPER_POLES: [f64; 3] = [-3.0, -4.0, -5.0];

impl OdeLaw {
    /// Checked as the scene's `[control]` is: the gains through [`OdeGains::from_poles`],
    /// sigma and theta_m through [`FootForceParams::new`].
    pub fn new(
        mu: f64,
        poles: [f64; 3],
        theta_tilde: f64,
        sigma: f64,
        theta_max: f64,
        target_v: f64,
    ) -> Result<Self, ControlError> {
        let gains = OdeGains::from_poles(poles, mu)?;
        let feet = FootForceParams::new(0.0, sigma, theta_max, DVec3::ZERO, DVec3::ZERO)?;
        Ok(Self {
            mu,
            poles,
            theta_tilde: finite("target angle theta~", theta_tilde)?,
            target_v: finite("target velocity V~", target_v)?,
            gains,
            feet,
        })
    }

    pub fn gains(&self) -> OdeGains {
        self.gains
    }

    /// sigma of (2.13).
    pub fn sigma(&self) -> f64 {
        self.feet.sigma
    }

    /// theta_m of (2.13).
    pub fn theta_max(&self) -> f64 {
        self.feet.theta_max
    }

    /// (2.13), not clipped.
    pub fn ratio(&self, theta_hat: f64, theta: f64) -> f64 {
        self.feet.ratio(theta_hat, theta)
    }

    /// The controller of (2.7) at theta(t) = `theta`, aiming at Z~ = `target_z` with
    /// `theta_tilde` for theta~.
    pub fn controller(
        &self,
        target_z: f64,
        theta_tilde: f64,
        theta: f64,
    ) -> Result<OdeController, ControlError> {
        OdeController::new(self.gains, target_z, theta_tilde, theta)?.with_target_v(self.target_v)
    }

    /// One SPH step of the board's ODE source: T(t) from (2.13) with theta(t), then theta
    /// moved to t + dt by (2.7). Returns (T(t), theta(t + dt)).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        theta: f64,
        z: f64,
        target_z: f64,
        v: f64,
        theta_hat: f64,
        dt: f64,
        theta_tilde: f64,
    ) -> Result<(f64, f64), ControlError> {
        let mut source = TSource::Ode(self.controller(target_z, theta_tilde, theta)?);
        let t = source.ratio(&self.feet, z, v, theta_hat, dt)?;
        let theta = source.ode_controller().map_or(f64::NAN, |c| c.theta);
        Ok((t, theta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_board_source_step_by_step() {
        let law = OdeLaw::new(5.0, PAPER_POLES, -0.07, 10.0, -0.05, 0.0).unwrap();
        let g = OdeGains::paper(5.0).unwrap();
        let mut board = TSource::Ode(OdeController::new(g, -0.5, -0.07, -0.06).unwrap());
        let feet = FootForceParams::new(10.0, 10.0, -0.05, DVec3::ZERO, DVec3::ZERO).unwrap();
        let mut theta = -0.06;
        for k in 0..50 {
            let (z, v, th_hat) = (-0.4 + 0.01 * k as f64, 0.1, -0.06 + 1e-3 * k as f64);
            let want = board.ratio(&feet, z, v, th_hat, 5e-4).unwrap();
            let (t, next) = law.step(theta, z, -0.5, v, th_hat, 5e-4, -0.07).unwrap();
            assert_eq!(t.to_bits(), want.to_bits());
            assert_eq!(
                next.to_bits(),
                board.ode_controller().unwrap().theta.to_bits()
            );
            theta = next;
        }
        assert!((law.ratio(-0.06, -0.07) - 0.4).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = OdeLaw::new(0.0, PAPER_POLES, -0.07, 10.0, -0.05, 0.0)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "control: mu must be != 0, got 0");
        assert!(OdeLaw::new(5.0, [-3.0, 0.0, -5.0], -0.07, 10.0, -0.05, 0.0)
            .unwrap_err()
            .to_string()
            .contains("pole"));
        assert!(OdeLaw::new(5.0, PAPER_POLES, -0.07, -1.0, -0.05, 0.0)
            .unwrap_err()
            .to_string()
            .contains("sigma"));
        let law = OdeLaw::new(5.0, PAPER_POLES, -0.07, 10.0, -0.05, 0.0).unwrap();
        assert!(law
            .step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.07)
            .unwrap_err()
            .to_string()
            .contains("dt"));
    }
}
