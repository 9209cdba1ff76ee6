//! The candidate test of the list build: every point of the adjacent cells is a candidate, and
//! a pair is kept when it lies inside the support, is not the point itself and is of a kind the
//! point sees. The distance test runs on coordinate columns in slot (cell) order, 64
//! candidates at a time into a bit mask, which the compiler vectorises (with AVX2 where the
//! processor has it, detected at run time; the result is the same bit for bit, as each lane
//! does the scalar operations in the scalar order).

use super::cell_grid::CellGrid;
use super::fill_with;
use super::neighbour_lists::NeighbourChunk;
use crate::dim::{Dim, Vector};
use crate::kernel::Kernel;
use crate::particles::Kind;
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

    /// Fills the columns from `pos` and `kind`, read through `order` (slot -> point) if given.
    pub fn fill<D: Dim>(&mut self, pos: &[D::V], kind: &[Kind], order: Option<&[u32]>) {
        self.index.clear();
        if let Some(order) = order {
            self.index.extend_from_slice(order);
        }
        let point = |slot: usize| match order {
            Some(order) => order[slot] as usize,
            None => slot,
        };
        let n = pos.len();
        for (axis, col) in self.coords.iter_mut().enumerate() {
            col.clear();
            if axis < D::N {
                fill_with(col, n, |s| pos[point(s)].comp(axis));
                // Infinitely far: a padding lane is never inside.
                col.extend([f64::INFINITY; LANES]);
            }
        }
        fill_with(&mut self.kind_bit, n, |s| 1u8 << (kind[point(s)] as u8));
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
        chunk.grad_factor.clear();
        chunk
            .grad_factor
            .extend(chunk.dist2.iter().map(|&d2| self.kernel.grad_factor(d2)));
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
            scan_run::<D>(cols, centre, shift, a..b, self.support2, d2, |slot, r2| {
                let j = cols.point(slot);
                if cols.kind_bit[slot] & seen != 0 && j != i {
                    chunk.index.push(j as u32);
                    chunk.dist2.push(r2);
                }
            });
        }
    }
}

/// Calls `keep(slot, |r_ij|^2)` for every slot of `slots` inside the support of the point at
/// `centre`, in slot order; `shift` is the seam shift of the run's cells ([`CellGrid::adjacent_cells`]).
/// `d2` is scratch for one mask.
#[inline(always)]
pub(super) fn scan_run<D: Dim>(
    cols: &SlotColumns,
    centre: [f64; 3],
    shift: D::V,
    slots: Range<usize>,
    support2: f64,
    d2: &mut [f64; BLOCK],
    mut keep: impl FnMut(usize, f64),
) {
    // r_ij = (r_i - r_j) + shift, axis by axis.
    let seam = components::<D>(shift);
    let (mut s, b) = (slots.start, slots.end);
    while s < b {
        let len = (b - s).min(BLOCK);
        let c = &cols.coords;
        // A 2D build has no third column; its lanes read the first and are not used.
        let z = if D::N == 3 { &c[2] } else { &c[0] };
        let padded = s + len.div_ceil(LANES) * LANES;
        let block = [&c[0][s..padded], &c[1][s..padded], &z[s..padded]];
        // Without a seam the shift is not added: (c - x) + 0.0 differs from c - x only in the
        // sign of a zero, which squaring removes, so |r|^2 has the same bits.
        let across = seam != [0.0; 3];
        let mut bits = match (D::N, across) {
            (2, false) => inside_n::<2, false>(centre, seam, block, len, support2, d2),
            (2, true) => inside_n::<2, true>(centre, seam, block, len, support2, d2),
            (_, false) => inside_n::<3, false>(centre, seam, block, len, support2, d2),
            (_, true) => inside_n::<3, true>(centre, seam, block, len, support2, d2),
        };
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            keep(s + k, d2[k]);
        }
        s += len;
    }
}

/// The components of `v`, zero past `D::N`, built whole (no per-axis stores to reload).
#[inline(always)]
pub(super) fn components<D: Dim>(v: D::V) -> [f64; 3] {
    let z = if D::N == 3 { v.comp(2) } else { 0.0 };
    [v.comp(0), v.comp(1), z]
}

/// |r|^2 = x*x + y*y (+ z*z) summed left to right, as [`Vector::length_squared`] does.
#[inline(always)]
fn inside_n<const N: usize, const SEAM: bool>(
    centre: [f64; 3],
    seam: [f64; 3],
    cols: [&[f64]; 3],
    len: usize,
    support2: f64,
    d2: &mut [f64; BLOCK],
) -> u64 {
    let mut bits = 0u64;
    // Whole groups of LANES, reading past `len` into the next cells (or the padding) so that
    // no scalar remainder loop runs; the bits past `len` are cleared below.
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
    if len < BLOCK {
        bits &= (1u64 << len) - 1;
    }
    bits
}
