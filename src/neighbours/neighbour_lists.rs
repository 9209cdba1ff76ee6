//! The neighbour lists of a step: the half lists (each unordered pair once) that the pair sums
//! of (3.9) and (3.11) read, and the directed per-point lists, built on first use, for sums
//! taken from each point's side. A pair stores its neighbour and the kernel-gradient factor
//! f_ij (grad psi_h(r_ij) = r_ij f_ij, [`Kernel::grad_factor`]); r_ij is taken again from
//! the positions when a sum reads the pair: 12 bytes a pair instead of 4 + 8n.

use super::candidates::{listed_masks, seen_masks, CandidateScan, NeighbourChunk, SlotColumns};
use super::cell_grid::CellGrid;
use super::half_pairs::HalfChunk;
use crate::dim::{Dim, Vector};
use crate::exec::{fill_with, min_len, HALF_CHUNK, INLINE_BELOW_CHUNKS, LIST_CHUNK, SMALL_CHUNKS};
use crate::kernel::Kernel;
use crate::particles::Kind;
use crate::simd::{has_avx2, has_avx512};
use rayon::prelude::*;
use std::sync::{Mutex, OnceLock};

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
/// a period, so a shift applies exactly when the plain difference exceeds half a period, and
/// the shift (zero on open axes and away from a seam) is added as the build adds it.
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

    /// Half the period and the period of `axis` (infinite and zero on an open axis).
    #[inline(always)]
    pub fn axis(&self, axis: usize) -> (f64, f64) {
        (self.half[axis], self.len[axis])
    }

    /// `d` by the minimum image.
    #[inline(always)]
    pub fn apply<D: Dim>(&self, mut d: D::V) -> D::V {
        for axis in 0..D::N {
            let (x, half, len) = (d.comp(axis), self.half[axis], self.len[axis]);
            // Selected, not branched on: x + 0.0 on an open axis, as the build adds its zero shift.
            let shift = if x > half {
                -len
            } else if x < -half {
                len
            } else {
                0.0
            };
            d.set_comp(axis, x + shift);
        }
        d
    }
}

/// The neighbours of a step in two forms. The half lists ([`HalfChunk`]) hold each unordered
/// pair once and feed the symmetric pair sums ([`NeighbourLists::pair_sums`]); they are built
/// every step. The directed lists hold, per point, every neighbour its kind sees, in cell
/// order, for sums that read a point's pairs from its side ([`NeighbourLists::par_for_each_point`],
/// [`NeighbourLists::count`]); they are built from the same grid on first use after a build.
#[derive(Debug)]
pub struct NeighbourLists<D: Dim> {
    /// Points per chunk of the directed lists and of a pair sum's output.
    pub chunk_size: usize,
    /// Whether a scene of more than [`INLINE_BELOW_CHUNKS`] and at most [`SMALL_CHUNKS`]
    /// chunks splits its loops into tasks (the same results either way).
    pub split_small: bool,
    /// Whether a 3D AVX2 or AVX-512 build stores every group of candidates rather than
    /// branching on an empty group or a kept candidate (the same lists either way; the
    /// simulation measures which is faster).
    pub every_group: bool,
    pub(crate) half: Vec<HalfChunk<D::V>>,
    /// The minimum image of the last build's grid.
    pub(crate) image: MinimumImage,
    /// The positions the lists were built from: the board moves its points between the
    /// momentum and the continuity sums, which both see r_ij at time t.
    pub(crate) pos: Vec<D::V>,
    columns: SlotColumns,
    /// What a directed build reads: the grid's layout, the kinds, the kernel, dynamic walls.
    grid: CellGrid,
    kind: Vec<Kind>,
    kernel: Option<Kernel<D>>,
    dynamic_walls: bool,
    directed: OnceLock<Vec<NeighbourChunk<D::V>>>,
    /// The storage of the previous directed lists, reused by the next directed build.
    spare: Mutex<Vec<NeighbourChunk<D::V>>>,
}

impl<D: Dim> Default for NeighbourLists<D> {
    fn default() -> Self {
        Self {
            chunk_size: LIST_CHUNK,
            split_small: false,
            every_group: false,
            half: Vec::new(),
            image: MinimumImage::default(),
            pos: Vec::new(),
            columns: SlotColumns::default(),
            grid: CellGrid::default(),
            kind: Vec::new(),
            kernel: None,
            dynamic_walls: false,
            directed: OnceLock::new(),
            spare: Mutex::new(Vec::new()),
        }
    }
}

