//! The paper's weakly compressible fluid equations, one file per equation, and the terms a
//! scene may add (not the paper's): artificial viscosity, density diffusion, shifting; the
//! pair sums that run the pair terms over the half lists ([`pair_sums`]).

pub mod artificial_viscosity;
pub mod continuity;
pub mod density_diffusion;
pub mod momentum;
pub mod pair_sums;
pub mod shifting;
pub mod tait;

pub use tait::Tait;
