//! The unordered pairs of a step, each listed once: a point's scan covers the points after it
//! in its own cell and every point of its forward cells ([`CellGrid::forward_cells`]), which
//! halves the candidates tested and the kernel factors evaluated against a scan of all
//! adjacent cells. The pair sums ([`super::pair_sums`]) add each pair's term to both points.
//!
//! A pair is kept when one of its points is fluid: fluid sees every kind, and every other kind
//! sees fluid only ([`Kind::sees`]). Every point scans, whatever its kind, because the fluid
//! point of a pair may lie behind it.

use super::candidates::{
    components, crosses_seam, scan_slots, CandidateScan, Inside, BLOCK, WIDE_LANES,
};
use crate::dim::Dim;
use crate::exec::HALF_CHUNK;
use crate::particles::Kind;
use std::ops::Range;

/// The pairs found from the slots `start .. start + first.len()`, in CSR form by first point.
#[derive(Clone, Debug, Default)]
pub struct HalfChunk<V> {
    pub(super) start: usize,
    /// The point in each slot of the chunk: the first point of its pairs.
    pub(super) first: Vec<u32>,
    pub(super) offsets: Vec<u32>,
    /// The second point of each pair.
    pub(crate) second: Vec<u32>,
    /// f_ij with grad psi_h(r_i - r_j) = (r_i - r_j) f_ij. The scan writes |r_i - r_j|^2 here,
    /// which is then replaced by the factor in place: one array of a float per pair rather
    /// than two, which in a large scene are written back to memory every step.
    pub(crate) factor: Vec<f64>,
    /// The points the chunk's pairs touch lie in `window`: a pair sum accumulates the chunk's
    /// terms over it.
    pub(crate) window: Range<usize>,
    /// The parts of `window` the chunk's pairs touch, as runs `a..b` of offsets from its
    /// start, in increasing order ([`touched_runs`]); a sum leaves the rest of a window
    /// zero, so neither clears nor adds it.
    pub(crate) touched: Vec<Range<usize>>,
    /// Candidates tested.
    pub(super) candidates: usize,
    marks: Vec<bool>,
    /// The slots of every run the chunk's cells scan (sorted builds): a superset of the
    /// points its pairs touch, a few per cell rather than one per pair.
    spans: Vec<(u32, u32)>,
    cells: Vec<(usize, usize, V)>,
    runs: Vec<SlotRun>,
}

/// A run of a cell's forward stencil as slots `a..b`, with the seam shift of its cells.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SlotRun {
    a: usize,
    b: usize,
    seam: [f64; 3],
    /// Whether the run lies across a seam ([`crosses_seam`]).
    across: bool,
}

impl<V> HalfChunk<V> {
    /// Each first point with pairs and the range of its pairs in `second` and `factor`, in
    /// pair order.
    #[inline(always)]
    pub(crate) fn first_points(&self) -> impl Iterator<Item = (usize, Range<usize>)> + '_ {
        self.first.iter().enumerate().filter_map(|(k, &i)| {
            let (a, b) = (self.offsets[k] as usize, self.offsets[k + 1] as usize);
            (a < b).then_some((i as usize, a..b))
        })
    }

    /// `window` as long as the chunk's window and zeroed over its touched runs, ready to
    /// accumulate into. What lies outside the runs is never written or read.
    #[inline(always)]
    pub(crate) fn clear_window<S: Copy + Default>(&self, window: &mut Vec<S>) {
        window.resize(self.window.len(), S::default());
        for run in &self.touched {
            window[run.clone()].fill(S::default());
        }
    }
}

/// Windows up to this long are one run: a 2D chunk's window is hardly longer than the chunk.
const DENSE_WINDOW: usize = 4 * HALF_CHUNK;
/// Points per block of a sparse window's touched runs.
const RUN_BLOCK: usize = 64;

