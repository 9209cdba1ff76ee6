//! The surfboard as a rigid body (paper Sections 2.2, 3.3, 3.4): lattice inertia, one body over
//! both dimensions with the leapfrog for the centre of mass, and per dimension the rotation
//! step (the Omelyan / Cayley integrators in 3D, the explicit Cayley step in the 2D y-z slice).

mod body;
mod error;
mod inertia;
mod rotation;
mod rotation2;
mod rotation3;
mod step;

pub use body::{AngVector, MassProperties, RigidBody, RigidBody2, RigidBody3};
pub use error::RigidError;
pub use inertia::{lattice_inertia2, lattice_inertia3, LatticeInertia2, LatticeInertia3};
pub use rotation::{Angular, AngularState, LatticeBody, Matrix, Rotation, State};
pub use step::{StepInfo, StepParams};
