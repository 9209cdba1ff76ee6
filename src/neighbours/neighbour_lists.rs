//! Per-point neighbour lists, built once per step and read by both the continuity (3.9) and the
//! momentum (3.11) sums. A pair stores its neighbour and the kernel-gradient factor
//! f_ij (grad psi_h(r_ij) = r_ij f_ij, [`CubicSpline::grad_factor`]); r_ij is taken again from
//! the positions when a sum reads the pair: 12 bytes a pair instead of 4 + 8n.

use super::candidates::{has_avx2, seen_masks, CandidateScan, SlotColumns};
use super::cell_grid::CellGrid;
use crate::dim::{Dim, Vector};
use crate::kernel::CubicSpline;
use crate::particles::Kind;
use rayon::prelude::*;

/// Below this many chunks a loop runs on the calling thread: a few thousand points (the 2D
/// scenes have about a thousand) gain less from splitting than a rayon call costs. Above it
/// every chunk is a task of its own, so that the last one to finish keeps the other threads
/// waiting for no more than one chunk (a few tenths of a millisecond in 3D).
pub const INLINE_BELOW_CHUNKS: usize = 4;

/// Neighbours of the points `start .. start + offsets.len() - 1`, in CSR form.
#[derive(Clone, Debug, Default)]
pub struct NeighbourChunk<V> {
    pub start: usize,
    pub offsets: Vec<u32>,
    pub index: Vec<u32>,
    /// f_ij with grad psi_h(r_i - r_j) = (r_i - r_j) f_ij, of each listed pair.
    pub grad_factor: Vec<f64>,
    /// Scratch of the build: |r_ij|^2 of the kept pairs of the chunk.
    pub(super) dist2: Vec<f64>,
    /// Candidates the build tested for the chunk's points.
    pub(super) candidates: usize,
    /// Scratch of the build: the adjacent cell runs of the current cell.
    pub(super) cells: Vec<(usize, usize, V)>,
}

impl<V> NeighbourChunk<V> {
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbour indices and gradient factors of local point `k` (global `start + k`).
    #[inline(always)]
    pub fn of(&self, k: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.offsets[k] as usize, self.offsets[k + 1] as usize);
        (&self.index[a..b], &self.grad_factor[a..b])
    }
}

/// One listed pair as a sum reads it: the neighbour, r_ij = r_i - r_j (minimum image) and
/// grad psi_h(r_ij).
#[derive(Clone, Copy, Debug)]
pub struct Pair<V> {
    pub j: usize,
    pub r: V,
    pub grad: V,
}

/// The pairs of one point, in list order.
pub struct Pairs<'a, D: Dim> {
    index: std::slice::Iter<'a, u32>,
    factor: std::slice::Iter<'a, f64>,
    pos: &'a [D::V],
    pi: D::V,
    image: MinimumImage,
}

impl<D: Dim> Iterator for Pairs<'_, D> {
    type Item = Pair<D::V>;

    #[inline(always)]
    fn next(&mut self) -> Option<Pair<D::V>> {
        let j = *self.index.next()? as usize;
        let f = *self.factor.next()?;
        let r = self.image.apply::<D>(self.pi - self.pos[j]);
        Some(Pair { j, r, grad: r * f })
    }
}

/// The minimum-image convention along the periodic axes of a grid.
///
/// For a listed pair it gives bitwise the r_ij the build measured, `(r_i - r_j) + shift` with
/// the seam shift of the neighbour's cell: a listed pair is closer than 2h, less than a third of
/// a period, so a shift applies exactly when the plain difference exceeds half a period (and
/// `x - L` is `x + (-L)`; a zero shift can only flip the sign of a zero component, which no sum
/// sees).
#[derive(Clone, Copy, Debug)]
pub struct MinimumImage {
    len: [f64; 3],
    /// Half the period; infinite on open axes, which are never shifted.
    half: [f64; 3],
}

impl Default for MinimumImage {
    fn default() -> Self {
        Self {
            len: [0.0; 3],
            half: [f64::INFINITY; 3],
        }
    }
}

impl MinimumImage {
    pub fn of_grid(grid: &CellGrid) -> Self {
        let mut image = Self::default();
        for (axis, len) in grid.periodic_len.iter().enumerate() {
            if let Some(len) = *len {
                image.len[axis] = len;
                image.half[axis] = 0.5 * len;
            }
        }
        image
    }

    /// `d` by the minimum image. The test of whether an axis is periodic is the same for every
    /// pair, and a pair across the seam is rare, so both branches predict well.
    #[inline(always)]
    pub fn apply<D: Dim>(&self, mut d: D::V) -> D::V {
        for axis in 0..D::N {
            let half = self.half[axis];
            if half < f64::INFINITY {
                let x = d.comp(axis);
                if x > half {
                    d.set_comp(axis, x - self.len[axis]);
                } else if x < -half {
                    d.set_comp(axis, x + self.len[axis]);
                }
            }
        }
        d
    }
}

