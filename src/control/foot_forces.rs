//! The two-point foot model: F_c1 = T W (2.11), F_c2 = (1 - T) W (2.12) with the ratio T of
//! (2.13), and the resulting force and torque about the centre of mass ((3.23), (3.24)).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, non_negative, ControlError};
use crate::dim::{Dim, Vector};
use crate::rigid::{AngVector, Angular, BodyDim, Matrix};

/// Parameters of the foot forces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FootForceParams {
    /// W, the surfer's weight (N; per unit width in 2D, the scene decides the scaling).
    pub weight: f64,
    /// sigma (2.13).
    pub sigma: f64,
    /// theta_m (2.13), the clip on the ODE angle.
    pub theta_max: f64,
    /// r_c1 relative to the centre of mass, body frame (the -z tip; gets T W).
    pub contact_1: DVec3,
    /// r_c2 relative to the centre of mass, body frame (the +z tip; gets (1 - T) W).
    pub contact_2: DVec3,
}

/// Foot forces F_c1, F_c2 (world frame) and their torque about X (3.24): the x-component in
/// the 2D y-z slice.
#[derive(Debug, Clone, Copy, Default)]
pub struct FootLoads<D: BodyDim> {
    pub f1: D::V,
    pub f2: D::V,
    pub torque: AngVector<D>,
}

fn unit<V: Vector>(d: V) -> Result<V, ControlError> {
    let l = d.length();
    if d.is_finite() && l > 0.0 {
        Ok(d / l)
    } else {
        Err(invalid("foot force direction", "finite and non-zero", d))
    }
}

impl FootForceParams {
    pub fn new(
        weight: f64,
        sigma: f64,
        theta_max: f64,
        contact_1: DVec3,
        contact_2: DVec3,
    ) -> Result<Self, ControlError> {
        non_negative("surfer weight W", weight)?;
        non_negative("sigma", sigma)?;
        finite("theta_max", theta_max)?;
        for (name, c) in [
            ("contact point r_c1", contact_1),
            ("contact point r_c2", contact_2),
        ] {
            if !c.is_finite() {
                return Err(invalid(name, "finite", c));
            }
        }
        Ok(Self {
            weight,
            sigma,
            theta_max,
            contact_1,
            contact_2,
        })
    }

    /// Section 4: W = 10, sigma = 10, theta_m = -0.05, r_c1 = (0, -0.03, -0.4),
    /// r_c2 = (0, -0.03, 0.4).
    pub fn paper() -> Self {
        Self {
            weight: 10.0,
            sigma: 10.0,
            theta_max: -0.05,
            contact_1: DVec3::new(0.0, -0.03, -0.4),
            contact_2: DVec3::new(0.0, -0.03, 0.4),
        }
    }

    /// (2.13): T = 0.5 - sigma (theta_hat - min(theta, theta_m)), not clipped to [0, 1].
    pub fn ratio(&self, theta_hat: f64, theta: f64) -> f64 {
        0.5 - self.sigma * (theta_hat - theta.min(self.theta_max))
    }

    /// (2.11), (2.12): the magnitudes (T W, (1 - T) W).
    pub fn magnitudes(&self, t: f64) -> (f64, f64) {
        (t * self.weight, (1.0 - t) * self.weight)
    }

    /// The contacts r_c1, r_c2 in the body frame of `D`: as given in 3D, their (y, z) parts
    /// in the slice (the last `D::N` components).
    fn contacts<D: Dim>(&self) -> [D::V; 2] {
        [self.contact_1, self.contact_2].map(|c| {
            let xyz = c.to_array();
            D::V::from_slice(&xyz[xyz.len() - D::N..])
        })
    }

