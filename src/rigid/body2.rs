//! The 2D rigid body in the y-z plane, rotating about +x: the 2D reduction of
//! [`super::RigidBody3`]. A vector is (y, z) as components (0, 1); the scalar cross product
//! a.x*b.y - a.y*b.x is the x-component of the 3D cross product.

use glam::{DMat2, DVec2};
use serde::{Deserialize, Serialize};

use super::body3::StepInfo;
use super::error::{check_rotation, finite, invalid, positive, RigidError};
use super::inertia::LatticeInertia2;

/// A rigid body in the y-z slice (mass and J per unit width), stepped once per SPH step.
///
/// Same time levels as the 3D body: `position`, `velocity`, `omega` at t; `velocity_half`,
/// `omega_half` at t - dt/2. R is re-orthonormalised each step as in 3D (test
/// `rotation_stays_orthonormal_over_a_million_steps_2d`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidBody2 {
    mass: f64,
    inertia: f64,
    position: DVec2,
    velocity: DVec2,
    velocity_half: DVec2,
    rotation: DMat2,
    omega_half: f64,
    omega: f64,
    long_axis_body: DVec2,
    started: bool,
    last_iterations: u32,
}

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

fn check_vec(name: &'static str, v: DVec2) -> Result<DVec2, RigidError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(name, "finite", v))
    }
}

