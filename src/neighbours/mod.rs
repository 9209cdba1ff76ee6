//! Neighbour search: a uniform cell grid of cells no smaller than the kernel support, filled by
//! a counting sort, and per-point neighbour lists built from it.
//!
//! In dependency order: `cell_grid` (the grid, its sort; `stencils`: the cells a point scans),
//! `candidates` (the candidate test and the scans), `half_pairs` (the half lists),
//! `neighbour_lists` (both lists of a step); then the pair sums over them. How the loops run
//! (threads, chunk sizes) is [`crate::exec`].

mod candidates;
mod cell_grid;
mod half_pairs;
mod neighbour_lists;
mod stencils;

pub use cell_grid::{CellGrid, GridAxis};
pub(crate) use half_pairs::HalfChunk;
#[cfg(test)]
pub(crate) use neighbour_lists::with_widest_build;
#[cfg(test)]
pub(crate) use neighbour_lists::Pair;
pub use neighbour_lists::{MinimumImage, NeighbourLists};
