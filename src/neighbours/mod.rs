//! Neighbour search: a uniform cell grid of cells no smaller than the kernel support, filled by
//! a counting sort, and per-point neighbour lists built from it.

mod cell_grid;
mod neighbour_lists;

pub use cell_grid::{CellGrid, GridAxis};
pub use neighbour_lists::{NeighbourChunk, NeighbourLists, MIN_CHUNKS_PER_TASK};