impl RigidBody2 {
    /// A body with mass `mass` and moment `inertia` (per unit width), centre of mass
    /// `position`, rotation `rotation` (body to world, det +1, orthonormal to 1e-9), velocity
    /// `velocity` and angular velocity `omega` about +x at t = 0. `long_axis_body` is the
    /// body-frame long axis for [`Self::inclination_angle`] (normalised here).
    pub fn new(
        mass: f64,
        inertia: f64,
        position: DVec2,
        rotation: DMat2,
        velocity: DVec2,
        omega: f64,
        long_axis_body: DVec2,
    ) -> Result<Self, RigidError> {
        positive("mass", mass)?;
        positive("moment of inertia", inertia)?;
        check_vec("position", position)?;
        check_vec("velocity", velocity)?;
        finite("angular velocity", omega)?;
        if !long_axis_body.is_finite() || long_axis_body.length() < 1e-12 {
            return Err(invalid("long axis", "finite and non-zero", long_axis_body));
        }
        if !rotation.is_finite() {
            return Err(invalid("rotation", "finite", rotation));
        }
        let err = (rotation.transpose() * rotation - DMat2::IDENTITY)
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, e| m.max(*e));
        check_rotation(err, rotation.determinant())?;
        Ok(Self {
            mass,
            inertia,
            position,
            velocity,
            velocity_half: velocity,
            rotation,
            omega_half: omega,
            omega,
            long_axis_body: long_axis_body.normalize(),
            started: false,
            last_iterations: 0,
        })
    }

    /// A body at rest with R(0) = I and the lattice's in-plane long axis.
    pub fn from_inertia(li: &LatticeInertia2) -> Result<Self, RigidError> {
        Self::new(
            li.mass,
            li.j,
            li.com,
            DMat2::IDENTITY,
            DVec2::ZERO,
            0.0,
            li.long_axis,
        )
    }

    /// Advances the body from t to t + dt. `force` is the total force at t, `torque` the total
    /// x-torque about X(t) (3.24). `tol` and `max_iter` are validated but unused: without a
    /// gyroscopic term the angular leapfrog is explicit, omega(t+dt/2) = omega(t-dt/2) + dt K/J
    /// ((3.18) in 2D), and the step reports 0 iterations, converged.
    ///
    /// First step: U(-dt/2) = U(0) - A dt/2 (3.16) and omega(-dt/2) = omega(0) - dt/2 K/J.
    /// Full step: omega(t+dt) = omega(t+dt/2) + dt/2 K(t)/J, as (3.15).
    pub fn step(
        &mut self,
        force: DVec2,
        torque: f64,
        dt: f64,
        tol: f64,
        max_iter: u32,
    ) -> Result<StepInfo, RigidError> {
        positive("time step dt", dt)?;
        positive("iteration tolerance", tol)?;
        if max_iter == 0 {
            return Err(invalid("max_iter", ">= 1", 0));
        }
        check_vec("force", force)?;
        finite("torque", torque)?;

        let a = force / self.mass; // (3.23)
        let alpha = torque / self.inertia; // (3.17) without the gyroscopic term
        if !self.started {
            self.velocity_half = self.velocity - a * (0.5 * dt); // (3.16)
            self.omega_half = self.omega - alpha * (0.5 * dt); // (3.16)
            self.started = true;
        }
        let u_plus = self.velocity_half + a * dt; // (3.13)
        self.position += u_plus * dt; // (3.14)
        self.velocity = u_plus + a * (0.5 * dt); // (3.15)
        self.velocity_half = u_plus;

        let w = self.omega_half + alpha * dt; // (3.18)
        self.omega_half = w;
        // (3.19), then the Newton-Schulz step of the 3D body: without it a steady spin drifts
        // linearly (measured max|R^T R - I| = 1.2e-10 after 10^6 steps at 2 rad/s).
        let r = cayley2(w, dt) * self.rotation;
        self.rotation = r * ((DMat2::IDENTITY * 3.0 - r.transpose() * r) * 0.5);
        self.omega = w + alpha * (0.5 * dt);
        self.last_iterations = 0;
        Ok(StepInfo {
            iterations: 0,
            converged: true,
            last_change: 0.0,
        })
    }

    /// (3.25): X + R r_hat.
    pub fn point_position(&self, r_hat: DVec2) -> DVec2 {
        self.position + self.rotation * r_hat
    }

    /// (3.26): U + omega x (R r_hat); omega e_x x (0, y, z) = (0, -omega z, omega y).
    pub fn point_velocity(&self, r_hat: DVec2) -> DVec2 {
        self.velocity + (self.rotation * r_hat).perp() * self.omega
    }

    /// R^T (p - X).
    pub fn world_to_body(&self, p: DVec2) -> DVec2 {
        self.rotation.transpose() * (p - self.position)
    }

    /// M |U|^2 / 2 + J omega^2 / 2 (per unit width).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.dot(self.velocity)
            + 0.5 * self.inertia * self.omega * self.omega
    }

    /// H = J omega (x-component, per unit width).
    pub fn angular_momentum(&self) -> f64 {
        self.inertia * self.omega
    }

    /// The observed inclination angle theta_hat = atan2(d_y, d_z), d = R long_axis_body (the
    /// long axis oriented toward +z at t = 0): negative when the -z end (the nose) is higher.
    /// Same definition as [`super::RigidBody3::inclination_angle`], which explains the nose.
    pub fn inclination_angle(&self) -> f64 {
        let d = self.rotation * self.long_axis_body;
        d.x.atan2(d.y)
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    pub fn position(&self) -> DVec2 {
        self.position
    }
    pub fn velocity(&self) -> DVec2 {
        self.velocity
    }
    pub fn velocity_half(&self) -> DVec2 {
        self.velocity_half
    }
    pub fn rotation(&self) -> DMat2 {
        self.rotation
    }
    pub fn omega(&self) -> f64 {
        self.omega
    }
    pub fn omega_half(&self) -> f64 {
        self.omega_half
    }
    pub fn long_axis_body(&self) -> DVec2 {
        self.long_axis_body
    }
    pub fn started(&self) -> bool {
        self.started
    }
    pub fn last_iterations(&self) -> u32 {
        self.last_iterations
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::inertia::lattice_inertia2;

    const DT: f64 = 5e-4;

    fn board2() -> RigidBody2 {
        let h = 0.02;
        let mut pts = Vec::new();
        for j in 0..3 {
            for k in 0..40 {
                pts.push(DVec2::new(
                    (j as f64 - 1.0) * h - 0.04,
                    (k as f64 - 19.5) * h - 0.27,
                ));
            }
        }
        RigidBody2::from_inertia(&lattice_inertia2(&pts, h, 100.0).unwrap()).unwrap()
    }

    fn with(b: &RigidBody2, u: DVec2, w: f64) -> RigidBody2 {
        RigidBody2::new(
            b.mass(),
            b.inertia(),
            b.position(),
            b.rotation(),
            u,
            w,
            b.long_axis_body(),
        )
        .unwrap()
    }

    #[test]
    fn cayley2_is_the_3d_cayley_restricted_to_yz() {
        let (w, dt) = (2.3, 0.07);
        let c3 = crate::rigid::body3::cayley(glam::DVec3::new(w, 0.0, 0.0), dt);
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
            b.step(DVec2::ZERO, 0.0, DT, 1e-14, 50).unwrap();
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
            b.step(DVec2::ZERO, 0.0, DT, 1e-14, 50).unwrap();
        }
        let r = b.rotation();
        let e = (r.transpose() * r - DMat2::IDENTITY).abs().to_cols_array();
        let e = e.iter().fold(0.0_f64, |m, x| m.max(*x));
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
            b.step(f, alpha * b.inertia(), DT, 1e-14, 50).unwrap();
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
        let b = RigidBody2::new(
            b.mass(),
            b.inertia(),
            b.position(),
            r,
            DVec2::ZERO,
            0.5,
            DVec2::Y,
        )
        .unwrap();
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
        let n = |m, j| {
            RigidBody2::new(
                m,
                j,
                DVec2::ZERO,
                DMat2::IDENTITY,
                DVec2::ZERO,
                0.0,
                DVec2::Y,
            )
        };
        assert_eq!(
            n(0.0, 1.0).unwrap_err().to_string(),
            "rigid body: mass must be finite and > 0, got 0"
        );
        assert!(n(1.0, f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("moment of inertia"));
        let e = RigidBody2::new(
            1.0,
            1.0,
            DVec2::ZERO,
            DMat2::IDENTITY,
            DVec2::ZERO,
            f64::NAN,
            DVec2::Y,
        );
        assert!(e.unwrap_err().to_string().contains("angular velocity"));
        let e = RigidBody2::new(
            1.0,
            1.0,
            DVec2::ZERO,
            DMat2::IDENTITY * 3.0,
            DVec2::ZERO,
            0.0,
            DVec2::Y,
        );
        assert!(e.unwrap_err().to_string().contains("rotation"));
        let mut b = ok.clone();
        assert!(b
            .step(DVec2::NAN, 0.0, DT, 1e-14, 50)
            .unwrap_err()
            .to_string()
            .contains("force"));
        assert!(b
            .step(DVec2::ZERO, f64::NAN, DT, 1e-14, 50)
            .unwrap_err()
            .to_string()
            .contains("torque"));
        assert!(b
            .step(DVec2::ZERO, 0.0, -DT, 1e-14, 50)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        assert_eq!(b, ok);
    }
}
