//! The candidate test of the list build: every point of the adjacent cells is a candidate, and
//! a pair is kept when it lies inside the support, is not the point itself and is of a kind the
//! point sees. The distance test runs on coordinate columns in slot (cell) order, 64
//! candidates at a time into a bit mask, which the compiler vectorises (with AVX2 where the
//! processor has it, detected at run time; the result is the same bit for bit, as each lane
//! does the scalar operations in the scalar order).

use super::cell_grid::CellGrid;
use super::neighbour_lists::NeighbourChunk;
use super::{fill_with, SharedSlots, PER_POINT_TASK};
use crate::dim::{Dim, Vector};
use crate::kernel::Kernel;
use crate::particles::Kind;
use rayon::prelude::*;
use std::ops::Range;

/// Candidates tested per mask.
pub(super) const BLOCK: usize = 64;
/// Candidates tested together (a multiple of the vector width); the columns carry this many
/// padding entries at the end.
const LANES: usize = 4;

/// The points in the grid's slot order, one column per attribute the test reads.
#[derive(Clone, Debug, Default)]
pub struct SlotColumns {
    /// Coordinate `axis` of the point in each slot, then [`LANES`] padding entries.
    coords: [Vec<f64>; 3],
    /// `1 << kind` of the point in each slot.
    pub(super) kind_bit: Vec<u8>,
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
    pub(super) fn point(&self, slot: usize) -> usize {
        if self.index.is_empty() {
            slot
        } else {
            self.index[slot] as usize
        }
    }

    /// Whether slots are point indices (the arrays sorted by cell): [`Self::point`] is the
    /// identity.
    #[inline(always)]
    pub(super) fn sorted(&self) -> bool {
        self.index.is_empty()
    }

    /// [`Self::point`] with its test hoisted out of a loop: `SORTED` is [`Self::sorted`].
    #[inline(always)]
    pub(super) fn point_of<const SORTED: bool>(&self, slot: usize) -> usize {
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
            None if !super::runs_inline(n) => return self.fill_sorted_in_parallel::<D>(pos, kind),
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
    pub(super) fn fluid_part(&self, a: usize, b: usize) -> (usize, usize) {
        (self.fluid_from[a] as usize, self.fluid_until[b] as usize)
    }
}

/// Replaces `out` with `f` of each item of `from`, in one loop on the calling thread for a
/// small scene or in rayon tasks ([`fill_with`]).
#[inline(always)]
fn copy_column<T: Sync, U: Send>(out: &mut Vec<U>, from: &[T], f: impl Fn(&T) -> U + Sync + Send) {
    if super::runs_inline(from.len()) {
        out.clear();
        out.extend(from.iter().map(f));
    } else {
        fill_with(out, from.len(), |k| f(&from[k]));
    }
}

/// Runs `f` compiled for AVX2 when `avx2` (the processor has it): the same operations, so the
/// same results, as Rust never fuses a multiply and an add.
#[inline(always)]
pub fn with_avx2<T>(avx2: bool, f: impl FnOnce() -> T) -> T {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        #[target_feature(enable = "avx2")]
        unsafe fn run<T>(f: impl FnOnce() -> T) -> T {
            f()
        }
        // SAFETY: the caller detected AVX2 ([`has_avx2`]).
        return unsafe { run(f) };
    }
    let _ = avx2;
    f()
}

/// Whether the processor has AVX-512 F and VL besides AVX2 (always false off x86-64), and
/// `SURF_SIM_AVX512=0` is not set: the list build then packs each group of eight candidates
/// with a compress ([`Inside::compress_sorted`]). The lists are the same whatever the
/// features; the variable lets one binary time both builds of the lists.
pub fn has_avx512() -> bool {
    static USE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *USE.get_or_init(|| {
        let allowed = std::env::var("SURF_SIM_AVX512").map_or(true, |v| v != "0");
        #[cfg(target_arch = "x86_64")]
        return allowed
            && has_avx2()
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("popcnt");
        #[cfg(not(target_arch = "x86_64"))]
        false
    })
}

/// Whether the processor has AVX2 (always false off x86-64).
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `SEEN[k]` has bit `l` set when a point of kind `k` sums its interaction with kind `l`
/// ([`Kind::sees`]).
pub fn seen_masks() -> [u8; 5] {
    let mut masks = [0u8; 5];
    for k in Kind::ALL {
        for l in Kind::ALL {
            if k.sees(l) {
                masks[k as usize] |= 1 << (l as u8);
            }
        }
    }
    masks
}

/// `LISTED[k]` has bit `l` set when the directed lists of a point of kind `k` hold its
/// neighbours of kind `l` (it needs lists, [`Kind::needs_neighbours`], and sees `l`).
pub fn listed_masks(dynamic_walls: bool) -> [u8; 5] {
    let seen = seen_masks();
    Kind::ALL.map(|k| {
        if k.needs_neighbours(dynamic_walls) {
            seen[k as usize]
        } else {
            0
        }
    })
}