/// The runs of `window` that the points of `first` and `second` fall in, in blocks of
/// [`RUN_BLOCK`] points, merged where adjacent. In 3D the forward stencil reaches a plane of
/// cells ahead in the grid's order, so a chunk's window spans a plane of points (tens of
/// thousands at 10^5 points) of which it touches a few rows: clearing and adding whole windows
/// was most of the memory traffic of the sums there.
///
/// Where the build is sorted (a point's index is its slot) and 3D, `spans` are the slot ranges
/// its cells scanned, which hold every point of `first` and `second`: the blocks they overlap are
/// marked instead, a few per cell rather than one per pair. The runs may then take in blocks
/// that no pair touches; a window is zero there, and adding +0.0 to a sum, which starts at
/// +0.0 and so is never -0.0, changes no bit.
fn touched_runs(
    (first, second): (&[u32], &[u32]),
    spans: Option<&[(u32, u32)]>,
    window: Range<usize>,
    marks: &mut Vec<bool>,
    runs: &mut Vec<Range<usize>>,
) {
    runs.clear();
    let len = window.len();
    if len <= DENSE_WINDOW {
        if len > 0 {
            runs.push(0..len);
        }
        return;
    }
    marks.clear();
    marks.resize(len.div_ceil(RUN_BLOCK), false);
    let lo = window.start;
    if let Some(spans) = spans {
        for &(a, b) in spans {
            // The span's part in the window (a cell's runs can reach past the pairs found).
            let (a, b) = ((a as usize).max(lo), (b as usize).min(window.end));
            if a < b {
                marks[(a - lo) / RUN_BLOCK..=(b - 1 - lo) / RUN_BLOCK].fill(true);
            }
        }
    } else {
        // Two loops: a loop over one slice compiles tighter than over a chain.
        for &p in first {
            marks[(p as usize - lo) / RUN_BLOCK] = true;
        }
        for &p in second {
            marks[(p as usize - lo) / RUN_BLOCK] = true;
        }
    }
    let mut b = 0;
    while b < marks.len() {
        if !marks[b] {
            b += 1;
            continue;
        }
        let start = b;
        while b < marks.len() && marks[b] {
            b += 1;
        }
        runs.push(start * RUN_BLOCK..(b * RUN_BLOCK).min(len));
    }
}

/// `KEEP[k]`: the kinds a point of kind `k` forms a pair with (fluid: all; others: fluid).
fn keep_masks() -> [u8; 5] {
    let fluid = 1u8 << (Kind::Fluid as u8);
    Kind::ALL.map(|k| if k == Kind::Fluid { u8::MAX } else { fluid })
}

