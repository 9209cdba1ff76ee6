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

pub use body::{AngVector, RigidBody};
pub use error::RigidError;
pub use rotation::{Angular, BodyDim, Matrix};
pub use step::{StepInfo, StepParams};