impl<D: Dim> NeighbourLists<D> {
    /// Directed pairs listed (a pair counts once for each point that lists the other).
    pub fn pair_count(&self) -> usize {
        let listed = listed_masks(self.dynamic_walls);
        let kind = |p: u32| self.kind[p as usize] as usize;
        let lists = |a: u32, b: u32| usize::from(listed[kind(a)] & (1 << kind(b)) != 0);
        let chunk_count = |c: &HalfChunk<D::V>| -> usize {
            let mut n = 0;
            for (k, &i) in c.first.iter().enumerate() {
                let pairs = &c.second[c.offsets[k] as usize..c.offsets[k + 1] as usize];
                n += pairs
                    .iter()
                    .map(|&j| lists(i, j) + lists(j, i))
                    .sum::<usize>();
            }
            n
        };
        self.half.iter().map(chunk_count).sum()
    }

    /// Candidates the last build of the half lists tested.
    pub fn candidate_count(&self) -> usize {
        self.half.iter().map(|c| c.candidates).sum()
    }

    /// Number of neighbours listed for point `i` (0 for kinds that need none).
    pub fn count(&self, i: usize) -> usize {
        let chunk = &self.directed()[i / self.chunk_size];
        let k = i % self.chunk_size;
        (chunk.offsets[k + 1] - chunk.offsets[k]) as usize
    }

    /// Whether a loop over `n` points runs as one task on the calling thread: a scene of one
    /// chunk ([`INLINE_BELOW_CHUNKS`]), or a small one that does not split
    /// ([`Self::split_small`]).
    #[inline]
    pub(crate) fn inline_below(&self, n: usize) -> bool {
        n <= self.chunk_size * INLINE_BELOW_CHUNKS || (!self.split_small && self.is_small(n))
    }

    /// Whether a scene of `n` points chooses whether to split ([`crate::exec::SplitChoice`]).
    #[inline]
    pub(crate) fn is_small(&self, n: usize) -> bool {
        n > self.chunk_size * INLINE_BELOW_CHUNKS && n <= self.chunk_size * SMALL_CHUNKS
    }

    /// The directed lists of the last build, built now if this is their first use.
    fn directed(&self) -> &[NeighbourChunk<D::V>] {
        self.directed.get_or_init(|| {
            let mut chunks =
                std::mem::take(&mut *self.spare.lock().unwrap_or_else(|e| e.into_inner()));
            self.build_directed(&mut chunks);
            chunks
        })
    }
}

impl<D: Dim> NeighbourLists<D> {
    /// Calls `f(i, &mut out[i], pairs of i)` for every point, one task per group of chunks:
    /// each point's sum runs over its neighbours in list order whatever the number of threads
    /// (sums over them are bitwise reproducible so). r_ij is that of the positions the lists
    /// were built from.
    #[inline]
    pub fn par_for_each_point<T: Send>(
        &self,
        out: &mut [T],
        f: impl Fn(usize, &mut T, Pairs<'_, D>) + Sync + Send,
    ) {
        let pos = &self.pos[..];
        let chunks = self.directed();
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
                .zip(chunks)
                .for_each(per_chunk);
        } else {
            out.par_chunks_mut(self.chunk_size)
                .zip(chunks.par_iter())
                .with_min_len(min_len(1))
                .for_each(per_chunk);
        }
    }

    /// Builds the half lists of every point. `order` maps the grid's sorted slots to point
    /// indices (see [`CellGrid::sort`]); `None` when the arrays are already sorted. The
    /// directed lists are built on first use.
    pub fn build(
        &mut self,
        grid: &CellGrid,
        order: Option<&[u32]>,
        pos: &[D::V],
        kind: &[Kind],
        kernel: &Kernel<D>,
        dynamic_walls: bool,
    ) {
        let n = pos.len();
        self.image = MinimumImage::of_grid(grid);
        fill_with(&mut self.pos, n, |i| pos[i]);
        self.kind.clear();
        self.kind.extend_from_slice(kind);
        self.grid.copy_layout_from(grid);
        self.kernel = Some(*kernel);
        self.dynamic_walls = dynamic_walls;
        if let Some(old) = self.directed.take() {
            *self.spare.get_mut().unwrap_or_else(|e| e.into_inner()) = old;
        }
        self.columns.fill::<D>(pos, kind, order);
        let mut half = std::mem::take(&mut self.half);
        half.resize_with(n.div_ceil(HALF_CHUNK), HalfChunk::default);
        let scan = self.scan(kernel);
        let build_chunk = |(c, chunk): (usize, &mut HalfChunk<D::V>)| {
            let start = c * HALF_CHUNK;
            scan.fill_half_chunk(chunk, start..(start + HALF_CHUNK).min(n));
        };
        for_each_chunk(self.inline_below(n), &mut half, build_chunk);
        self.half = half;
    }

