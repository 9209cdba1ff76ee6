//! The points in the grid's slot (cell) order as the columns the candidate test reads:
//! coordinates with padding, kind bits, and each slot's nearest fluid slots.

use crate::dim::{Dim, Vector};
use crate::exec::{fill_with, runs_inline, SharedSlots, PER_POINT_TASK};
use crate::particles::Kind;
use rayon::prelude::*;

/// Candidates tested together (a multiple of the vector width); the columns carry this many
/// padding entries at the end.
pub(super) const LANES: usize = 4;

/// The points in the grid's slot order, one column per attribute the test reads.
#[derive(Clone, Debug, Default)]
pub struct SlotColumns {
    /// Coordinate `axis` of the point in each slot, then [`LANES`] padding entries.
    pub(super) coords: [Vec<f64>; 3],
    /// `1 << kind` of the point in each slot.
    pub(in crate::neighbours) kind_bit: Vec<u8>,
    /// Point index of each slot; empty when slots are point indices (arrays sorted by cell).
    index: Vec<u32>,
    /// `fluid_from[s]`: the first slot at or after `s` that holds a fluid point (the slot
    /// count if none), for `s` in `0..=n`.
    fluid_from: Vec<u32>,
    /// `fluid_until[s]`: one past the last slot before `s` that holds a fluid point (0 if
    /// none), for `s` in `0..=n`.
    fluid_until: Vec<u32>,
    /// Each task's first and last fluid slot in [`Self::fill_sorted_in_parallel`].
    task_fluid: Vec<(Option<usize>, Option<usize>)>,
}

impl SlotColumns {
    /// The point in `slot`.
    #[inline(always)]
    pub(in crate::neighbours) fn point(&self, slot: usize) -> usize {
        if self.index.is_empty() {
            slot
        } else {
            self.index[slot] as usize
        }
    }

    /// Whether slots are point indices (the arrays sorted by cell): [`Self::point`] is the
    /// identity.
    #[inline(always)]
    pub(in crate::neighbours) fn sorted(&self) -> bool {
        self.index.is_empty()
    }

    /// [`Self::point`] with its test hoisted out of a loop: `SORTED` is [`Self::sorted`].
    #[inline(always)]
    pub(in crate::neighbours) fn point_of<const SORTED: bool>(&self, slot: usize) -> usize {
        if SORTED {
            slot
        } else {
            self.index[slot] as usize
        }
    }

    /// Fills the columns from `pos` and `kind`, read through `order` (slot -> point) if given.
    pub fn fill<D: Dim>(&mut self, pos: &[D::V], kind: &[Kind], order: Option<&[u32]>) {
        self.index.clear();
        let n = pos.len();
        match order {
            Some(order) => {
                self.index.extend_from_slice(order);
                let point = |slot: usize| order[slot] as usize;
                for axis in 0..D::N {
                    fill_with(&mut self.coords[axis], n, |s| pos[point(s)].comp(axis));
                }
                fill_with(&mut self.kind_bit, n, |s| 1u8 << (kind[point(s)] as u8));
            }
            // A large scene's columns and fluid bounds in one pass of rayon tasks.
            None if !runs_inline(n) => return self.fill_sorted_in_parallel::<D>(pos, kind),
            // Slots are points: straight copies, one axis (a constant) at a time.
            None => {
                let [x, y, z] = &mut self.coords;
                copy_column(x, pos, |p| p.comp(0));
                copy_column(y, pos, |p| p.comp(1));
                if D::N == 3 {
                    copy_column(z, pos, |p| p.comp(2));
                }
                copy_column(&mut self.kind_bit, kind, |&k| 1u8 << (k as u8));
            }
        }
        for col in self.coords.iter_mut().take(D::N) {
            // Infinitely far: a padding lane is never inside.
            col.extend([f64::INFINITY; LANES]);
        }
        self.fill_fluid_bounds();
    }

