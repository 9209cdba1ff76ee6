//! The rotation of the 2D body in the y-z plane, about +x: the 2D reduction of the 3D step. A
//! vector is (y, z) as components (0, 1); the scalar cross product a.x*b.y - a.y*b.x is the
//! x-component of the 3D cross product.

use glam::{DMat2, DVec2};

use super::body::RigidBody2;
use super::error::RigidError;
use super::inertia::lattice_inertia2;
use super::rotation::{reorthonormalize, AngularState, BodyDim, LatticeBody, Rotation};
use super::step::{StepInfo, StepParams};
use crate::dim::D2;

/// The 2D Cayley form of (3.19): with omega = (w, 0, 0), the y-z block of Theta is
/// [(1 - dt^2 w^2/4) I + dt W] / (1 + dt^2 w^2/4), W = [[0, -w], [w, 0]] (the w (x) w term has
/// no y-z part): a rotation by 2 atan(w dt/2).
pub(crate) fn cayley2(w: f64, dt: f64) -> DMat2 {
    let q = 0.5 * w * dt;
    let d = 1.0 + q * q;
    let c = (1.0 - q * q) / d;
    let s = 2.0 * q / d;
    DMat2::from_cols(DVec2::new(c, s), DVec2::new(-s, c))
}

impl BodyDim for D2 {
    type Rotation = DMat2;
}

impl Rotation for DMat2 {
    type AngVector = f64;

    fn lattice(points: &[DVec2], h: f64, rho_b: f64) -> Result<LatticeBody<DMat2>, RigidError> {
        lattice_inertia2(points, h, rho_b).map(|li| (li.mass_properties(), li.r_hat))
    }

    /// Rotations about the fixed x axis: both frames have the same omega.
    fn to_body(&self, omega: f64) -> f64 {
        omega
    }

    fn to_space(&self, omega_hat: f64) -> f64 {
        omega_hat
    }

    /// In (y, z) components, as [`cayley2`]: a positive angle turns +z toward -y.
    fn about_x(angle: f64) -> DMat2 {
        DMat2::from_angle(angle)
    }

    /// Without a gyroscopic term the angular leapfrog is explicit, omega(t+dt/2) =
    /// omega(t-dt/2) + dt K/J ((3.18) in 2D), and the step reports 0 iterations, converged.
    ///
    /// First step: omega(-dt/2) = omega(0) - dt/2 K/J (3.16). Full step: omega(t+dt) =
    /// omega(t+dt/2) + dt/2 K(t)/J, as (3.15).
    fn advance(
        state: &mut AngularState<DMat2>,
        inertia: f64,
        torque: f64,
        params: &StepParams,
        start: bool,
    ) -> StepInfo {
        let dt = params.dt();
        let alpha = torque / inertia; // (3.17) without the gyroscopic term
        if start {
            state.omega_hat_half = state.omega - alpha * (0.5 * dt); // (3.16)
        }
        let w = state.omega_hat_half + alpha * dt; // (3.18)
        state.omega_hat_half = w;
        // (3.19), then the Newton-Schulz step, as in 3D: without it a steady spin drifts linearly.
        state.rotation = reorthonormalize(cayley2(w, dt) * state.rotation);
        state.omega = w + alpha * (0.5 * dt);
        StepInfo::EXPLICIT
    }
}

impl RigidBody2 {
    /// M |U|^2 / 2 + J omega^2 / 2 (per unit width).
    pub fn kinetic_energy(&self) -> f64 {
        let (u, w) = (self.velocity(), self.omega());
        0.5 * self.mass() * u.dot(u) + 0.5 * self.inertia() * w * w
    }