impl<D: Dim> CandidateScan<'_, D> {
    /// Lists the pairs found from the slots `slots` into `chunk`.
    pub fn fill_half_chunk(&self, chunk: &mut HalfChunk<D::V>, slots: Range<usize>) {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            // SAFETY: `avx512` is set only where the processor has AVX2 and AVX-512 F and VL.
            return unsafe { self.fill_half_chunk_avx512(chunk, slots) };
        }
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the processor has it.
            return unsafe { self.fill_half_chunk_avx2(chunk, slots) };
        }
        self.fill_half_chunk_sorted_or_not::<false, false>(chunk, slots);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn fill_half_chunk_avx2(&self, chunk: &mut HalfChunk<D::V>, slots: Range<usize>) {
        self.fill_half_chunk_sorted_or_not::<true, false>(chunk, slots);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512vl,popcnt")]
    unsafe fn fill_half_chunk_avx512(&self, chunk: &mut HalfChunk<D::V>, slots: Range<usize>) {
        self.fill_half_chunk_sorted_or_not::<true, true>(chunk, slots);
    }

    /// `AVX2`: compiled for AVX2 (the caller checked [`Self::avx2`]); `AVX512`: and for
    /// AVX-512 F and VL ([`Self::avx512`]).
    #[inline(always)]
    fn fill_half_chunk_sorted_or_not<const AVX2: bool, const AVX512: bool>(
        &self,
        chunk: &mut HalfChunk<D::V>,
        slots: Range<usize>,
    ) {
        if self.columns.sorted() {
            self.fill_half_chunk_portable::<true, AVX2, AVX512>(chunk, slots);
        } else {
            self.fill_half_chunk_portable::<false, AVX2, AVX512>(chunk, slots);
        }
    }

    #[inline(always)]
    fn fill_half_chunk_portable<const SORTED: bool, const AVX2: bool, const AVX512: bool>(
        &self,
        chunk: &mut HalfChunk<D::V>,
        slots: Range<usize>,
    ) {
        let cols = self.columns;
        let keep = keep_masks();
        let cell_start = &self.grid.cell_start[..];
        // A local slice, so that its pointer is not reloaded past the scans' stores. Its
        // unchecked reads below rest on its length: every slot of the grid has an entry.
        let kind_bit = &cols.kind_bit[..];
        assert_eq!(kind_bit.len(), self.pos.len());
        // The growing lists as locals, which the compiler keeps in registers.
        let (mut first, mut offsets) = (
            take_cleared(&mut chunk.first),
            take_cleared(&mut chunk.offsets),
        );
        let (mut second, mut dist2) = (
            take_cleared(&mut chunk.second),
            take_cleared(&mut chunk.factor),
        );
        let mut candidates = 0;
        offsets.push(0);
        let (mut cells, mut runs) = (
            std::mem::take(&mut chunk.cells),
            std::mem::take(&mut chunk.runs),
        );
        // The touched blocks from the cells' runs in 3D. In 2D a chunk's window is mostly one
        // dense run, and where it is not the marks per pair cost as little (a 148,352-point
        // dam break measured level either way).
        let by_spans = SORTED && D::N == 3;
        let mut spans = take_cleared(&mut chunk.spans);
        let mut d2 = [0.0; BLOCK];
        chunk.start = slots.start;
        // Slots are in cell order: a cell's runs are laid out once for all its slots.
        let mut s = slots.start;
        while s < slots.end {
            let cc = self
                .grid
                .cell_coords::<D>(self.pos[cols.point_of::<SORTED>(s)]);
            self.grid.forward_cells::<D>(cc, &mut cells);
            let cell_end = (cell_start[self.grid.linear(cc) + 1] as usize).clamp(s + 1, slots.end);
            runs.clear();
            runs.extend(cells.iter().map(|&(first_cell, end, shift)| {
                let seam = components::<D>(shift);
                SlotRun {
                    a: cell_start[first_cell] as usize,
                    b: cell_start[end] as usize,
                    seam,
                    across: crosses_seam(&seam),
                }
            }));
            // Room for every candidate of a slot's runs.
            let span: usize = runs.iter().map(|r| r.b.saturating_sub(r.a)).sum();
            if by_spans {
                spans.extend(runs.iter().map(|r| (r.a as u32, r.b as u32)));
            }
            for s in s..cell_end {
                let i = cols.point_of::<SORTED>(s);
                first.push(i as u32);
                // A point that is not fluid keeps fluid pairs only: it scans each run from
                // the run's first fluid point to its last, which skips only candidates its
                // kind test would refuse, so the pairs are the same and in the same order.
                let sees_fluid_only = self.kind[i] != Kind::Fluid;
                let mask = keep[self.kind[i] as usize];
                let centre = components::<D>(self.pos[i]);
                // The packed scans write up to WIDE_LANES entries past their last kept one.
                second.reserve(span + WIDE_LANES);
                dist2.reserve(span + WIDE_LANES);
                let out = (second.as_mut_ptr(), dist2.as_mut_ptr());
                let mut len = second.len();
                let kept = |t: usize| {
                    let j = cols.point_of::<SORTED>(t) as u32;
                    // SAFETY: the scans pass slots of the grid's runs, all below the point
                    // count, which is the length of `kind_bit`.
                    (j, unsafe { *kind_bit.get_unchecked(t) } & mask != 0)
                };
                let keep_any = |t: usize| (cols.point_of::<SORTED>(t) as u32, true);
                for (run, r) in runs.iter().enumerate() {
                    // The first run starts with i's own cell: only the points after i.
                    let a = if run == 0 { s + 1 } else { r.a };
                    let (a, b) = if sees_fluid_only && a < r.b {
                        cols.fluid_part(a, r.b)
                    } else {
                        (a, r.b)
                    };
                    candidates += b.saturating_sub(a);
                    let test = Inside::new(centre, r.seam, self.support2)
                        .storing_every_group(self.every_group);
                    // SAFETY: `span` entries are reserved past the lists' (equal) lengths, the
                    // runs' slots together no more, and `avx2` is set only where the processor
                    // has it.
                    macro_rules! scan {
                        ($seam:literal, $kept:expr) => {
                            unsafe {
                                scan_slots::<D, $seam>(
                                    cols,
                                    test,
                                    a..b,
                                    AVX2,
                                    &mut d2,
                                    out,
                                    len,
                                    $kept,
                                )
                            }
                        };
                    }
                    // The packed scans, by dimension, seam and kind test.
                    // SAFETY: as above, with WIDE_LANES entries more reserved; the columns
                    // carry LANES padding entries past the last slot.
                    #[cfg(target_arch = "x86_64")]
                    macro_rules! packed {
                        ($scan:ident) => {
                            unsafe {
                                match (D::N, r.across, sees_fluid_only) {
                                    (2, false, false) => {
                                        test.$scan::<2, false, false>(cols, a..b, out, len, mask)
                                    }
                                    (2, false, true) => {
                                        test.$scan::<2, false, true>(cols, a..b, out, len, mask)
                                    }
                                    (2, true, false) => {
                                        test.$scan::<2, true, false>(cols, a..b, out, len, mask)
                                    }
                                    (2, true, true) => {
                                        test.$scan::<2, true, true>(cols, a..b, out, len, mask)
                                    }
                                    (_, false, false) => {
                                        test.$scan::<3, false, false>(cols, a..b, out, len, mask)
                                    }
                                    (_, false, true) => {
                                        test.$scan::<3, false, true>(cols, a..b, out, len, mask)
                                    }
                                    (_, true, false) => {
                                        test.$scan::<3, true, false>(cols, a..b, out, len, mask)
                                    }
                                    (_, true, true) => {
                                        test.$scan::<3, true, true>(cols, a..b, out, len, mask)
                                    }
                                }
                            }
                        };
                    }
                    #[cfg(target_arch = "x86_64")]
                    if AVX512 && SORTED {
                        len = packed!(compress_sorted);
                        continue;
                    }
                    // In 2D about three candidates in ten are kept, and packing each group
                    // beats a loop over the kept bits. In 3D the loop over the bits pays on a
                    // lattice, whose bits the branch predictor learns, and packing pays on a
                    // flow that has moved, whose bits it cannot: the simulation measures which
                    // (`every_group`).
                    #[cfg(target_arch = "x86_64")]
                    if AVX2 && SORTED && (D::N == 2 || self.every_group) {
                        len = packed!(pack_sorted);
                        continue;
                    }
                    // A fluid point keeps every kind: its scan skips the kind test.
                    len = match (r.across, sees_fluid_only) {
                        (true, true) => scan!(true, kept),
                        (true, false) => scan!(true, keep_any),
                        (false, true) => scan!(false, kept),
                        (false, false) => scan!(false, keep_any),
                    };
                }
                // SAFETY: the scans wrote every entry up to `len`.
                unsafe {
                    second.set_len(len);
                    dist2.set_len(len);
                }
                offsets.push(len as u32);
            }
            s = cell_end;
        }
        // Each list reduced on its own: a fold over one slice vectorises, over a chain not.
        let bounds = |v: &[u32]| {
            v.iter()
                .fold((u32::MAX, 0u32), |(lo, hi), &p| (lo.min(p), hi.max(p)))
        };
        let ((lo_f, hi_f), (lo_s, hi_s)) = (bounds(&first), bounds(&second));
        chunk.window = if first.is_empty() && second.is_empty() {
            0..0
        } else {
            lo_f.min(lo_s) as usize..hi_f.max(hi_s) as usize + 1
        };
        touched_runs(
            (&first, &second),
            by_spans.then_some(&spans[..]),
            chunk.window.clone(),
            &mut chunk.marks,
            &mut chunk.touched,
        );
        (chunk.cells, chunk.runs, chunk.spans) = (cells, runs, spans);
        chunk.candidates = candidates;
        self.kernel.grad_factors_in_place(&mut dist2);
        (chunk.first, chunk.offsets, chunk.second, chunk.factor) = (first, offsets, second, dist2);
    }
}

/// `v`, emptied, leaving an empty vector in its place.
fn take_cleared<T>(v: &mut Vec<T>) -> Vec<T> {
    let mut v = std::mem::take(v);
    v.clear();
    v
}
