//! [`Body`]: the rigid body of either dimension behind one interface, so that the coupling and
//! the stepper are written once for 2D and 3D.

use super::{lattice_inertia2, lattice_inertia3, RigidBody2, RigidBody3, RigidError, StepInfo};
use crate::control::{ControlError, FootForceParams};
use crate::dim::Vector;
use glam::{DVec2, DVec3};
use serde::{de::DeserializeOwned, Serialize};
use std::fmt::Debug;
use std::ops::Add;

/// Foot forces F_c1, F_c2 and their torque about X.
pub type FootLoads<B> = (<B as Body>::V, <B as Body>::V, <B as Body>::Torque);

pub trait Body: Clone + Debug + Send + Sync + Serialize + DeserializeOwned + 'static {
    type V: Vector;
    /// A torque: the x-component (f64) in the 2D y-z slice, a vector in 3D.
    type Torque: Copy
        + Debug
        + Default
        + PartialEq
        + Add<Output = Self::Torque>
        + Serialize
        + DeserializeOwned;

    /// A body at rest built from lattice points (spacing `h`, density `rho_b`), with the
    /// body-frame offset of each point in input order.
    fn from_lattice(
        points: &[Self::V],
        h: f64,
        rho_b: f64,
    ) -> Result<(Self, Vec<Self::V>), RigidError>;
    fn step(
        &mut self,
        force: Self::V,
        torque: Self::Torque,
        dt: f64,
        tol: f64,
        max_iter: u32,
    ) -> Result<StepInfo, RigidError>;
    /// R r_hat: a body point's offset from the centre of mass in world axes.
    fn offset(&self, r_hat: Self::V) -> Self::V;
    /// (3.25)
    fn point_position(&self, r_hat: Self::V) -> Self::V;
    /// (3.26)
    fn point_velocity(&self, r_hat: Self::V) -> Self::V;
    /// arm x force.
    fn moment(arm: Self::V, force: Self::V) -> Self::Torque;
    /// Foot forces (2.11)-(2.12) along `direction` and their torque about X (3.24).
    fn foot_loads(
        &self,
        params: &FootForceParams,
        t: f64,
        direction: Self::V,
    ) -> Result<FootLoads<Self>, ControlError>;
    fn position(&self) -> Self::V;
    fn velocity(&self) -> Self::V;
    fn mass(&self) -> f64;
    /// theta_hat of (2.13): negative when the nose (the -z end) is up.
    fn inclination_angle(&self) -> f64;
    /// The angular velocity about x, the pitch rate of the board.
    fn pitch_rate(&self) -> f64;
    fn torque_components(t: Self::Torque) -> Vec<f64>;
    fn last_iterations(&self) -> u32;
}

impl Body for RigidBody3 {
    type V = DVec3;
    type Torque = DVec3;

    fn from_lattice(
        points: &[DVec3],
        h: f64,
        rho_b: f64,
    ) -> Result<(Self, Vec<DVec3>), RigidError> {
        let li = lattice_inertia3(points, h, rho_b)?;
        Ok((RigidBody3::from_inertia(&li)?, li.r_hat))
    }
    fn step(
        &mut self,
        force: DVec3,
        torque: DVec3,
        dt: f64,
        tol: f64,
        max_iter: u32,
    ) -> Result<StepInfo, RigidError> {
        RigidBody3::step(self, force, torque, dt, tol, max_iter)
    }
    fn offset(&self, r_hat: DVec3) -> DVec3 {
        self.rotation() * r_hat
    }
    fn point_position(&self, r_hat: DVec3) -> DVec3 {
        RigidBody3::point_position(self, r_hat)
    }
    fn point_velocity(&self, r_hat: DVec3) -> DVec3 {
        RigidBody3::point_velocity(self, r_hat)
    }
    fn moment(arm: DVec3, force: DVec3) -> DVec3 {
        arm.cross(force)
    }
    fn foot_loads(
        &self,
        params: &FootForceParams,
        t: f64,
        direction: DVec3,
    ) -> Result<FootLoads<Self>, ControlError> {
        let l = params.loads3(t, direction, self.rotation())?;
        Ok((l.f1, l.f2, l.torque))
    }
    fn position(&self) -> DVec3 {
        RigidBody3::position(self)
    }
    fn velocity(&self) -> DVec3 {
        RigidBody3::velocity(self)
    }
    fn mass(&self) -> f64 {
        RigidBody3::mass(self)
    }
    fn inclination_angle(&self) -> f64 {
        RigidBody3::inclination_angle(self)
    }
    fn pitch_rate(&self) -> f64 {
        self.omega().x
    }
    fn torque_components(t: DVec3) -> Vec<f64> {
        vec![t.x, t.y, t.z]
    }
    fn last_iterations(&self) -> u32 {
        RigidBody3::last_iterations(self)
    }
}

impl Body for RigidBody2 {
    type V = DVec2;
    type Torque = f64;

    fn from_lattice(
        points: &[DVec2],
        h: f64,
        rho_b: f64,
    ) -> Result<(Self, Vec<DVec2>), RigidError> {
        let li = lattice_inertia2(points, h, rho_b)?;
        Ok((RigidBody2::from_inertia(&li)?, li.r_hat))
    }
    fn step(
        &mut self,
        force: DVec2,
        torque: f64,
        dt: f64,
        tol: f64,
        max_iter: u32,
    ) -> Result<StepInfo, RigidError> {
        RigidBody2::step(self, force, torque, dt, tol, max_iter)
    }
    fn offset(&self, r_hat: DVec2) -> DVec2 {
        self.rotation() * r_hat
    }
    fn point_position(&self, r_hat: DVec2) -> DVec2 {
        RigidBody2::point_position(self, r_hat)
    }
    fn point_velocity(&self, r_hat: DVec2) -> DVec2 {
        RigidBody2::point_velocity(self, r_hat)
    }
    fn moment(arm: DVec2, force: DVec2) -> f64 {
        arm.perp_dot(force)
    }
    fn foot_loads(
        &self,
        params: &FootForceParams,
        t: f64,
        direction: DVec2,
    ) -> Result<FootLoads<Self>, ControlError> {
        let l = params.loads2(t, direction, self.rotation())?;
        Ok((l.f1, l.f2, l.torque))
    }
    fn position(&self) -> DVec2 {
        RigidBody2::position(self)
    }
    fn velocity(&self) -> DVec2 {
        RigidBody2::velocity(self)
    }
    fn mass(&self) -> f64 {
        RigidBody2::mass(self)
    }
    fn inclination_angle(&self) -> f64 {
        RigidBody2::inclination_angle(self)
    }
    fn pitch_rate(&self) -> f64 {
        self.omega()
    }
    fn torque_components(t: f64) -> Vec<f64> {
        vec![t]
    }
    fn last_iterations(&self) -> u32 {
        RigidBody2::last_iterations(self)
    }
}