    /// [`Self::fill`] of slots that are points, in rayon tasks of [`PER_POINT_TASK`] slots:
    /// each task copies its slots' coordinates and kind bits and finds their fluid bounds as
    /// far as its own slots tell them; the entries that lie before a task's first fluid slot
    /// or after its last then take what the other tasks found. The same columns as the serial
    /// passes: every entry is a copy or a slot index.
    fn fill_sorted_in_parallel<D: Dim>(&mut self, pos: &[D::V], kind: &[Kind]) {
        let n = pos.len();
        let fluid = 1u8 << (Kind::Fluid as u8);
        for col in self.coords.iter_mut().take(D::N) {
            col.clear();
            col.reserve(n + LANES);
        }
        for col in [&mut self.fluid_until, &mut self.fluid_from] {
            col.clear();
            col.reserve(n + 1);
        }
        self.kind_bit.clear();
        self.kind_bit.reserve(n);
        let coords = [0, 1, 2].map(|axis| SharedSlots::new(self.coords[axis].as_mut_ptr()));
        let kind_bit = SharedSlots::new(self.kind_bit.as_mut_ptr());
        let (until, from) = (
            SharedSlots::new(self.fluid_until.as_mut_ptr()),
            SharedSlots::new(self.fluid_from.as_mut_ptr()),
        );
        // Per task: its first and last fluid slot, if any.
        let mut found = std::mem::take(&mut self.task_fluid);
        (0..n.div_ceil(PER_POINT_TASK))
            .into_par_iter()
            .map(|task| {
                let (coords, kind_bit, until, from) = (&coords, &kind_bit, &until, &from);
                let slots = task * PER_POINT_TASK..((task + 1) * PER_POINT_TASK).min(n);
                let (mut first, mut last) = (None, None);
                // SAFETY: the tasks write disjoint slots below n (entries below n + 1 for the
                // bounds), within the capacity reserved above.
                unsafe {
                    for s in slots.clone() {
                        for (axis, col) in coords.iter().enumerate().take(D::N) {
                            col.write(s, pos[s].comp(axis));
                        }
                        let bit = 1u8 << (kind[s] as u8);
                        kind_bit.write(s, bit);
                        if bit == fluid {
                            first.get_or_insert(s);
                            last = Some(s);
                        }
                        // One past the last fluid slot up to s, where this task knows it.
                        until.write(s + 1, last.map_or(0, |l| l as u32 + 1));
                    }
                    let mut next = n as u32;
                    for s in slots.rev() {
                        if kind[s] == Kind::Fluid {
                            next = s as u32;
                        }
                        from.write(s, next);
                    }
                }
                (first, last)
            })
            .collect_into_vec(&mut found);
        // SAFETY: every entry below the lengths was written above.
        unsafe {
            for col in self.coords.iter_mut().take(D::N) {
                col.set_len(n);
            }
            self.kind_bit.set_len(n);
            self.fluid_until.set_len(n + 1);
            self.fluid_from.set_len(n + 1);
        }
        self.fluid_until[0] = 0;
        self.fluid_from[n] = n as u32;
        // The entries no task could fill from its own slots: before its first fluid slot, one
        // past the last fluid slot of the tasks before; after its last, the first fluid slot of
        // the tasks after (none in most steps but where a task holds walls only).
        let mut until_before = 0u32;
        for (task, &(first, last)) in found.iter().enumerate() {
            let start = task * PER_POINT_TASK;
            let head = first.unwrap_or((start + PER_POINT_TASK).min(n));
            self.fluid_until[start + 1..=head].fill(until_before);
            if let Some(last) = last {
                until_before = last as u32 + 1;
            }
        }
        let mut from_after = n as u32;
        for (task, &(first, last)) in found.iter().enumerate().rev() {
            let start = task * PER_POINT_TASK;
            let end = (start + PER_POINT_TASK).min(n);
            let tail = last.map_or(start, |l| l + 1);
            self.fluid_from[tail..end].fill(from_after);
            if let Some(first) = first {
                from_after = first as u32;
            }
        }
        self.task_fluid = found;
        for col in self.coords.iter_mut().take(D::N) {
            // Infinitely far: a padding lane is never inside.
            col.extend([f64::INFINITY; LANES]);
        }
    }

    /// [`Self::fluid_from`] and [`Self::fluid_until`] from the kind column.
    fn fill_fluid_bounds(&mut self) {
        let n = self.kind_bit.len();
        let fluid = 1u8 << (Kind::Fluid as u8);
        let mut until = 0u32;
        self.fluid_until.clear();
        self.fluid_until.push(0);
        self.fluid_until
            .extend(self.kind_bit.iter().enumerate().map(|(s, &bit)| {
                if bit == fluid {
                    until = s as u32 + 1;
                }
                until
            }));
        let mut from = n as u32;
        self.fluid_from.resize(n + 1, 0);
        self.fluid_from[n] = from;
        for (s, (out, &bit)) in self.fluid_from[..n]
            .iter_mut()
            .zip(&self.kind_bit)
            .enumerate()
            .rev()
        {
            if bit == fluid {
                from = s as u32;
            }
            *out = from;
        }
    }

