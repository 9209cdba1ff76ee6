//! Fluid-body coupling: the board's points in the SPH set, the forces (3.22)-(3.24) and the
//! surfer's feet.

mod board;

pub use board::{Board, BoardRecord};