    /// The candidate scan over the last build's grid, columns and points.
    fn scan<'a>(&'a self, kernel: &'a Kernel<D>) -> CandidateScan<'a, D> {
        CandidateScan {
            grid: &self.grid,
            columns: &self.columns,
            pos: &self.pos,
            kind: &self.kind,
            kernel,
            dynamic_walls: self.dynamic_walls,
            support2: kernel.support() * kernel.support(),
            seen: seen_masks(),
            avx2: has_avx2() && widest_build() >= 1,
            avx512: has_avx512() && widest_build() >= 2,
            every_group: self.every_group,
        }
    }

    /// Lists the neighbours of every point whose kind needs them into `chunks`. A point's
    /// neighbours are listed cell by cell in the grid's order, each cell's in slot order: the
    /// same lists as a test of every candidate in turn (the scan, [`CandidateScan`], only tests
    /// them several at a time).
    fn build_directed(&self, chunks: &mut Vec<NeighbourChunk<D::V>>) {
        let n = self.pos.len();
        chunks.resize_with(n.div_ceil(self.chunk_size), NeighbourChunk::default);
        let Some(kernel) = self.kernel.as_ref() else {
            return;
        };
        let scan = self.scan(kernel);
        let chunk_size = self.chunk_size;
        let build_chunk = |(c, chunk): (usize, &mut NeighbourChunk<D::V>)| {
            let start = c * chunk_size;
            scan.fill_chunk(chunk, start..(start + chunk_size).min(n));
        };
        for_each_chunk(self.inline_below(n), chunks, build_chunk);
    }
}

#[cfg(test)]
thread_local! {
    /// The widest list build a test lets this thread's builds use: 0 portable, 1 AVX2, 2
    /// AVX-512 (where the processor has them).
    static WIDEST_BUILD: std::cell::Cell<u8> = const { std::cell::Cell::new(2) };
}

/// The widest list build allowed: all that the processor has, except in a test that narrows
/// it ([`with_widest_build`]).
#[inline(always)]
fn widest_build() -> u8 {
    #[cfg(test)]
    return WIDEST_BUILD.with(std::cell::Cell::get);
    #[cfg(not(test))]
    2
}

/// Runs `f` with this thread's list builds narrowed to `widest` (0 portable, 1 AVX2, 2
/// AVX-512).
#[cfg(test)]
pub(crate) fn with_widest_build<T>(widest: u8, f: impl FnOnce() -> T) -> T {
    let before = WIDEST_BUILD.with(|w| w.replace(widest));
    let out = f();
    WIDEST_BUILD.with(|w| w.set(before));
    out
}

#[cfg(test)]
impl<D: Dim> NeighbourLists<D> {
    /// Every entry of the half lists, with each factor's bits: equal for two builds exactly
    /// when they listed the same pairs in the same order with the same factors.
    pub(crate) fn half_entries(&self) -> Vec<u64> {
        let mut out = Vec::new();
        for c in &self.half {
            out.extend([c.start as u64, c.window.start as u64, c.window.end as u64]);
            out.extend(c.first.iter().map(|&p| u64::from(p)));
            out.extend(c.offsets.iter().map(|&p| u64::from(p)));
            out.extend(c.second.iter().map(|&p| u64::from(p)));
            out.extend(c.factor.iter().map(|f| f.to_bits()));
        }
        out
    }
}

/// Calls `f((c, &mut chunks[c]))` for every chunk, on the calling thread if `inline`, else one
/// rayon task per chunk.
fn for_each_chunk<C: Send>(
    inline: bool,
    chunks: &mut [C],
    f: impl Fn((usize, &mut C)) + Sync + Send,
) {
    if inline {
        chunks.iter_mut().enumerate().for_each(f);
    } else {
        chunks
            .par_iter_mut()
            .with_min_len(min_len(1))
            .enumerate()
            .for_each(f);
    }
}
