//! What the step computes into and keeps from step to step, so that a step allocates nothing
//! once the run has started: the grid, the lists, the accelerations and density rates and the
//! pair sums' windows.

use crate::dim::Dim;
use crate::fluid::continuity::DensitySums;
use crate::fluid::pair_sums::SumWindows;
use crate::neighbours::{CellGrid, NeighbourLists};
use crate::particles::PermuteScratch;

pub(super) struct Workspace<D: Dim> {
    pub(super) grid: CellGrid,
    pub(super) lists: NeighbourLists<D>,
    /// The grid's sort order (slot -> point).
    pub(super) order: Vec<u32>,
    pub(super) permute: PermuteScratch<D>,
    /// du/dt of (3.11) at the current time.
    pub(super) acc: Vec<D::V>,
    /// drho/dt of (3.9).
    pub(super) drho: Vec<f64>,
    /// The per-chunk partial sums of (3.11) and (3.9).
    pub(super) acc_windows: SumWindows<D::V>,
    pub(super) drho_windows: SumWindows<f64>,
    /// (3.9) and delta-SPH summed in one pass: the windows and the per-point sums.
    pub(super) drho_pair_windows: SumWindows<DensitySums>,
    pub(super) drho_pairs: Vec<DensitySums>,
    /// p_i / rho_i^2 of every point, (3.12) read by (3.11).
    pub(super) p_over_rho2: Vec<f64>,
    /// The free boundary's removal flags.
    pub(super) remove: Vec<bool>,
}

impl<D: Dim> Workspace<D> {
    /// Empty buffers.
    pub(super) fn new() -> Self {
        Self {
            grid: CellGrid::default(),
            lists: NeighbourLists::default(),
            order: Vec::new(),
            permute: PermuteScratch::default(),
            acc: Vec::new(),
            drho: Vec::new(),
            acc_windows: SumWindows::default(),
            drho_windows: SumWindows::default(),
            drho_pair_windows: SumWindows::default(),
            drho_pairs: Vec::new(),
            p_over_rho2: Vec::new(),
            remove: Vec::new(),
        }
    }
}