/// What one build reads: the grid, its slot columns, the points (positions, kinds), the
/// kernel, whether walls need lists, the support squared, the kinds each kind sees
/// ([`seen_masks`]) and whether to run compiled for AVX2 ([`has_avx2`]).
pub struct CandidateScan<'a, D: Dim> {
    pub grid: &'a CellGrid,
    pub columns: &'a SlotColumns,
    pub pos: &'a [D::V],
    pub kind: &'a [Kind],
    pub kernel: &'a Kernel<D>,
    pub dynamic_walls: bool,
    pub support2: f64,
    pub seen: [u8; 5],
    pub avx2: bool,
    /// Whether to run the half build compiled for AVX-512 ([`has_avx512`]).
    pub avx512: bool,
    /// Whether the half build of a 3D scene stores every group of candidates without a branch
    /// on what it kept: the AVX-512 build's compress of every group, the AVX2 build's pack
    /// instead of its loop over the kept bits (the same lists either way).
    pub every_group: bool,
}

impl<D: Dim> CandidateScan<'_, D> {
    /// Lists the neighbours of the points `points` (those whose kind needs them) into `chunk`.
    pub fn fill_chunk(&self, chunk: &mut NeighbourChunk<D::V>, points: Range<usize>) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the processor has it.
            return unsafe { self.fill_chunk_avx2(chunk, points) };
        }
        self.fill_chunk_portable(chunk, points);
    }

    /// The same code compiled for AVX2 (the same operations, so the same results: Rust never
    /// fuses a multiply and an add).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fill_chunk_avx2(&self, chunk: &mut NeighbourChunk<D::V>, points: Range<usize>) {
        self.fill_chunk_portable(chunk, points);
    }

    #[inline(always)]
    fn fill_chunk_portable(&self, chunk: &mut NeighbourChunk<D::V>, points: Range<usize>) {
        let (pos, kind) = (self.pos, self.kind);
        chunk.start = points.start;
        chunk.offsets.clear();
        chunk.index.clear();
        chunk.dist2.clear();
        chunk.candidates = 0;
        chunk.offsets.push(0);
        let mut cells = std::mem::take(&mut chunk.cells);
        let mut current_cell = usize::MAX;
        let mut d2 = [0.0; BLOCK];
        for i in points {
            let ki = kind[i];
            if ki.needs_neighbours(self.dynamic_walls) {
                let pi = pos[i];
                let cc = self.grid.cell_coords::<D>(pi);
                let lin = self.grid.linear(cc);
                if lin != current_cell {
                    self.grid.adjacent_cells::<D>(cc, &mut cells);
                    current_cell = lin;
                }
                self.neighbours(i, pi, ki, &cells, chunk, &mut d2);
            }
            chunk.offsets.push(chunk.index.len() as u32);
        }
        chunk.cells = cells;
        self.kernel
            .grad_factors(&chunk.dist2, &mut chunk.grad_factor);
    }

    /// Appends the neighbours of point `i` (at `pi`, of kind `ki`) in the cell runs `cells`
    /// ([`CellGrid::adjacent_cells`]) to the chunk's index, and their |r_ij|^2 to its scratch,
    /// in slot order; counts the candidates tested. `d2` is scratch for one mask.
    #[inline(always)]
    fn neighbours(
        &self,
        i: usize,
        pi: D::V,
        ki: Kind,
        cells: &[(usize, usize, D::V)],
        chunk: &mut NeighbourChunk<D::V>,
        d2: &mut [f64; BLOCK],
    ) {
        let seen = self.seen[ki as usize];
        let cols = self.columns;
        let centre = components::<D>(pi);
        for &(first, end, shift) in cells {
            let (a, b) = (
                self.grid.cell_start[first] as usize,
                self.grid.cell_start[end] as usize,
            );
            chunk.candidates += b - a;
            scan_run::<D>(
                cols,
                centre,
                shift,
                a..b,
                self.support2,
                self.avx2,
                d2,
                (&mut chunk.index, &mut chunk.dist2),
                |slot| {
                    let j = cols.point(slot);
                    (j as u32, cols.kind_bit[slot] & seen != 0 && j != i)
                },
            );
        }
    }
}

