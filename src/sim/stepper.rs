//! How a step runs, beside what it computes: whether a small scene's loops split into rayon
//! tasks and whether a 3D list build stores every group of candidates, each measured as the
//! run goes ([`SplitChoice`]), and whether the step is moved onto a thread of the pool.
//! None of it changes a result.

use crate::dim::Dim;
use crate::exec::{serial_mode, SplitChoice, SplitPolicy};
use crate::neighbours::NeighbourLists;
use crate::simd::has_avx2;
use std::time::{Duration, Instant};

/// The simulation's choices of how to run its steps, with the timings they are made from.
#[derive(Clone, Debug)]
pub(super) struct Stepper {
    /// Whether a small scene's step splits its loops (measured on the step's wall time).
    split: SplitChoice,
    /// Whether a 3D AVX2 or AVX-512 list build stores every group of candidates (measured
    /// on the neighbour phase's time). A scene's lattice starts branching on empty groups, a
    /// flow restored from a snapshot storing every group ([`Stepper::expect_moved_flow`]).
    every_group: SplitChoice,
}

/// What [`Stepper::plan`] chose for one step, and what [`Stepper::record`] needs of it.
pub(super) struct Plan {
    /// Whether the step's wall time goes to the split choice.
    choosing: bool,
    /// Whether the neighbour phase's time goes to the list build's choice.
    choosing_scan: bool,
    /// Whether the step splits its loops into rayon tasks.
    pub(super) splits: bool,
    neighbours_before: Duration,
    started: Instant,
}

impl Default for Stepper {
    fn default() -> Self {
        Self {
            split: SplitChoice::default(),
            every_group: SplitChoice::starting_with(false),
        }
    }
}

impl Stepper {
    /// Sets the list build's ways for the next step of a scene of `n` points; `neighbours` is
    /// the neighbour phase's time so far.
    pub(super) fn plan<D: Dim>(
        &mut self,
        lists: &mut NeighbourLists<D>,
        n: usize,
        neighbours: Duration,
    ) -> Plan {
        let parallel = rayon::current_num_threads() > 1 && !serial_mode();
        let choosing = parallel && lists.is_small(n);
        lists.split_small = choosing && self.split.next();
        // The same lists either way; which is faster depends on how the flow has mixed.
        let choosing_scan = D::N == 3 && has_avx2();
        lists.every_group = choosing_scan && self.every_group.next();
        Plan {
            choosing,
            choosing_scan,
            splits: parallel && !lists.inline_below(n),
            neighbours_before: neighbours,
            started: Instant::now(),
        }
    }

    /// Records the step `plan` was made for; `neighbours` is the neighbour phase's time since.
    pub(super) fn record(&mut self, plan: &Plan, neighbours: Duration) {
        if plan.choosing {
            self.split.record(plan.started.elapsed().as_secs_f64());
        }
        if plan.choosing_scan {
            let spent = neighbours - plan.neighbours_before;
            self.every_group.record(spent.as_secs_f64());
        }
    }

    /// Starts the list build's choice on the way that pays for a flow that has moved (a
    /// restored snapshot) rather than for a lattice.
    pub(super) fn expect_moved_flow(&mut self) {
        self.every_group = SplitChoice::starting_with(true);
    }

    /// How a small scene chooses whether its step splits.
    pub(super) fn set_split_policy(&mut self, policy: SplitPolicy) {
        self.split = SplitChoice::with_policy(policy);
    }
}
