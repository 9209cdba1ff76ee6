//! The thread mode of the step's loops: parallel in rayon tasks, or serial ([`serially`]) on a
//! thread that steps one simulation of a batch; and the per-point fills and shared buffers
//! the loops write through.

use super::PER_POINT_TASK;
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