    /// The part of the slots `a..b` from their first to their last fluid point (empty if they
    /// hold none): all a point that sees fluid only needs to scan.
    #[inline(always)]
    pub(in crate::neighbours) fn fluid_part(&self, a: usize, b: usize) -> (usize, usize) {
        (self.fluid_from[a] as usize, self.fluid_until[b] as usize)
    }
}

/// Replaces `out` with `f` of each item of `from`, in one loop on the calling thread for a
/// small scene or in rayon tasks ([`fill_with`]).
#[inline(always)]
fn copy_column<T: Sync, U: Send>(out: &mut Vec<U>, from: &[T], f: impl Fn(&T) -> U + Sync + Send) {
    if runs_inline(from.len()) {
        out.clear();
        out.extend(from.iter().map(f));
    } else {
        fill_with(out, from.len(), |k| f(&from[k]));
    }
}

/// A column of `n` coordinates scattered over a few supports (a fixed LCG), then padding: test
/// input of the scans.
#[cfg(test)]
pub(super) fn column(n: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    let mut c: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 0.08 - 0.04
        })
        .collect();
    c.extend([f64::INFINITY; LANES]);
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::PER_POINT_TASK;

    /// The columns of a large scene's sorted slots, filled in rayon tasks, are those of the
    /// serial passes: with fluid in every task, in none of a task's slots, before the first
    /// or after the last fluid slot of the scene, and with no fluid at all.
    #[test]
    fn the_parallel_fill_is_the_serial_fill() {
        use crate::dim::D3;
        let n = 4 * PER_POINT_TASK + 123;
        let x = column(n, 7);
        let pos: Vec<_> = (0..n)
            .map(|s| <D3 as Dim>::V::new(x[s], 0.5 * x[s], -x[s]))
            .collect();
        let patterns: [&dyn Fn(usize) -> Kind; 3] = [
            // Walls before the first fluid slot, a task of walls only (the second), rigid
            // points at the end.
            &|s| match s {
                _ if s < 300 || (PER_POINT_TASK - 50..2 * PER_POINT_TASK + 70).contains(&s) => {
                    Kind::Wall
                }
                _ if s >= n - 500 => Kind::Rigid,
                _ if s % 7 == 3 => Kind::InflowGhost,
                _ => Kind::Fluid,
            },
            &|s| if s % 97 == 5 { Kind::Fluid } else { Kind::Wall },
            &|_| Kind::Wall,
        ];
        for pattern in patterns {
            let kind: Vec<Kind> = (0..n).map(pattern).collect();
            let mut parallel = SlotColumns::default();
            parallel.fill::<D3>(&pos, &kind, None);
            let identity: Vec<u32> = (0..n as u32).collect();
            let mut serial = SlotColumns::default();
            serial.fill::<D3>(&pos, &kind, Some(&identity));
            for axis in 0..3 {
                assert!(parallel.coords[axis] == serial.coords[axis], "axis {axis}");
            }
            assert_eq!(parallel.kind_bit, serial.kind_bit);
            assert_eq!(parallel.fluid_from, serial.fluid_from);
            assert_eq!(parallel.fluid_until, serial.fluid_until);
        }
    }

    #[test]
    fn the_fluid_part_of_a_run_spans_its_first_to_its_last_fluid_slot() {
        // Slots: wall, fluid, wall, wall, fluid, fluid, rigid, wall.
        let kinds = [1u8, 0, 1, 1, 0, 0, 4, 1].map(|k| 1u8 << k);
        let mut cols = SlotColumns {
            kind_bit: kinds.to_vec(),
            ..SlotColumns::default()
        };
        cols.fill_fluid_bounds();
        let fluid = |s: usize| kinds[s] == 1;
        for a in 0..=kinds.len() {
            for b in a..=kinds.len() {
                let (from, until) = cols.fluid_part(a, b);
                let inside: Vec<usize> = (a..b).filter(|&s| fluid(s)).collect();
                match (inside.first(), inside.last()) {
                    (Some(&first), Some(&last)) => assert_eq!((from, until), (first, last + 1)),
                    _ => assert!(from >= until, "{a}..{b}: {from}..{until} should be empty"),
                }
            }
        }
    }
}