/// Appends, in slot order, `point(slot)` and |r_ij|^2 to `index` and `dist2` for every slot of
/// `slots` inside the support of the point at `centre` that `point` keeps (its flag).
/// `shift` is the seam shift of the run's cells ([`CellGrid::adjacent_cells`]); `avx2` runs
/// the test with AVX2 intrinsics (the same bits). `d2` is scratch for one block.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn scan_run<D: Dim>(
    cols: &SlotColumns,
    centre: [f64; 3],
    shift: D::V,
    slots: Range<usize>,
    support2: f64,
    avx2: bool,
    d2: &mut [f64; BLOCK],
    (index, dist2): (&mut Vec<u32>, &mut Vec<f64>),
    point: impl Fn(usize) -> (u32, bool),
) {
    // The scan writes both from the same entry on: the reservations below cover it only if
    // the lengths agree.
    assert_eq!(index.len(), dist2.len());
    let test = Inside::new(centre, components::<D>(shift), support2);
    index.reserve(slots.len());
    dist2.reserve(slots.len());
    let out = (index.as_mut_ptr(), dist2.as_mut_ptr());
    // SAFETY: both have room for every slot of the run past their (equal) lengths, and `avx2`
    // is set only where the processor has it.
    let len = unsafe {
        if test.across() {
            scan_slots::<D, true>(cols, test, slots, avx2, d2, out, index.len(), point)
        } else {
            scan_slots::<D, false>(cols, test, slots, avx2, d2, out, index.len(), point)
        }
    };
    // SAFETY: entries up to `len` were written by the scan.
    unsafe {
        index.set_len(len);
        dist2.set_len(len);
    }
}

/// Writes, in slot order, `point(slot)` and |r_ij|^2 for every slot of `slots` inside the
/// support of `test` that `point` keeps (its flag) to `out` (an index and a |r|^2 column) from
/// entry `w` on, and returns the entry after the last written: the scan of [`scan_run`] for a
/// caller that reserves once for several runs. `SEAM` is `test.across()`. A refused slot is
/// written over by the next one, so no entry is checked against a capacity.
///
/// # Safety
/// Both columns of `out` have room for `slots.len()` entries from `w` on; `avx2` only where
/// the processor has AVX2.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) unsafe fn scan_slots<D: Dim, const SEAM: bool>(
    cols: &SlotColumns,
    test: Inside,
    slots: Range<usize>,
    avx2: bool,
    d2: &mut [f64; BLOCK],
    (index, dist2): (*mut u32, *mut f64),
    mut w: usize,
    point: impl Fn(usize) -> (u32, bool),
) -> usize {
    let c = &cols.coords;
    // A 2D build has no third column; its lanes read the first and are not used.
    let z = if D::N == 3 { &c[2] } else { &c[0] };
    let (mut s, b) = (slots.start, slots.end);
    debug_assert!(b + LANES <= c[0].len() && b + LANES <= z.len());
    while s < b {
        let len = (b - s).min(BLOCK);
        let padded = len.div_ceil(LANES) * LANES;
        // SAFETY: every column holds each slot and LANES padding entries past the last, so the
        // whole groups from `s` lie within it.
        let block = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()]
            .map(|col| unsafe { std::slice::from_raw_parts(col.add(s), padded) });
        let mut bits = match (D::N, avx2) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `avx2` is set only where the processor has it; `block` holds whole groups.
            (2, true) => unsafe { test.lanes::<2, SEAM>(block, len, d2) },
            #[cfg(target_arch = "x86_64")]
            (_, true) => unsafe { test.lanes::<3, SEAM>(block, len, d2) },
            (2, _) => test.scalar::<2, SEAM>(block, len, d2),
            _ => test.scalar::<3, SEAM>(block, len, d2),
        };
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let (j, kept) = point(s + k);
            // SAFETY: w is below the entry count at the call plus the slots tested so far,
            // for which the caller has room; k < len <= BLOCK.
            unsafe {
                index.add(w).write(j);
                dist2.add(w).write(*d2.get_unchecked(k));
            }
            w += usize::from(kept);
        }
        s += len;
    }
    w
}

/// Whether a run's seam shift is not zero. Without one the shift is not added: adding 0.0 to
/// c - x changes at most the sign of a zero, which squaring removes, so |r|^2 has the same
/// bits.
#[inline(always)]
pub(super) fn crosses_seam(seam: &[f64; 3]) -> bool {
    *seam != [0.0; 3]
}

/// The support test of one block: |r|^2 = x*x + y*y (+ z*z) summed left to right, as
/// [`Vector::length_squared`] does, against the support squared.
#[derive(Clone, Copy)]
pub(super) struct Inside {
    centre: [f64; 3],
    seam: [f64; 3],
    support2: f64,
    /// Whether the AVX-512 scan of a 3D build stores every group, without a branch on
    /// whether it kept a candidate ([`CandidateScan::every_group`]).
    every_group: bool,
}

/// Each of the three coordinates in every lane of a 256-bit vector. Written out rather than
/// with `array::map`, whose `try_map` the compiler does not always inline (pair_lanes.rs).
///
/// # Safety
/// The processor has AVX.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn splat4(v: [f64; 3]) -> [std::arch::x86_64::__m256d; 3] {
    use std::arch::x86_64::_mm256_set1_pd;
    [
        _mm256_set1_pd(v[0]),
        _mm256_set1_pd(v[1]),
        _mm256_set1_pd(v[2]),
    ]
}

