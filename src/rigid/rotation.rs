//! What differs between the 2D and the 3D rigid body: the rotation matrix R, the type of an
//! angular quantity and the angular half of the step ([`Rotation`], implemented for `DMat2` in
//! `rotation2.rs` and for `DMat3` in `rotation3.rs`). [`super::RigidBody`] writes the rest once.

use glam::{DMat2, DMat3, DVec2, DVec3};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::fmt::{Debug, Display};
use std::ops::{Add, Mul, Sub};

use super::error::{invalid, RigidError};
use super::step::{StepInfo, StepParams};
use crate::dim::{Dim, Vector};

/// What a field of a body's state must be: copied, printed in errors, compared, serialised.
pub trait State:
    Copy + Debug + Display + PartialEq + Send + Sync + Serialize + DeserializeOwned + 'static
{
}

impl<T> State for T where
    T: Copy + Debug + Display + PartialEq + Send + Sync + Serialize + DeserializeOwned + 'static
{
}

/// An angular quantity about the centre of mass (torque, angular velocity, angular momentum,
/// principal moments; rapier's `AngVector`): the x-component (f64) in the 2D y-z slice, whose
/// rotations are about x, and a vector in 3D. Its products with the vectors `V` of its
/// dimension make torques and point velocities.
pub trait Angular: State + Default + Add<Output = Self> {
    type V: Vector;
    fn is_finite(self) -> bool;
    /// The x-component: about the board's pitch axis.
    fn x(self) -> f64;
    /// The angular quantity `x` about the x (pitch) axis.
    fn about_x(x: f64) -> Self;
    fn to_vec(self) -> Vec<f64>;
    /// arm x force: the torque of `force` at world offset `arm`, as in (3.24).
    fn cross(arm: Self::V, force: Self::V) -> Self;
    /// self x arm: the velocity, for the angular velocity `self`, of a point at world offset
    /// `arm`, as in (3.26).
    fn spin(self, arm: Self::V) -> Self::V;
}

impl Angular for f64 {
    type V = DVec2;
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn x(self) -> f64 {
        self
    }
    fn about_x(x: f64) -> f64 {
        x
    }
    fn to_vec(self) -> Vec<f64> {
        vec![self]
    }
    /// The x-component a_y b_z - a_z b_y, with (y, z) stored as (x, y).
    fn cross(arm: DVec2, force: DVec2) -> f64 {
        arm.perp_dot(force)
    }
    /// omega e_x x (0, y, z) = (0, -omega z, omega y).
    fn spin(self, arm: DVec2) -> DVec2 {
        arm.perp() * self
    }
}

impl Angular for DVec3 {
    type V = DVec3;
    fn is_finite(self) -> bool {
        DVec3::is_finite(self)
    }
    fn x(self) -> f64 {
        self.x
    }
    fn about_x(x: f64) -> DVec3 {
        DVec3::new(x, 0.0, 0.0)
    }
    fn to_vec(self) -> Vec<f64> {
        vec![self.x, self.y, self.z]
    }
    fn cross(arm: DVec3, force: DVec3) -> DVec3 {
        arm.cross(force)
    }
    fn spin(self, arm: DVec3) -> DVec3 {
        self.cross(arm)
    }
}

/// The matrix operations the shared code needs from glam's `DMat2` / `DMat3`.
pub trait Matrix:
    State + Mul<Output = Self> + Mul<f64, Output = Self> + Sub<Output = Self>
{
    type V: Vector;
    const IDENTITY: Self;
    /// R v.
    fn rotate(&self, v: Self::V) -> Self::V;
    fn transpose(&self) -> Self;
    fn determinant(&self) -> f64;
    fn is_finite(&self) -> bool;
    fn max_abs_entry(&self) -> f64;
}

macro_rules! impl_matrix {
    ($m:ty, $v:ty) => {
        impl Matrix for $m {
            type V = $v;
            const IDENTITY: Self = <$m>::IDENTITY;
            fn rotate(&self, v: $v) -> $v {
                *self * v
            }
            fn transpose(&self) -> Self {
                <$m>::transpose(self)
            }
            fn determinant(&self) -> f64 {
                <$m>::determinant(self)
            }
            fn is_finite(&self) -> bool {
                <$m>::is_finite(self)
            }
            fn max_abs_entry(&self) -> f64 {
                self.abs()
                    .to_cols_array()
                    .iter()
                    .fold(0.0_f64, |m, e| m.max(*e))
            }
        }
    };
}
impl_matrix!(DMat2, DVec2);
impl_matrix!(DMat3, DVec3);

