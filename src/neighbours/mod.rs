//! Neighbour search: a uniform cell grid of cells no smaller than the kernel support, filled by
//! a counting sort, and per-point neighbour lists built from it.
//!
//! Also the task granularity of the step's parallel loops ([`min_len`]), shared with the fluid
//! sums and the integrator, and the serial execution mode ([`serially`]) a batch of
//! simulations uses when it already has one simulation per thread.

mod candidates;
mod cell_grid;
mod half_pairs;
mod neighbour_lists;
mod pair_lanes;
mod pair_lanes_f32;
mod pair_sums;
mod split_choice;

pub(crate) use candidates::with_avx2;
pub use candidates::{has_avx2, has_avx512};
pub use cell_grid::{CellGrid, GridAxis};
pub use half_pairs::HALF_CHUNK;
#[cfg(test)]
pub(crate) use neighbour_lists::with_widest_build;
pub use neighbour_lists::{
    MinimumImage, NeighbourChunk, NeighbourLists, Pair, Pairs, INLINE_BELOW_CHUNKS,
};
#[cfg(target_arch = "x86_64")]
pub use pair_lanes::{
    add_scalar_lanes, add_vector_lanes, dot, gather, negated_difference, select, FourPairs,
    LaneSums,
};
#[cfg(target_arch = "x86_64")]
pub use pair_lanes_f32::{
    difference_rounded, dot32, gather32, round_into, EightPairs, LaneSums32, LaneTerm32,
};
#[cfg(target_arch = "x86_64")]
pub use pair_sums::LANES_ENABLED;
pub use pair_sums::{LaneTerm, PairTerm, SumWindows};
pub use split_choice::{SplitChoice, SplitPolicy, SMALL_CHUNKS};

use rayon::prelude::*;
use std::cell::Cell;

thread_local! {
    static SERIAL: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with the step's parallel loops on this thread kept in one task each: no rayon
/// jobs are split off, so a thread that steps one simulation of a batch never takes up
/// another's work in the middle of a step. Every loop still visits the same chunks in the same
/// way, so results are bitwise those of the parallel mode.
pub fn serially<T>(f: impl FnOnce() -> T) -> T {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            SERIAL.with(|s| s.set(self.0));
        }
    }
    let _restore = Restore(SERIAL.with(|s| s.replace(true)));
    f()
}

/// Whether this thread runs the step's loops serially ([`serially`]).
pub(crate) fn serial_mode() -> bool {
    SERIAL.with(Cell::get)
}

/// The minimum number of items per rayon task of a loop: `parallel`, or in the serial mode
/// ([`serially`]) all of them.
#[inline]
pub fn min_len(parallel: usize) -> usize {
    if SERIAL.with(Cell::get) {
        usize::MAX
    } else {
        parallel
    }
}

/// Items per rayon task of a per-point loop, and the size below which it runs on the calling
/// thread: a loop over a 2D scene's thousand points is cheaper inline than through rayon.
pub(crate) const PER_POINT_TASK: usize = 4096;

/// Whether a per-point loop over `n` items runs as one plain loop on the calling thread: fewer
/// than [`PER_POINT_TASK`] items, or the serial mode ([`serially`]).
#[inline]
pub(crate) fn runs_inline(n: usize) -> bool {
    n < PER_POINT_TASK || serial_mode()
}

/// Replaces the contents of `out` with `f(k)` for `k` in `0..n`, in rayon tasks of
/// [`PER_POINT_TASK`] items or, for fewer items (or in the serial mode), in one plain loop.
pub fn fill_with<T: Send>(out: &mut Vec<T>, n: usize, f: impl Fn(usize) -> T + Sync + Send) {
    out.clear();
    out.reserve(n);
    // A plain loop over a run of the spare capacity. A rayon collect checks and counts every
    // item it writes (about a dozen instructions each); `Vec::extend` over a map was left out
    // of line in some compilations of the crate (a call of its fold, and of `f`, per step).
    let write = |start: usize, slots: &mut [std::mem::MaybeUninit<T>]| {
        for (k, slot) in slots.iter_mut().enumerate() {
            slot.write(f(start + k));
        }
    };
    if runs_inline(n) {
        write(0, &mut out.spare_capacity_mut()[..n]);
    } else {
        out.spare_capacity_mut()[..n]
            .par_chunks_mut(PER_POINT_TASK)
            .enumerate()
            .for_each(|(run, slots)| write(run * PER_POINT_TASK, slots));
    }
    // SAFETY: the loops wrote each of the first n entries (a panic in `f` leaves the length
    // at zero, so nothing unwritten is ever read).
    unsafe { out.set_len(n) };
}

/// A buffer that several rayon tasks write at once, each at its own slots (a parallel gather,
/// scatter or column fill).
pub(crate) struct SharedSlots<T>(*mut T);

// SAFETY: the writers promise disjoint slots ([`SharedSlots::write`]).
unsafe impl<T> Sync for SharedSlots<T> {}

impl<T> SharedSlots<T> {
    /// Slots from `start` on; `start` must stay valid while the slots are written.
    pub(crate) fn new(start: *mut T) -> Self {
        Self(start)
    }

    /// # Safety
    /// `slot` is within the buffer's allocation and no other task writes it.
    #[inline(always)]
    pub(crate) unsafe fn write(&self, slot: usize, value: T) {
        unsafe { self.0.add(slot).write(value) };
    }
}