/// [`splat4`] for 512-bit vectors.
///
/// # Safety
/// The processor has AVX-512 F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn splat8(v: [f64; 3]) -> [std::arch::x86_64::__m512d; 3] {
    use std::arch::x86_64::_mm512_set1_pd;
    [
        _mm512_set1_pd(v[0]),
        _mm512_set1_pd(v[1]),
        _mm512_set1_pd(v[2]),
    ]
}

impl Inside {
    /// The test of the candidates around `centre`, across a seam shifting them by `seam`
    /// (r_ij = (r_i - r_j) + seam, axis by axis), within the support squared `support2`.
    #[inline(always)]
    pub(super) fn new(centre: [f64; 3], seam: [f64; 3], support2: f64) -> Self {
        Self {
            centre,
            seam,
            support2,
            every_group: false,
        }
    }

    /// The same test, storing every group in a 3D AVX-512 scan if `every_group`.
    #[inline(always)]
    pub(super) fn storing_every_group(self, every_group: bool) -> Self {
        Self {
            every_group,
            ..self
        }
    }

    /// Whether the candidates lie across a seam ([`crosses_seam`]).
    #[inline(always)]
    pub(super) fn across(&self) -> bool {
        crosses_seam(&self.seam)
    }

    /// The bits of the first `len` candidates of `cols` inside the support, their |r|^2 in `d2`.
    #[inline(always)]
    fn scalar<const N: usize, const SEAM: bool>(
        self,
        cols: [&[f64]; 3],
        len: usize,
        d2: &mut [f64; BLOCK],
    ) -> u64 {
        let Inside {
            centre,
            seam,
            support2,
            ..
        } = self;
        let mut bits = 0u64;
        // Whole groups of LANES, reading past `len` into the next cells (or the padding) so
        // that no scalar remainder loop runs; the bits past `len` are cleared below.
        for g in 0..len.div_ceil(LANES) {
            let k0 = g * LANES;
            let (xs, ys, zs) = (
                &cols[0][k0..k0 + LANES],
                &cols[1][k0..k0 + LANES],
                &cols[2][k0..k0 + LANES],
            );
            let mut group = 0u64;
            for l in 0..LANES {
                let along = |axis: usize, x: f64| {
                    let d = centre[axis] - x;
                    if SEAM {
                        d + seam[axis]
                    } else {
                        d
                    }
                };
                let (x, y) = (along(0, xs[l]), along(1, ys[l]));
                let mut r2 = x * x + y * y;
                if N == 3 {
                    let z = along(2, zs[l]);
                    r2 += z * z;
                }
                d2[k0 + l] = r2;
                group |= u64::from(r2 < support2) << l;
            }
            bits |= group << k0;
        }
        first_bits(bits, len)
    }

    /// [`Inside::scalar`] four candidates at a time: each lane does the scalar operations in the
    /// scalar order (Rust never fuses a multiply and an add), so the same bits.
    ///
    /// # Safety
    /// AVX2, and each of `cols` holds `len.div_ceil(LANES) * LANES` entries.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn lanes<const N: usize, const SEAM: bool>(
        self,
        cols: [&[f64]; 3],
        len: usize,
        d2: &mut [f64; BLOCK],
    ) -> u64 {
        use std::arch::x86_64::*;
        let centre = splat4(self.centre);
        let seam = splat4(self.seam);
        let support2 = _mm256_set1_pd(self.support2);
        let along = |axis: usize, k0: usize| {
            let d = _mm256_sub_pd(centre[axis], _mm256_loadu_pd(cols[axis].as_ptr().add(k0)));
            if SEAM {
                _mm256_add_pd(d, seam[axis])
            } else {
                d
            }
        };
        let mut bits = 0u64;
        for g in 0..len.div_ceil(LANES) {
            let k0 = g * LANES;
            let (x, y) = (along(0, k0), along(1, k0));
            let mut r2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
            if N == 3 {
                let z = along(2, k0);
                r2 = _mm256_add_pd(r2, _mm256_mul_pd(z, z));
            }
            _mm256_storeu_pd(d2.as_mut_ptr().add(k0), r2);
            // Ordered and quiet: false for a NaN, as the scalar `<`.
            let inside = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, support2));
            bits |= (inside as u64) << k0;
        }
        first_bits(bits, len)
    }
}

