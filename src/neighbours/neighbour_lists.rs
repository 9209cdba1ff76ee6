//! Per-point neighbour lists with the kernel gradient of each pair, built once per step and
//! read by both the continuity (3.9) and the momentum (3.11) sums.

use super::cell_grid::CellGrid;
use crate::dim::Dim;
use crate::kernel::CubicSpline;
use crate::particles::Kind;
use rayon::prelude::*;

/// Chunks per parallel task at least: below a few thousand points splitting costs more than it
/// saves (the 2D scenes have about a thousand).
pub const MIN_CHUNKS_PER_TASK: usize = 4;

/// Neighbours of the points `start .. start + offsets.len() - 1`, in CSR form.
#[derive(Clone, Debug, Default)]
pub struct NeighbourChunk<V> {
    pub start: usize,
    pub offsets: Vec<u32>,
    pub index: Vec<u32>,
    /// grad psi_h(r_i - r_j) of each listed pair.
    pub grad: Vec<V>,
}

impl<V: Copy> NeighbourChunk<V> {
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbour indices and gradients of local point `k` (global `start + k`).
    #[inline(always)]
    pub fn of(&self, k: usize) -> (&[u32], &[V]) {
        let (a, b) = (self.offsets[k] as usize, self.offsets[k + 1] as usize);
        (&self.index[a..b], &self.grad[a..b])
    }
}

/// Fixed-size chunks of consecutive points; each chunk is built and read by one task, so every
/// sum runs over its neighbours in cell order whatever the number of threads.
#[derive(Clone, Debug)]
pub struct NeighbourLists<V> {
    pub chunk_size: usize,
    pub chunks: Vec<NeighbourChunk<V>>,
}

impl<V: Copy + Default> Default for NeighbourLists<V> {
    fn default() -> Self {
        Self {
            chunk_size: 512,
            chunks: Vec::new(),
        }
    }
}

impl<V> NeighbourLists<V> {
    pub fn pair_count(&self) -> usize {
        self.chunks.iter().map(|c| c.index.len()).sum()
    }

    /// Number of neighbours listed for point `i` (0 for kinds that need none).
    pub fn count(&self, i: usize) -> usize {
        let chunk = &self.chunks[i / self.chunk_size];
        let k = i % self.chunk_size;
        (chunk.offsets[k + 1] - chunk.offsets[k]) as usize
    }
}

impl<V: Copy + Sync> NeighbourLists<V> {
    /// Calls `f(i, &mut out[i], neighbours of i, their gradients)` for every point, one task per
    /// group of chunks: each point's sum runs over its neighbours in list order whatever the
    /// number of threads (the pair sums (3.9) and (3.11) are bitwise reproducible so).
    #[inline]
    pub fn par_for_each_point<T: Send>(
        &self,
        out: &mut [T],
        f: impl Fn(usize, &mut T, &[u32], &[V]) + Sync + Send,
    ) {
        out.par_chunks_mut(self.chunk_size)
            .zip(self.chunks.par_iter())
            .with_min_len(super::min_len(MIN_CHUNKS_PER_TASK))
            .for_each(|(out, chunk)| {
                for (k, slot) in out.iter_mut().enumerate() {
                    let (js, grads) = chunk.of(k);
                    f(chunk.start + k, slot, js, grads);
                }
            });
    }
}

/// `SEEN[k]` has bit `l` set when a point of kind `k` sums its interaction with kind `l`
/// ([`Kind::sees`]), so the candidate test below needs no branch on the kinds.
fn seen_masks() -> [u8; 5] {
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

impl<V: crate::dim::Vector> NeighbourLists<V> {
    /// Builds lists for every point whose kind needs them. `order` maps the grid's sorted slots
    /// to point indices (see [`CellGrid::sort`]); `None` when the arrays are already sorted.
    ///
    /// Each candidate's index and r_ij are written unconditionally to a scratch row that grows
    /// by one only if the pair is kept (inside the support, not the point itself, a kind it
    /// sees): a data-dependent branch here would be mispredicted for about a third of the
    /// candidates. The kernel gradients are then evaluated over the kept pairs. Lists, their
    /// order and every value are those of a test-and-push loop.
    pub fn build<D: Dim<V = V>>(
        &mut self,
        grid: &CellGrid,
        order: Option<&[u32]>,
        pos: &[V],
        kind: &[Kind],
        kernel: &CubicSpline<D>,
        dynamic_walls: bool,
    ) {
        let n = pos.len();
        let nchunks = n.div_ceil(self.chunk_size);
        self.chunks.resize_with(nchunks, NeighbourChunk::default);
        let chunk_size = self.chunk_size;
        let support2 = kernel.support() * kernel.support();
        let masks = seen_masks();
        let build_chunk = |(c, chunk): (usize, &mut NeighbourChunk<V>)| {
            let start = c * chunk_size;
            let end = (start + chunk_size).min(n);
            chunk.start = start;
            chunk.offsets.clear();
            chunk.index.clear();
            chunk.grad.clear();
            chunk.offsets.push(0);
            let mut cells = Vec::with_capacity(27);
            let mut current_cell = usize::MAX;
            // One point's candidates: index and r_ij, the kept ones first.
            let mut cand_j: Vec<u32> = Vec::new();
            let mut cand_r: Vec<V> = Vec::new();
            for i in start..end {
                let ki = kind[i];
                if ki.needs_neighbours(dynamic_walls) {
                    let pi = pos[i];
                    let cc = grid.cell_coords::<D>(pi);
                    let lin = grid.linear(cc);
                    if lin != current_cell {
                        grid.adjacent_cells::<D>(cc, &mut cells);
                        current_cell = lin;
                    }
                    let candidates: usize = cells
                        .iter()
                        .map(|&(first, end, _)| {
                            (grid.cell_start[end] - grid.cell_start[first]) as usize
                        })
                        .sum();
                    if cand_j.len() < candidates {
                        cand_j.resize(candidates, 0);
                        cand_r.resize(candidates, V::ZERO);
                    }
                    let seen = masks[ki as usize];
                    let mut len = 0;
                    for &(first, end, shift) in &cells {
                        let (a, b) = (
                            grid.cell_start[first] as usize,
                            grid.cell_start[end] as usize,
                        );
                        let mut keep = |j: usize, pj: V| {
                            let r = (pi - pj) + shift;
                            let inside = r.length_squared() < support2;
                            let sees = (seen >> (kind[j] as u8)) & 1 != 0;
                            cand_j[len] = j as u32;
                            cand_r[len] = r;
                            len += usize::from(inside & (j != i) & sees);
                        };
                        match order {
                            None => {
                                for (j, &pj) in (a..b).zip(&pos[a..b]) {
                                    keep(j, pj);
                                }
                            }
                            Some(order) => {
                                for &j in &order[a..b] {
                                    keep(j as usize, pos[j as usize]);
                                }
                            }
                        }
                    }
                    chunk.index.extend_from_slice(&cand_j[..len]);
                    chunk.grad.extend(
                        cand_r[..len]
                            .iter()
                            .map(|&r| kernel.gradient(r, r.length_squared())),
                    );
                }
                chunk.offsets.push(chunk.index.len() as u32);
            }
        };
        self.chunks
            .par_iter_mut()
            .with_min_len(super::min_len(MIN_CHUNKS_PER_TASK))
            .enumerate()
            .for_each(build_chunk);
    }
}
