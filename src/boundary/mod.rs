//! Boundaries of the paper's Section 4: periodic axes, the Dirichlet inflow ghost buffer and the
//! free boundary (outflow ghosts). Fixed walls need no code: they are points that never move;
//! `adami_walls` (not the paper) sets their density from the fluid.

pub mod adami_walls;
mod free_boundary;
mod inflow;
mod periodic;

pub use free_boundary::{Bounds, FreeBoundary};
pub use inflow::Inflow;
pub use periodic::Periodic;

use serde::{Deserialize, Serialize};

/// Point-count bookkeeping: no point appears, disappears or changes kind silently.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoundaryCounters {
    /// Inflow ghosts that crossed into the domain and became fluid.
    pub inflow_to_fluid: u64,
    /// Ghosts created to refill the inflow buffer.
    pub inflow_refilled: u64,
    /// Fluid points that left through a free boundary and became ghosts.
    pub fluid_to_ghost: u64,
    /// Outflow ghosts that re-entered the domain and became fluid again.
    pub ghost_to_fluid: u64,
    /// Outflow ghosts removed once farther than h outside the domain.
    pub removed: u64,
}