/// For each 4-bit mask of kept lanes, the kept lanes' positions in order, then zeros: where
/// each packed entry comes from ([`Inside::pack_sorted`]).
const PACKED_LANES: [[i32; 4]; 16] = {
    let mut t = [[0; 4]; 16];
    let mut m = 0usize;
    while m < 16 {
        let (mut lane, mut o) = (0i32, 0usize);
        while lane < 4 {
            if m & (1 << lane) != 0 {
                t[m][o] = lane;
                o += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

/// The number of lanes each 4-bit mask keeps (a table: POPCNT is not among the features
/// detected).
const PACKED_COUNT: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// [`PACKED_LANES`] as the 32-bit halves of four f64 lanes (2l, 2l + 1), for a permutation of
/// a vector of four f64.
const PACKED_HALVES: [[i32; 8]; 16] = {
    let mut t = [[0; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let mut o = 0;
        while o < 4 {
            t[m][2 * o] = 2 * PACKED_LANES[m][o];
            t[m][2 * o + 1] = 2 * PACKED_LANES[m][o] + 1;
            o += 1;
        }
        m += 1;
    }
    t
};

impl Inside {
    /// [`scan_slots`] for slots that are point indices ([`SlotColumns::sorted`]), four
    /// candidates at a time with no branch per candidate: each group's |r|^2 and slots are
    /// packed to the kept lanes (a permutation) and written whole at the output's end, which
    /// then advances by the number kept. The same |r|^2 (each lane does the scalar operations
    /// in the scalar order) and the same slots in the same order as [`scan_slots`] with a
    /// `point` that keeps a slot whose `kind_bit` meets `kind_mask` (`FILTER`) or every slot.
    /// The writes run up to [`LANES`] entries past the last kept one.
    ///
    /// # Safety
    /// AVX2; both columns of `out` have room for `slots.len() + LANES` entries from `w` on;
    /// `cols` has coordinate columns that hold `slots.end + LANES` entries (their padding).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn pack_sorted<const N: usize, const SEAM: bool, const FILTER: bool>(
        self,
        cols: &SlotColumns,
        slots: Range<usize>,
        (index, dist2): (*mut u32, *mut f64),
        mut w: usize,
        kind_mask: u8,
    ) -> usize {
        use std::arch::x86_64::*;
        let c = &cols.coords;
        // A 2D build has no third column; its lanes read the first and are not used.
        let z = if N == 3 { &c[2] } else { &c[0] };
        debug_assert!(slots.end + LANES <= c[0].len() && slots.end + LANES <= z.len());
        let col = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()];
        let kind_bit = &cols.kind_bit[..];
        let centre = splat4(self.centre);
        let seam = splat4(self.seam);
        let support2 = _mm256_set1_pd(self.support2);
        let kinds = _mm_set1_epi8(kind_mask as i8);
        // Macros, not closures: a closure called from several places may be left out of line,
        // compiled without AVX2 (it was, at twice the build's time).
        macro_rules! along {
            ($axis:expr, $k:expr) => {{
                let d = _mm256_sub_pd(centre[$axis], _mm256_loadu_pd(col[$axis].add($k)));
                if SEAM {
                    _mm256_add_pd(d, seam[$axis])
                } else {
                    d
                }
            }};
        }
        let step = _mm_set1_epi32(LANES as i32);
        // One group: the lanes `valid` (a mask) of the candidates from slot k, the slots as
        // `slot` (k in every lane).
        macro_rules! group {
            ($k:expr, $slot:expr, $valid:expr) => {{
                let (k, slot, valid): (usize, __m128i, usize) = ($k, $slot, $valid);
                let (x, y) = (along!(0, k), along!(1, k));
                let mut r2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
                if N == 3 {
                    let z = along!(2, k);
                    r2 = _mm256_add_pd(r2, _mm256_mul_pd(z, z));
                }
                // Ordered and quiet: false for a NaN, as the scalar `<`.
                let inside = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, support2)) as usize;
                let mut m = inside & valid;
                if FILTER {
                    m &= !(refused_kinds(kind_bit, k, kinds) as usize);
                }
                let halves = _mm256_loadu_si256(PACKED_HALVES[m].as_ptr().cast());
                let packed = _mm256_permutevar8x32_ps(_mm256_castpd_ps(r2), halves);
                _mm256_storeu_pd(dist2.add(w), _mm256_castps_pd(packed));
                let lanes = _mm_loadu_si128(PACKED_LANES[m].as_ptr().cast());
                _mm_storeu_si128(index.add(w).cast(), _mm_add_epi32(slot, lanes));
                w += PACKED_COUNT[m] as usize;
            }};
        }
        let (mut k, b) = (slots.start, slots.end);
        let mut slot = _mm_set1_epi32(k as i32);
        while k + LANES <= b {
            group!(k, slot, 0xF);
            slot = _mm_add_epi32(slot, step);
            k += LANES;
        }
        // The lanes past the run's end read the next cells' points: not candidates.
        if k < b {
            group!(k, slot, (1 << (b - k)) - 1);
        }
        w
    }
}

/// Bit l set where the slot `k + l` (l < 8) holds a point whose kind bit misses every bit of
/// `kinds` (a kind mask in each byte), or lies past the columns' end: the slots a packed scan
/// of a non-fluid point refuses.
///
/// # Safety
/// SSE2 (every x86-64 processor); `k <= kind_bit.len()`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn refused_kinds(kind_bit: &[u8], k: usize, kinds: std::arch::x86_64::__m128i) -> u32 {
    use std::arch::x86_64::*;
    // The eight slots' kind bits (fewer at the columns' end, where the rest are 0).
    let bits = if k + WIDE_LANES <= kind_bit.len() {
        kind_bit.as_ptr().add(k).cast::<u64>().read_unaligned()
    } else {
        (k..kind_bit.len())
            .map(|t| u64::from(kind_bit[t]) << (8 * (t - k)))
            .fold(0, |a, v| a | v)
    };
    let met = _mm_and_si128(_mm_cvtsi64_si128(bits as i64), kinds);
    _mm_movemask_epi8(_mm_cmpeq_epi8(met, _mm_setzero_si128())) as u32
}

