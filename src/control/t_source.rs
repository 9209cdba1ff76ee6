//! Where the foot ratio T of (2.11)-(2.12) comes from each step.

use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, positive, ControlError};
use super::foot_forces::FootForceParams;
use super::ode_controller::OdeController;

/// The source of T.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TSource {
    /// The paper's ODE control: T from (2.13) with theta from (2.7).
    Ode(OdeController),
    /// T set from outside before each step (the RL action).
    External(f64),
    /// The paper's ODE control plus a correction set from outside before each step (a learned
    /// residual policy): T = (2.13) + residual. Not the paper's.
    OdeResidual {
        controller: OdeController,
        residual: f64,
    },
    /// No control: equal feet, T = 0.5.
    NoControl,
}

impl TSource {
    /// An external source with a first value of T.
    pub fn external(t: f64) -> Result<Self, ControlError> {
        Ok(Self::External(finite("external foot ratio T", t)?))
    }

    /// Sets the external value for the next step: T for `External`, the residual added to the
    /// ODE's T for `OdeResidual`. Errors if it is not finite or the source takes no external
    /// value (silently replacing an ODE controller would lose its state).
    pub fn set_external(&mut self, t: f64) -> Result<(), ControlError> {
        finite("external foot ratio T", t)?;
        match self {
            Self::External(v) | Self::OdeResidual { residual: v, .. } => {
                *v = t;
                Ok(())
            }
            _ => Err(invalid(
                "T source for set_external",
                "External or OdeResidual",
                format!("{self:?}"),
            )),
        }
    }

    /// The ODE controller, if this source has one.
    pub fn ode_controller(&self) -> Option<&OdeController> {
        match self {
            Self::Ode(c) | Self::OdeResidual { controller: c, .. } => Some(c),
            _ => None,
        }
    }

    /// The ODE controller, mutably, if this source has one.
    pub fn ode_controller_mut(&mut self) -> Option<&mut OdeController> {
        match self {
            Self::Ode(c) | Self::OdeResidual { controller: c, .. } => Some(c),
            _ => None,
        }
    }

    /// T(t) for this step from Z(t), V(t) and theta_hat(t); for `Ode` this also advances theta
    /// from t to t + dt ((2.7), after forming (2.13) with theta(t)).
    pub fn ratio(
        &mut self,
        params: &FootForceParams,
        z: f64,
        v: f64,
        theta_hat: f64,
        dt: f64,
    ) -> Result<f64, ControlError> {
        finite("board position Z", z)?;
        finite("board velocity V", v)?;
        finite("observed angle theta_hat", theta_hat)?;
        positive("time step dt", dt)?;
        match self {
            Self::Ode(c) => {
                let t = params.ratio(theta_hat, c.theta); // (2.13)
                c.advance(z, v, dt)?; // (2.7)
                Ok(t)
            }
            Self::OdeResidual {
                controller: c,
                residual,
            } => {
                let t = params.ratio(theta_hat, c.theta) + *residual; // (2.13) + residual
                c.advance(z, v, dt)?; // (2.7)
                finite("foot ratio T (ODE + residual)", t)
            }
            Self::External(t) => finite("external foot ratio T", *t),
            Self::NoControl => Ok(0.5),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::OdeGains;

    #[test]
    fn sources() {
        let p = FootForceParams::paper();
        let mut n = TSource::NoControl;
        assert_eq!(n.ratio(&p, 0.0, 0.0, 0.3, 5e-4).unwrap(), 0.5);
        let mut e = TSource::external(0.7).unwrap();
        assert_eq!(e.ratio(&p, 0.0, 0.0, 0.0, 5e-4).unwrap(), 0.7);
        e.set_external(-0.2).unwrap();
        assert_eq!(e.ratio(&p, 0.0, 0.0, 0.0, 5e-4).unwrap(), -0.2);

        let g = OdeGains::paper(5.0).unwrap();
        let c = OdeController::new(g, -0.5, -0.07, -0.07).unwrap();
        let mut o = TSource::Ode(c.clone());
        // theta(t) = -0.07 is used for T; then theta advances by dt theta_dot.
        let t = o.ratio(&p, -0.4, 0.0, -0.06, 0.01).unwrap();
        assert!((t - 0.4).abs() < 1e-15);
        let TSource::Ode(after) = &o else {
            unreachable!()
        };
        assert!((after.theta - (-0.07 + 0.01 * c.theta_dot(-0.4, 0.0))).abs() < 1e-16);
        assert!(o.set_external(0.5).is_err());

        // The residual source is the ODE source shifted by the residual, same theta update.
        let mut r = TSource::OdeResidual {
            controller: c.clone(),
            residual: 0.0,
        };
        r.set_external(0.25).unwrap();
        let tr = r.ratio(&p, -0.4, 0.0, -0.06, 0.01).unwrap();
        assert!((tr - (t + 0.25)).abs() < 1e-15);
        assert_eq!(r.ode_controller(), o.ode_controller());
        assert!(TSource::NoControl.ode_controller().is_none());
    }

    #[test]
    fn external_rejects_non_finite() {
        let e = TSource::external(f64::NAN).unwrap_err().to_string();
        assert_eq!(e, "control: external foot ratio T must be finite, got NaN");
        let mut s = TSource::external(0.5).unwrap();
        assert!(s.set_external(f64::INFINITY).is_err());
        assert_eq!(s, TSource::External(0.5));
        // A NaN put in directly is caught when T is used.
        let mut s = TSource::External(f64::NAN);
        let p = FootForceParams::paper();
        assert!(s.ratio(&p, 0.0, 0.0, 0.0, 5e-4).is_err());
        assert!(TSource::NoControl
            .ratio(&p, 0.0, 0.0, f64::NAN, 5e-4)
            .is_err());
    }
}
