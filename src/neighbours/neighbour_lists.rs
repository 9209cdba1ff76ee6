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

impl<V: crate::dim::Vector> NeighbourLists<V> {
    /// Builds lists for every point whose kind needs them. `order` maps the grid's sorted slots
    /// to point indices (see [`CellGrid::sort`]); `None` when the arrays are already sorted.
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
        self.chunks
            .par_iter_mut()
            .with_min_len(MIN_CHUNKS_PER_TASK)
            .enumerate()
            .for_each(|(c, chunk)| {
                let start = c * chunk_size;
                let end = (start + chunk_size).min(n);
                chunk.start = start;
                chunk.offsets.clear();
                chunk.index.clear();
                chunk.grad.clear();
                chunk.offsets.push(0);
                let mut cells = Vec::with_capacity(27);
                let mut current_cell = usize::MAX;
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
                        for &(first, end, shift) in &cells {
                            let (a, b) = (
                                grid.cell_start[first] as usize,
                                grid.cell_start[end] as usize,
                            );
                            match order {
                                None => {
                                    for (j, &pj) in (a..b).zip(&pos[a..b]) {
                                        let r = (pi - pj) + shift;
                                        let d2 = r.length_squared();
                                        if d2 < support2 && j != i && ki.sees(kind[j]) {
                                            chunk.index.push(j as u32);
                                            chunk.grad.push(kernel.gradient(r, d2));
                                        }
                                    }
                                }
                                Some(order) => {
                                    for &j in &order[a..b] {
                                        let j = j as usize;
                                        let r = (pi - pos[j]) + shift;
                                        let d2 = r.length_squared();
                                        if d2 < support2 && j != i && ki.sees(kind[j]) {
                                            chunk.index.push(j as u32);
                                            chunk.grad.push(kernel.gradient(r, d2));
                                        }
                                    }
                                }
                            }
                        }
                    }
                    chunk.offsets.push(chunk.index.len() as u32);
                }
            });
    }
}