/// The angular state at the leapfrog's two time levels: R and omega at t, omega_hat at t - dt/2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct AngularState<R: Rotation> {
    /// R(t), body (principal) frame to world.
    pub(super) rotation: R,
    /// omega_hat(t - dt/2), body frame (in the 2D slice the same in either frame).
    pub(super) omega_hat_half: R::AngVector,
    /// omega(t), space frame.
    pub(super) omega: R::AngVector,
}

/// Mass, principal moments and principal frame of a body, where it is, and its long axis: all
/// that [`super::RigidBody::new`] takes besides the velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties<R: Rotation> {
    /// M (per unit width in 2D).
    pub mass: f64,
    /// Principal moments (J_1, J_2, J_3); J about x in 2D.
    pub inertia: R::AngVector,
    /// The centre of mass X.
    pub centre: R::V,
    /// R, principal frame to world (det +1, orthonormal to 1e-9).
    pub rotation: R,
    /// The body-frame long axis for [`super::RigidBody::inclination_angle`] (normalised by `new`).
    pub long_axis: R::V,
}

/// A body's mass properties from its lattice points and the body-frame offset of each point.
pub type LatticeBody<R> = (MassProperties<R>, Vec<<R as Matrix>::V>);

/// The rotation matrix of a dimension and the rotational maths that differ between 2D and 3D.
pub trait Rotation: Matrix {
    /// f64 in 2D, `DVec3` in 3D.
    type AngVector: Angular<V = Self::V>;

    /// The mass properties of a body given as lattice points (spacing `h`, density `rho_b`)
    /// and the body-frame offset of each point, in input order ((3.20)-(3.21)).
    fn lattice(points: &[Self::V], h: f64, rho_b: f64) -> Result<LatticeBody<Self>, RigidError>;
    /// R^T omega: a space-frame angular quantity in the body frame.
    fn to_body(&self, omega: Self::AngVector) -> Self::AngVector;
    /// R omega_hat: a body-frame angular quantity in the space frame.
    fn to_space(&self, omega_hat: Self::AngVector) -> Self::AngVector;
    /// The exact rotation by `angle` (rad) about the world x axis.
    fn about_x(angle: f64) -> Self;
    /// The angular half of a step from t to t + dt ((3.16)-(3.19)): `torque` is K(t) about X,
    /// `start` asks for the half-step start of the first step (3.16).
    fn advance(
        state: &mut AngularState<Self>,
        inertia: Self::AngVector,
        torque: Self::AngVector,
        params: &StepParams,
        start: bool,
    ) -> StepInfo;
}

/// A dimension that can carry a rigid body: its [`Rotation`] (`DMat2` for `D2` in
/// `rotation2.rs`, `DMat3` for `D3` in `rotation3.rs`). Kept here, not in [`Dim`], so that the
/// dimension knows nothing of the rigid body; code that holds a board bounds `D: BodyDim`.
pub trait BodyDim: Dim {
    /// The rotation matrix of a rigid body in this dimension, with the rotational maths that
    /// differ between 2D and 3D.
    type Rotation: Rotation<V = Self::V>;
}

/// One Newton-Schulz step toward the polar factor, R (3I - R^T R) / 2: it squares the
/// orthonormality error, so round-off cannot accumulate. Needed because at a steady rotation the
/// same Theta is applied every step and its rounding adds up linearly: measured without it,
/// max|R^T R - I| = 1.2e-10 after 10^6 steps of a 2 rad/s spin (2.1e-10 at 0.3 rad/s; the same
/// in 2D), while a tumble only random-walks to 7.6e-13. Uses only + and *, so it stays bitwise
/// reproducible.
pub(crate) fn reorthonormalize<R: Matrix>(r: R) -> R {
    r * ((R::IDENTITY * 3.0 - r.transpose() * r) * 0.5)
}

/// max |R^T R - I|.
pub(crate) fn orthonormality_error<R: Matrix>(r: R) -> f64 {
    (r.transpose() * r - R::IDENTITY).max_abs_entry()
}

/// Checks that `r` is a proper rotation (finite, orthonormal to 1e-9, det +1).
pub(crate) fn check_rotation<R: Matrix>(r: R) -> Result<R, RigidError> {
    if !r.is_finite() {
        return Err(invalid("rotation", "finite", r));
    }
    let (max_error, determinant) = (orthonormality_error(r), r.determinant());
    if !(max_error <= 1e-9 && determinant > 0.0) {
        return Err(invalid(
            "rotation",
            "orthonormal to 1e-9 with det +1",
            format!("max|R^T R - I| = {max_error:e}, det = {determinant}"),
        ));
    }
    Ok(r)
}