    /// H = J omega (x-component, per unit width).
    pub fn angular_momentum(&self) -> f64 {
        self.inertia() * self.omega()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::inertia::tests::slice_board;
    use crate::rigid::rotation::orthonormality_error;
    use crate::rigid::rotation::MassProperties;

    const DT: f64 = 5e-4;

    fn board2() -> RigidBody2 {
        RigidBody2::from_lattice(&slice_board(), 0.02, 100.0)
            .unwrap()
            .0
    }

    fn with(b: &RigidBody2, u: DVec2, w: f64) -> RigidBody2 {
        RigidBody2::new(b.mass_properties(), u, w).unwrap()
    }

    fn params() -> StepParams {
        StepParams::new(DT, 1e-14, 50).unwrap()
    }

    #[test]
    fn cayley2_is_the_3d_cayley_restricted_to_yz() {
        let (w, dt) = (2.3, 0.07);
        let c3 = crate::rigid::rotation3::cayley(glam::DVec3::new(w, 0.0, 0.0), dt);
        let c2 = cayley2(w, dt);
        assert!(
            (c3.col(1).y - c2.col(0).x).abs() < 1e-15 && (c3.col(1).z - c2.col(0).y).abs() < 1e-15
        );
        assert!(
            (c3.col(2).y - c2.col(1).x).abs() < 1e-15 && (c3.col(2).z - c2.col(1).y).abs() < 1e-15
        );
        let ang = c2.col(0).y.atan2(c2.col(0).x);
        assert!((ang - 2.0 * (0.5 * w * dt).atan()).abs() < 1e-15);
    }

    /// Test 6 (energy): torque- and force-free motion at 2 rad/s and 0.5 m/s, 10^5 steps.
    #[test]
    fn torque_free_energy_is_conserved_2d() {
        let mut b = with(&board2(), DVec2::new(0.3, 0.4), 2.0);
        let e0 = b.kinetic_energy();
        let h0 = b.angular_momentum();
        let mut de = 0.0_f64;
        for _ in 0..100_000 {
            b.step(DVec2::ZERO, 0.0, &params()).unwrap();
            de = de.max((b.kinetic_energy() - e0).abs() / e0);
        }
        eprintln!("2D energy drift {de:e}");
        assert!(de < 1e-6);
        assert!((b.angular_momentum() - h0).abs() / h0 < 1e-12);
    }

    /// Test 6 (R^T R): 10^6 steps at 2 rad/s.
    #[test]
    fn rotation_stays_orthonormal_over_a_million_steps_2d() {
        let mut b = with(&board2(), DVec2::ZERO, 2.0);
        for _ in 0..1_000_000 {
            b.step(DVec2::ZERO, 0.0, &params()).unwrap();
        }
        let e = orthonormality_error(b.rotation());
        eprintln!("2D max |R^T R - I| after 1e6 steps: {e:e}");
        assert!(e < 1e-10);
    }

    /// Test 6 (analytic): constant force and torque; error bound as in the 3D test,
    /// dt^2 (K/J)^3 t^4 / 48 for the angle, round-off for the centre of mass.
    #[test]
    fn constant_force_and_torque_follow_the_analytic_trajectory_2d() {
        let b0 = board2();
        let u0 = DVec2::new(-0.2, 0.3);
        let mut b = with(&b0, u0, 0.0);
        let f = DVec2::new(-1.0, 2.0);
        let alpha = 0.05;
        let n = 20_000;
        for _ in 0..n {
            b.step(f, alpha * b.inertia(), &params()).unwrap();
        }
        let t = n as f64 * DT;
        let x_err =
            (b.position() - (b0.position() + u0 * t + f * (t * t / (2.0 * b.mass())))).length();
        let r = b.rotation();
        let phi = r.col(0).y.atan2(r.col(0).x);
        let bound = DT * DT * alpha.powi(3) * t.powi(4) / 48.0;
        let ang_err = alpha * t * t / 2.0 - phi;
        eprintln!("2D analytic: |X err| {x_err:e}, angle err {ang_err:e} (bound {bound:e})");
        assert!(x_err < 1e-10);
        assert!(ang_err > 0.9 * bound && ang_err <= bound + 1e-12);
        assert!((b.omega() - alpha * t).abs() < 1e-12);
    }

    #[test]
    fn kinematics_and_inclination_2d() {
        let b = board2();
        assert!(b.inclination_angle().abs() < 1e-12);
        // Rotation about +x by +0.1: nose (-z end) up, theta_hat = -0.1.
        let r = DMat2::from_angle(0.1);
        let props = MassProperties {
            rotation: r,
            long_axis: DVec2::Y,
            ..b.mass_properties()
        };
        let b = RigidBody2::new(props, DVec2::ZERO, 0.5).unwrap();
        assert!((b.inclination_angle() + 0.1).abs() < 1e-14);
        let nose = DVec2::new(0.0, -0.4);
        assert!(b.point_position(nose).x > b.position().x);
        assert!((b.world_to_body(b.point_position(nose)) - nose).length() < 1e-15);
        // x-component of omega e_x x r.
        let rw = r * nose;
        let v = b.point_velocity(nose);
        assert!((v - DVec2::new(-0.5 * rw.y, 0.5 * rw.x)).length() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_rejected_2d() {
        let ok = board2();
        let unit = |mass, inertia, rotation| MassProperties {
            mass,
            inertia,
            centre: DVec2::ZERO,
            rotation,
            long_axis: DVec2::Y,
        };
        let n = |m, j| RigidBody2::new(unit(m, j, DMat2::IDENTITY), DVec2::ZERO, 0.0);
        assert_eq!(
            n(0.0, 1.0).unwrap_err().to_string(),
            "rigid body: mass must be finite and > 0, got 0"
        );
        assert!(n(1.0, f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("moment of inertia"));
        let e = RigidBody2::new(unit(1.0, 1.0, DMat2::IDENTITY), DVec2::ZERO, f64::NAN);
        assert!(e.unwrap_err().to_string().contains("angular velocity"));
        let e = RigidBody2::new(unit(1.0, 1.0, DMat2::IDENTITY * 3.0), DVec2::ZERO, 0.0);
        assert!(e.unwrap_err().to_string().contains("rotation"));
        let mut b = ok.clone();
        assert!(b
            .step(DVec2::NAN, 0.0, &params())
            .unwrap_err()
            .to_string()
            .contains("force"));
        assert!(b
            .step(DVec2::ZERO, f64::NAN, &params())
            .unwrap_err()
            .to_string()
            .contains("torque"));
        assert!(StepParams::new(-DT, 1e-14, 50)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        assert_eq!(b, ok);
    }

    #[test]
    fn a_pose_offset_moves_and_tilts_the_body_2d() {
        let mut b = with(&board2(), DVec2::new(0.1, 0.2), 0.4);
        let (x0, th0) = (b.position(), b.inclination_angle());
        b.displace(DVec2::new(0.0, -0.05), -0.2).unwrap();
        assert_eq!(b.position(), x0 + DVec2::new(0.0, -0.05));
        assert!((b.inclination_angle() - (th0 + 0.2)).abs() < 1e-12);
        assert_eq!((b.omega(), b.velocity()), (0.4, DVec2::new(0.1, 0.2)));
    }
}