    /// Forces along the unit vector of `direction` (world frame, e.g. gravity's direction or
    /// minus the board normal: the scene chooses) at the contacts rotated by `rotation`
    /// (body to world), and their torque sum (R r_c) x F about the centre of mass (3.24).
    pub fn loads<D: BodyDim>(
        &self,
        t: f64,
        direction: D::V,
        rotation: D::Rotation,
    ) -> Result<FootLoads<D>, ControlError> {
        finite("foot ratio T", t)?;
        let d = unit(direction)?;
        let (m1, m2) = self.magnitudes(t);
        let (f1, f2) = (d * m1, d * m2);
        let [c1, c2] = self.contacts::<D>();
        let torque = AngVector::<D>::cross(rotation.rotate(c1), f1)
            + AngVector::<D>::cross(rotation.rotate(c2), f2);
        Ok(FootLoads { f1, f2, torque })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use glam::{DMat2, DMat3, DVec2};

    #[test]
    fn ratio_on_hand_worked_values() {
        let p = FootForceParams::paper();
        // theta = -0.07 < theta_m: T = 0.5 - 10 (-0.06 + 0.07) = 0.4.
        assert!((p.ratio(-0.06, -0.07) - 0.4).abs() < 1e-15);
        // theta = -0.02 is clipped to theta_m = -0.05: T = 0.5 - 10 (-0.06 + 0.05) = 0.6.
        assert!((p.ratio(-0.06, -0.02) - 0.6).abs() < 1e-15);
        // Not clipped to [0, 1]: T = 0.5 - 10 (0.1 + 0.05) = -1.0.
        assert!((p.ratio(0.1, 0.3) + 1.0).abs() < 1e-15);
        assert!((p.ratio(-0.2, -0.05) - 2.0).abs() < 1e-14);
        let (a, b) = p.magnitudes(0.4);
        assert!((a - 4.0).abs() < 1e-15 && (b - 6.0).abs() < 1e-15);
        let (a, b) = p.magnitudes(-1.0);
        assert!((a + 10.0).abs() < 1e-15 && (b - 20.0).abs() < 1e-15);
    }

    /// theta_hat above the target lowers T, which loads the +z tip and turns the board about
    /// +x, raising the -z nose (theta_hat decreases): negative feedback.
    #[test]
    fn loads_correct_the_angle() {
        let p = FootForceParams::paper();
        let t = p.ratio(0.0, -0.07);
        assert!(t < 0.5);
        let l = p
            .loads::<D3>(t, DVec3::new(0.0, -1.0, 0.0), DMat3::IDENTITY)
            .unwrap();
        assert!(l.torque.x > 0.0);
        assert!((l.f1 + l.f2 - DVec3::new(0.0, -10.0, 0.0)).length() < 1e-14);
        // Hand value: torque_x = -z1 F1y - z2 F2y (y-forces only) = 0.4 (T - (1 - T)) W.
        assert!((l.torque.x - 0.4 * (2.0 * t - 1.0) * -10.0).abs() < 1e-14);
        let l2 = p
            .loads::<D2>(t, DVec2::new(-1.0, 0.0), DMat2::IDENTITY)
            .unwrap();
        assert!((l2.torque - l.torque.x).abs() < 1e-15);
        assert!((l2.f1 - DVec2::new(l.f1.y, l.f1.z)).length() < 1e-15);
        // With a z-part (gravity on the slope) the face at y = -0.03 adds a lever arm.
        let g = DVec3::new(0.0, -9.66096405704976, -1.7034886229125867);
        let l = p.loads::<D3>(0.5, g, DMat3::IDENTITY).unwrap();
        let expect = DVec3::new(0.0, -0.03, -0.4).cross(g.normalize() * 5.0)
            + DVec3::new(0.0, -0.03, 0.4).cross(g.normalize() * 5.0);
        assert!((l.torque - expect).length() < 1e-14);
        let l2 = p
            .loads::<D2>(0.5, DVec2::new(g.y, g.z), DMat2::IDENTITY)
            .unwrap();
        assert!((l2.torque - expect.x).abs() < 1e-14);
    }

    #[test]
    fn bad_parameters() {
        let c = DVec3::ZERO;
        let e = FootForceParams::new(-1.0, 10.0, -0.05, c, c)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "control: surfer weight W must be finite and >= 0, got -1"
        );
        assert!(FootForceParams::new(10.0, f64::NAN, -0.05, c, c)
            .unwrap_err()
            .to_string()
            .contains("sigma"));
        assert!(FootForceParams::new(10.0, 1.0, f64::NAN, c, c)
            .unwrap_err()
            .to_string()
            .contains("theta_max"));
        let e = FootForceParams::new(10.0, 1.0, 0.0, DVec3::NAN, c)
            .unwrap_err()
            .to_string();
        assert!(e.contains("r_c1"), "{e}");
        let p = FootForceParams::paper();
        assert!(p
            .loads::<D3>(0.5, DVec3::ZERO, DMat3::IDENTITY)
            .unwrap_err()
            .to_string()
            .contains("direction"));
        assert!(p
            .loads::<D3>(f64::NAN, DVec3::Y, DMat3::IDENTITY)
            .unwrap_err()
            .to_string()
            .contains("ratio T"));
        assert!(p.loads::<D2>(0.5, DVec2::NAN, DMat2::IDENTITY).is_err());
    }
}
