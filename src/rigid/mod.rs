//! The surfboard as a rigid body (paper Sections 2.2, 3.3, 3.4): lattice inertia and the
//! leapfrog / Omelyan / Cayley integrators in 3D and in the 2D y-z slice.

mod body;
mod body2;
mod body3;
mod error;
mod inertia;

pub use body::{Body, FootLoads};
pub use body2::RigidBody2;
pub use body3::{RigidBody3, StepInfo};
pub use error::RigidError;
pub use inertia::{lattice_inertia2, lattice_inertia3, LatticeInertia2, LatticeInertia3};
