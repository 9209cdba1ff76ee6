//! [`RigidBody`]: the rigid body of either dimension, stepped once per SPH step. Translation
//! (3.13)-(3.16), (3.23), the checks, the accessors and the point kinematics (3.25)-(3.26) are
//! written here once; the rotation step is the dimension's [`Rotation`].

use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, positive, RigidError};
use super::rotation::{
    check_rotation, Angular, AngularState, BodyDim, MassProperties, Matrix, Rotation,
};
use super::step::{StepInfo, StepParams};
use crate::dim::{Vector, D2, D3};

/// An angular quantity of dimension `D` (f64 in 2D, `DVec3` in 3D).
pub type AngVector<D> = <<D as BodyDim>::Rotation as Rotation>::AngVector;
/// The body in the y-z slice (mass and J per unit width), rotating about +x.
pub type RigidBody2 = RigidBody<D2>;
pub type RigidBody3 = RigidBody<D3>;

/// A rigid body.
///
/// Time levels: after a step to time t, `position`, `velocity` (U) and omega are at t, while
/// `velocity_half` = U(t - dt/2) and omega_hat(t - dt/2) are the leapfrog half-step values the
/// next step starts from.
///
/// R is re-orthonormalised after each Cayley update (`reorthonormalize` gives the measurement
/// that made it necessary); tests `rotation_stays_orthonormal_over_a_million_steps` (3D, 2D).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct RigidBody<D: BodyDim> {
    mass: f64,
    inertia: AngVector<D>,
    position: D::V,
    velocity: D::V,
    velocity_half: D::V,
    angular: AngularState<D::Rotation>,
    long_axis_body: D::V,
    started: bool,
    last_iterations: u32,
}

impl<D: BodyDim> RigidBody<D> {
    /// A body of `props` with linear velocity `velocity` and space-frame angular velocity
    /// `omega` at t = 0.
    pub fn new(
        props: MassProperties<D::Rotation>,
        velocity: D::V,
        omega: AngVector<D>,
    ) -> Result<Self, RigidError> {
        let MassProperties {
            mass,
            inertia,
            centre: position,
            rotation,
            long_axis,
        } = props;
        positive("mass", mass)?;
        for j in inertia.to_vec() {
            positive("principal moment of inertia", j)?;
        }
        finite("position", position, position.is_finite())?;
        finite("velocity", velocity, velocity.is_finite())?;
        finite("angular velocity", omega, omega.is_finite())?;
        if !long_axis.is_finite() || long_axis.length() < 1e-12 {
            return Err(invalid("long axis", "finite and non-zero", long_axis));
        }
        check_rotation(rotation)?;
        Ok(Self {
            mass,
            inertia,
            position,
            velocity,
            velocity_half: velocity,
            angular: AngularState {
                rotation,
                omega_hat_half: rotation.to_body(omega),
                omega,
            },
            long_axis_body: long_axis * (1.0 / long_axis.length()),
            started: false,
            last_iterations: 0,
        })
    }

    /// A body at rest built from lattice points (spacing `h`, density `rho_b`): X(0) is their
    /// centre of mass, R(0) their principal frame. Also returns the body-frame offset of each
    /// point, in input order.
    pub fn from_lattice(
        points: &[D::V],
        h: f64,
        rho_b: f64,
    ) -> Result<(Self, Vec<D::V>), RigidError> {
        let (props, r_hat) = D::Rotation::lattice(points, h, rho_b)?;
        Ok((Self::new(props, D::V::ZERO, Default::default())?, r_hat))
    }

    /// Advances the body from t to t + dt.
    ///
    /// `force` is the total force on the body at t (fluid (3.22), feet (2.11)-(2.12) and gravity,
    /// summed by the caller) and `torque` the total torque about X(t) (3.24). The 3D rotation
    /// iterates (3.18) as `params` says; a non-converged step is reported in [`StepInfo`] and
    /// the last iterate is used.
    ///
    /// First step: the half-step start is U(-dt/2) = U(0) - A(0) dt/2 (3.16), and the same for
    /// the angular velocity (see the dimension's [`Rotation::advance`]).
    ///
    /// Errors (state untouched) if force or torque is not finite.
    pub fn step(
        &mut self,
        force: D::V,
        torque: AngVector<D>,
        params: &StepParams,
    ) -> Result<StepInfo, RigidError> {
        finite("force", force, force.is_finite())?;
        finite("torque", torque, torque.is_finite())?;
        let dt = params.dt();
        let a = force / self.mass; // (3.23)
        let start = !self.started;
        if start {
            self.velocity_half = self.velocity - a * (0.5 * dt); // (3.16)
        }
        let u_plus = self.velocity_half + a * dt; // (3.13)
        self.position += u_plus * dt; // (3.14)
        self.velocity = u_plus + a * (0.5 * dt); // (3.15)
        self.velocity_half = u_plus;

        let info = D::Rotation::advance(&mut self.angular, self.inertia, torque, params, start);
        self.started = true;
        self.last_iterations = info.iterations;
        Ok(info)
    }