/// Candidates tested together by [`Inside::compress_sorted`].
pub(super) const WIDE_LANES: usize = 8;

impl Inside {
    /// [`Inside::pack_sorted`] eight candidates at a time with AVX-512: each group's |r|^2 and
    /// slots are compressed to the kept lanes (in lane order) and written whole at the
    /// output's end. The tail group's coordinates are read under its mask, so the columns
    /// need no padding past [`LANES`]. The writes run up to [`WIDE_LANES`] entries past the
    /// last kept one.
    ///
    /// # Safety
    /// AVX2, AVX-512 F and VL ([`has_avx512`]); both columns of `out` have room for
    /// `slots.len() + WIDE_LANES` entries from `w` on; `slots` lies within the columns.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) unsafe fn compress_sorted<const N: usize, const SEAM: bool, const FILTER: bool>(
        self,
        cols: &SlotColumns,
        slots: Range<usize>,
        (index, dist2): (*mut u32, *mut f64),
        mut w: usize,
        kind_mask: u8,
    ) -> usize {
        use std::arch::x86_64::*;
        let c = &cols.coords;
        // A 2D build has no third column; its lanes read the first and are not used.
        let z = if N == 3 { &c[2] } else { &c[0] };
        debug_assert!(slots.end <= c[0].len() && slots.end <= z.len());
        let col = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()];
        let kind_bit = &cols.kind_bit[..];
        let centre = splat8(self.centre);
        let seam = splat8(self.seam);
        let support2 = _mm512_set1_pd(self.support2);
        let kinds = _mm_set1_epi8(kind_mask as i8);
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let step = _mm256_set1_epi32(WIDE_LANES as i32);
        // Macros, not closures: a closure called from several places may be left out of line,
        // compiled without the features.
        macro_rules! along {
            ($axis:expr, $k:expr, $valid:expr) => {{
                let x = _mm512_maskz_loadu_pd($valid, col[$axis].add($k));
                let d = _mm512_sub_pd(centre[$axis], x);
                if SEAM {
                    _mm512_add_pd(d, seam[$axis])
                } else {
                    d
                }
            }};
        }
        // One group: the lanes `valid` (a mask) of the candidates from slot k, the slots as
        // `slot` (k in every lane plus its lane).
        macro_rules! group {
            ($k:expr, $slot:expr, $valid:expr) => {{
                let (k, slot, valid): (usize, __m256i, __mmask8) = ($k, $slot, $valid);
                let (x, y) = (along!(0, k, valid), along!(1, k, valid));
                let mut r2 = _mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y));
                if N == 3 {
                    let z = along!(2, k, valid);
                    r2 = _mm512_add_pd(r2, _mm512_mul_pd(z, z));
                }
                // Ordered and quiet: false for a NaN, as the scalar `<`.
                let mut m = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, r2, support2);
                if FILTER {
                    m &= !(refused_kinds(kind_bit, k, kinds) as u8);
                }
                // In 2D (about three candidates in ten kept) the branch on an empty group
                // costs more than it saves. In 3D it pays where the empty groups come in a
                // pattern the branch predictor learns (a lattice), and costs 1.4x in the list
                // build where they do not (a flow that has moved): the simulation measures
                // which (`every_group`).
                if N == 2 || self.every_group || m != 0 {
                    _mm512_storeu_pd(dist2.add(w), _mm512_maskz_compress_pd(m, r2));
                    let packed = _mm256_maskz_compress_epi32(m, slot);
                    _mm256_storeu_si256(index.add(w).cast(), packed);
                    w += m.count_ones() as usize;
                }
            }};
        }
        let (mut k, b) = (slots.start, slots.end);
        let mut slot = _mm256_add_epi32(_mm256_set1_epi32(k as i32), iota);
        while k + WIDE_LANES <= b {
            group!(k, slot, 0xFF);
            slot = _mm256_add_epi32(slot, step);
            k += WIDE_LANES;
        }
        // The lanes past the run's end are not candidates (and not read).
        if k < b {
            group!(k, slot, ((1u32 << (b - k)) - 1) as __mmask8);
        }
        w
    }
}

/// `bits` with the bits from `len` on cleared.
#[inline(always)]
fn first_bits(bits: u64, len: usize) -> u64 {
    if len < BLOCK {
        bits & ((1u64 << len) - 1)
    } else {
        bits
    }
}