/// Fixed-size chunks of consecutive points; each chunk is built and read by one task, so every
/// sum runs over its neighbours in cell order whatever the number of threads.
#[derive(Clone, Debug)]
pub struct NeighbourLists<D: Dim> {
    pub chunk_size: usize,
    pub chunks: Vec<NeighbourChunk<D::V>>,
    /// The minimum image of the last build's grid.
    image: MinimumImage,
    /// The positions the lists were built from: the board moves its points between the
    /// momentum and the continuity sums, which both see r_ij at time t.
    pos: Vec<D::V>,
    columns: SlotColumns,
}

impl<D: Dim> Default for NeighbourLists<D> {
    fn default() -> Self {
        Self {
            chunk_size: 512,
            chunks: Vec::new(),
            image: MinimumImage::default(),
            pos: Vec::new(),
            columns: SlotColumns::default(),
        }
    }
}

impl<D: Dim> NeighbourLists<D> {
    pub fn pair_count(&self) -> usize {
        self.chunks.iter().map(|c| c.index.len()).sum()
    }

    /// Candidates the last build tested (points of the adjacent cells of every listed point).
    pub fn candidate_count(&self) -> usize {
        self.chunks.iter().map(|c| c.candidates).sum()
    }

    /// Number of neighbours listed for point `i` (0 for kinds that need none).
    pub fn count(&self, i: usize) -> usize {
        let chunk = &self.chunks[i / self.chunk_size];
        let k = i % self.chunk_size;
        (chunk.offsets[k + 1] - chunk.offsets[k]) as usize
    }

    /// Whether a loop over `n` points runs as one task on the calling thread: a scene this small
    /// (a 2D slice of about a thousand points) gains nothing from splitting, and a rayon call
    /// from outside the pool would cost a wake-up of its threads.
    #[inline]
    fn inline_below(&self, n: usize) -> bool {
        n <= self.chunk_size * INLINE_BELOW_CHUNKS
    }
}

impl<D: Dim> NeighbourLists<D> {
    /// Calls `f(i, &mut out[i], pairs of i)` for every point, one task per group of chunks:
    /// each point's sum runs over its neighbours in list order whatever the number of threads
    /// (the pair sums (3.9) and (3.11) are bitwise reproducible so). r_ij is that of the
    /// positions the lists were built from.
    #[inline]
    pub fn par_for_each_point<T: Send>(
        &self,
        out: &mut [T],
        f: impl Fn(usize, &mut T, Pairs<'_, D>) + Sync + Send,
    ) {
        let pos = &self.pos[..];
        let per_chunk = |(out, chunk): (&mut [T], &NeighbourChunk<D::V>)| {
            for (k, slot) in out.iter_mut().enumerate() {
                let (js, factors) = chunk.of(k);
                let i = chunk.start + k;
                let pairs = Pairs {
                    index: js.iter(),
                    factor: factors.iter(),
                    pos,
                    pi: pos[i],
                    image: self.image,
                };
                f(i, slot, pairs);
            }
        };
        if self.inline_below(out.len()) {
            out.chunks_mut(self.chunk_size)
                .zip(&self.chunks)
                .for_each(per_chunk);
        } else {
            out.par_chunks_mut(self.chunk_size)
                .zip(self.chunks.par_iter())
                .with_min_len(super::min_len(1))
                .for_each(per_chunk);
        }
    }

    /// Builds lists for every point whose kind needs them. `order` maps the grid's sorted slots
    /// to point indices (see [`CellGrid::sort`]); `None` when the arrays are already sorted.
    ///
    /// A point's neighbours are listed cell by cell in the grid's order, each cell's in slot
    /// order: the same lists as a test of every candidate in turn (the scan,
    /// [`CandidateScan`], only tests them several at a time).
    pub fn build(
        &mut self,
        grid: &CellGrid,
        order: Option<&[u32]>,
        pos: &[D::V],
        kind: &[Kind],
        kernel: &CubicSpline<D>,
        dynamic_walls: bool,
    ) {
        let n = pos.len();
        self.image = MinimumImage::of_grid(grid);
        self.pos.clear();
        self.pos
            .par_extend(pos.par_iter().with_min_len(super::min_len(4096)).copied());

        self.columns.fill::<D>(pos, kind, order);
        let nchunks = n.div_ceil(self.chunk_size);
        self.chunks.resize_with(nchunks, NeighbourChunk::default);
        let chunk_size = self.chunk_size;
        let scan = CandidateScan {
            grid,
            columns: &self.columns,
            pos,
            kind,
            kernel,
            dynamic_walls,
            support2: kernel.support() * kernel.support(),
            seen: seen_masks(),
            avx2: has_avx2(),
        };
        let build_chunk = |(c, chunk): (usize, &mut NeighbourChunk<D::V>)| {
            let start = c * chunk_size;
            let end = (start + chunk_size).min(n);
            scan.fill_chunk(chunk, start..end);
        };
        if self.inline_below(n) {
            self.chunks.iter_mut().enumerate().for_each(build_chunk);
        } else {
            self.chunks
                .par_iter_mut()
                .with_min_len(super::min_len(1))
                .enumerate()
                .for_each(build_chunk);
        }
    }
}