    /// Adds `dv` to the linear velocity and `pitch_rate` (about x) to the angular velocity, at
    /// both time levels the next step reads (a start perturbation).
    pub fn kick(&mut self, dv: D::V, pitch_rate: f64) -> Result<(), RigidError> {
        finite("velocity kick", dv, dv.is_finite())?;
        finite("pitch-rate kick", pitch_rate, pitch_rate.is_finite())?;
        self.velocity += dv;
        self.velocity_half += dv;
        let w = AngVector::<D>::about_x(pitch_rate);
        let a = &mut self.angular;
        a.omega = a.omega + w;
        a.omega_hat_half = a.omega_hat_half + a.rotation.to_body(w);
        Ok(())
    }

    /// Moves the body rigidly by `dpos` and turns it about the world x axis through its
    /// centre of mass by `angle_x` (rad), keeping its velocity and space-frame angular
    /// velocity (a start perturbation of the pose).
    pub fn displace(&mut self, dpos: D::V, angle_x: f64) -> Result<(), RigidError> {
        finite("position offset", dpos, dpos.is_finite())?;
        finite("angle offset", angle_x, angle_x.is_finite())?;
        let a = &mut self.angular;
        let omega_half = a.rotation.to_space(a.omega_hat_half);
        a.rotation = D::Rotation::about_x(angle_x) * a.rotation;
        a.omega_hat_half = a.rotation.to_body(omega_half);
        self.position += dpos;
        Ok(())
    }

    /// R r_hat: a body point's offset from the centre of mass in world axes.
    pub fn offset(&self, r_hat: D::V) -> D::V {
        self.angular.rotation.rotate(r_hat)
    }

    /// (3.25): world position X + R r_hat of a body point with body-frame offset `r_hat`.
    pub fn point_position(&self, r_hat: D::V) -> D::V {
        self.position + self.offset(r_hat)
    }

    /// (3.26): U(t+dt/2) + dt/2 A + omega x (r - X), i.e. the full-step U plus omega x R r_hat.
    pub fn point_velocity(&self, r_hat: D::V) -> D::V {
        self.velocity + self.angular.omega.spin(self.offset(r_hat))
    }

    /// The torque about X of `force` acting at the body point `r_hat`: (R r_hat) x force, a
    /// term of (3.24).
    pub fn torque_of(&self, r_hat: D::V, force: D::V) -> AngVector<D> {
        AngVector::<D>::cross(self.offset(r_hat), force)
    }

    /// Body-frame coordinates R^T (p - X) of a world point.
    pub fn world_to_body(&self, p: D::V) -> D::V {
        self.angular.rotation.transpose().rotate(p - self.position)
    }

    /// The observed inclination angle theta_hat (2.13), in (-pi, pi].
    ///
    /// d = R long_axis_body is the board's long axis (the principal axis closest to world z at
    /// t = 0, oriented then toward +z) and theta_hat = atan2(d_y, d_z): the angle of d in the
    /// y-z plane, negative when the -z end is higher than the +z end.
    ///
    /// The nose is the -z (upstream) end, not the +z end, because the paper's text fixes it:
    /// in (2.13) theta_hat above the target gives T < 0.5, i.e. less weight at r_c1 (z = -0.4)
    /// and more at r_c2 (z = +0.4); that lowers the +z end, which corrects "nose too low" only
    /// if the nose is the -z end (with a +z nose the foot law would be positive feedback). It
    /// also fits (2.8) with mu > 0 (nose up, theta < 0, accelerates the board downstream: the
    /// raised leading edge meets the +z flow) and a surfer facing down the slope (gravity's
    /// slope part points -z).
    pub fn inclination_angle(&self) -> f64 {
        let d = self.offset(self.long_axis_body);
        d.comp(D::UP).atan2(d.comp(D::FLOW))
    }

    /// The angular velocity about x, the pitch rate of the board.
    pub fn pitch_rate(&self) -> f64 {
        self.angular.omega.x()
    }

    /// The body's mass properties at its present pose.
    pub fn mass_properties(&self) -> MassProperties<D::Rotation> {
        MassProperties {
            mass: self.mass,
            inertia: self.inertia,
            centre: self.position,
            rotation: self.angular.rotation,
            long_axis: self.long_axis_body,
        }
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Principal moments (J_1, J_2, J_3); J about x in 2D.
    pub fn inertia(&self) -> AngVector<D> {
        self.inertia
    }
    /// X(t).
    pub fn position(&self) -> D::V {
        self.position
    }
    /// U(t).
    pub fn velocity(&self) -> D::V {
        self.velocity
    }
    /// U(t - dt/2) (equal to U(0) before the first step).
    pub fn velocity_half(&self) -> D::V {
        self.velocity_half
    }
    /// R(t), principal frame to world.
    pub fn rotation(&self) -> D::Rotation {
        self.angular.rotation
    }
    /// omega(t), space frame.
    pub fn omega(&self) -> AngVector<D> {
        self.angular.omega
    }
    /// omega_hat(t) = R^T omega, body frame.
    pub fn omega_hat(&self) -> AngVector<D> {
        self.angular.rotation.to_body(self.angular.omega)
    }
    /// omega_hat(t - dt/2).
    pub fn omega_hat_half(&self) -> AngVector<D> {
        self.angular.omega_hat_half
    }
    /// The body-frame long axis used by [`Self::inclination_angle`].
    pub fn long_axis_body(&self) -> D::V {
        self.long_axis_body
    }
    /// Whether the half-step start has been done (after the first step).
    pub fn started(&self) -> bool {
        self.started
    }
    /// Iterations of (3.18) in the last step.
    pub fn last_iterations(&self) -> u32 {
        self.last_iterations
    }
}