/// The components of `v`, zero past `D::N`, built whole (no per-axis stores to reload).
#[inline(always)]
pub(super) fn components<D: Dim>(v: D::V) -> [f64; 3] {
    let z = if D::N == 3 { v.comp(2) } else { 0.0 };
    [v.comp(0), v.comp(1), z]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A column of `n` coordinates scattered over a few supports (a fixed LCG), then padding.
    fn column(n: usize, seed: u64) -> Vec<f64> {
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

    #[test]
    fn the_avx2_support_test_gives_the_scalar_bits() {
        if !has_avx2() {
            return;
        }
        let support2 = 0.026f64 * 0.026;
        // Set bits per variant (2D, 2D across a seam, 3D, 3D across a seam), over all blocks.
        let mut kept = [0u32; 4];
        for len in 1..=BLOCK {
            let cols: Vec<Vec<f64>> = (0..3).map(|a| column(len, 7 + a + len as u64)).collect();
            let padded = len.div_ceil(LANES) * LANES;
            let block = [&cols[0][..padded], &cols[1][..padded], &cols[2][..padded]];
            for seam in [[0.0; 3], [0.0, -0.03, 0.0], [0.03, 0.0, -0.02]] {
                let test = Inside::new([0.001, -0.002, 0.003], seam, support2);
                let (mut d_scalar, mut d_lanes) = ([0.0; BLOCK], [0.0; BLOCK]);
                let pairs = [
                    (test.scalar::<2, false>(block, len, &mut d_scalar), unsafe {
                        test.lanes::<2, false>(block, len, &mut d_lanes)
                    }),
                    (test.scalar::<2, true>(block, len, &mut d_scalar), unsafe {
                        test.lanes::<2, true>(block, len, &mut d_lanes)
                    }),
                    (test.scalar::<3, false>(block, len, &mut d_scalar), unsafe {
                        test.lanes::<3, false>(block, len, &mut d_lanes)
                    }),
                    (test.scalar::<3, true>(block, len, &mut d_scalar), unsafe {
                        test.lanes::<3, true>(block, len, &mut d_lanes)
                    }),
                ];
                for (v, (scalar, lanes)) in pairs.into_iter().enumerate() {
                    assert_eq!(scalar, lanes, "len {len}, seam {seam:?}");
                    kept[v] += lanes.count_ones();
                }
                for k in 0..len {
                    assert_eq!(d_scalar[k].to_bits(), d_lanes[k].to_bits());
                }
            }
        }
        // Neither all in nor all out: the bits were tested both ways in every variant.
        let total = 3 * (1..=BLOCK as u32).sum::<u32>();
        assert!(
            kept.iter().all(|&k| k > total / 50 && k < total / 2),
            "{kept:?} of {total}"
        );
    }

    /// The lists (slots, |r|^2 bits) that the scans of the slots `slots` around `test` write,
    /// keeping the slots whose kind bit meets `kinds`: the scalar [`scan_slots`], then
    /// [`Inside::pack_sorted`] (AVX2), then [`Inside::compress_sorted`] where the processor
    /// has AVX-512.
    fn run_lists<D: Dim, const N: usize, const SEAM: bool, const FILTER: bool>(
        cols: &SlotColumns,
        test: Inside,
        slots: Range<usize>,
        kinds: u8,
    ) -> Vec<(Vec<u32>, Vec<u64>)> {
        type Out = (*mut u32, *mut f64);
        #[target_feature(enable = "avx2")]
        unsafe fn packed<const N: usize, const SEAM: bool, const FILTER: bool>(
            test: Inside,
            cols: &SlotColumns,
            slots: Range<usize>,
            out: Out,
            kinds: u8,
        ) -> usize {
            test.pack_sorted::<N, SEAM, FILTER>(cols, slots, out, 0, kinds)
        }
        #[target_feature(enable = "avx2,avx512f,avx512vl,popcnt")]
        unsafe fn compressed<const N: usize, const SEAM: bool, const FILTER: bool>(
            test: Inside,
            cols: &SlotColumns,
            slots: Range<usize>,
            out: Out,
            kinds: u8,
        ) -> usize {
            test.compress_sorted::<N, SEAM, FILTER>(cols, slots, out, 0, kinds)
        }
        let room = slots.len() + WIDE_LANES;
        let mut lists = Vec::new();
        for scan in 0..3 {
            if scan == 2 && !has_avx512() {
                break;
            }
            let (mut index, mut dist2) = (vec![0u32; room], vec![0.0f64; room]);
            let out = (index.as_mut_ptr(), dist2.as_mut_ptr());
            let point = |t: usize| (t as u32, !FILTER || cols.kind_bit[t] & kinds != 0);
            let mut d2 = [0.0; BLOCK];
            let r = slots.clone();
            // SAFETY: AVX2 (and for the last scan AVX-512) was detected; the lists have room
            // for the run and WIDE_LANES more; the columns carry their padding.
            let len = unsafe {
                match scan {
                    0 => scan_slots::<D, SEAM>(cols, test, r, false, &mut d2, out, 0, point),
                    1 => packed::<N, SEAM, FILTER>(test, cols, r, out, kinds),
                    _ => compressed::<N, SEAM, FILTER>(test, cols, r, out, kinds),
                }
            };
            index.truncate(len);
            lists.push((index, dist2[..len].iter().map(|d| d.to_bits()).collect()));
        }
        lists
    }

    #[test]
    fn the_packed_scans_write_the_scalar_scans_lists() {
        if !has_avx2() {
            return;
        }
        use crate::dim::{D2, D3};
        // 90 slots scattered over a few supports, of mixed kinds (fluid about half).
        let n = 90;
        let mut cols = SlotColumns::default();
        for axis in 0..3 {
            cols.coords[axis] = column(n, 21 + axis as u64);
        }
        cols.kind_bit = (0..n)
            .map(|s| 1u8 << [0, 1, 0, 3, 0, 4, 2][s % 7])
            .collect();
        let fluid = 1u8 << (Kind::Fluid as u8);
        let (mut kept, mut tested) = (0, 0);
        // Runs of every length from several starts, the last ones ending at the columns' end
        // (where the kind bits are read one by one).
        for start in [0, 1, 5, 30, 61, 84, 86, 89] {
            for end in start..=n {
                for seam in [[0.0; 3], [0.0, -0.03, 0.01]] {
                    let test = Inside::new([0.001, -0.002, 0.003], seam, 0.026f64 * 0.026);
                    let r = start..end;
                    let variants = match test.across() {
                        false => [
                            run_lists::<D2, 2, false, false>(&cols, test, r.clone(), u8::MAX),
                            run_lists::<D2, 2, false, true>(&cols, test, r.clone(), fluid),
                            run_lists::<D3, 3, false, false>(&cols, test, r.clone(), u8::MAX),
                            run_lists::<D3, 3, false, true>(&cols, test, r, fluid),
                        ],
                        true => [
                            run_lists::<D2, 2, true, false>(&cols, test, r.clone(), u8::MAX),
                            run_lists::<D2, 2, true, true>(&cols, test, r.clone(), fluid),
                            run_lists::<D3, 3, true, false>(&cols, test, r.clone(), u8::MAX),
                            run_lists::<D3, 3, true, true>(&cols, test, r, fluid),
                        ],
                    };
                    for (v, lists) in variants.iter().enumerate() {
                        for other in &lists[1..] {
                            assert_eq!(&lists[0], other, "{start}..{end}, {seam:?}, variant {v}");
                        }
                        kept += lists[0].0.len();
                        tested += end - start;
                    }
                }
            }
        }
        // Some kept and most not: the masks were tested both ways.
        assert!(
            kept > tested / 50 && kept < tested / 2,
            "{kept} of {tested} kept"
        );
    }

    #[test]
    fn a_run_scan_appends_the_kept_slots_inside_the_support_in_order() {
        // 150 slots in 2D (three blocks, the last partial), scattered over a few supports.
        let n = 150;
        let mut cols = SlotColumns::default();
        for axis in 0..2 {
            cols.coords[axis] = column(n, 11 + axis as u64);
        }
        cols.kind_bit = vec![1; n];
        let (centre, support2) = ([0.001, -0.002, 0.0], 0.026f64 * 0.026);
        for (shift, avx2) in [
            (0.0, false),
            (0.0, has_avx2()),
            (-0.03, false),
            (-0.03, has_avx2()),
        ] {
            let (mut index, mut dist2) = (vec![99u32], vec![-1.0]);
            let mut d2 = [0.0; BLOCK];
            // Slots 7..150; keep the even ones.
            let shift = glam::DVec2::new(0.0, shift);
            scan_run::<crate::dim::D2>(
                &cols,
                centre,
                shift,
                7..n,
                support2,
                avx2,
                &mut d2,
                (&mut index, &mut dist2),
                |t| (t as u32, t % 2 == 0),
            );
            let r2 = |t: usize| {
                let (x, y) = (centre[0] - cols.coords[0][t], centre[1] - cols.coords[1][t]);
                let y = if shift.y != 0.0 { y + shift.y } else { y };
                x * x + y * y
            };
            let want: Vec<u32> = (7..n)
                .filter(|&t| r2(t) < support2 && t % 2 == 0)
                .map(|t| t as u32)
                .collect();
            assert!(want.len() > 5 && want.len() < 60, "{} kept", want.len());
            assert_eq!(index[0], 99);
            assert_eq!(index[1..], want[..]);
            let want_d2: Vec<u64> = want.iter().map(|&t| r2(t as usize).to_bits()).collect();
            let got_d2: Vec<u64> = dist2[1..].iter().map(|d| d.to_bits()).collect();
            assert_eq!(got_d2, want_d2);
        }
    }
}
