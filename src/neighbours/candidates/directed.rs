//! The directed lists' scan: every neighbour a point's kind sees, in the cells adjacent to
//! its own, in the grid's order.

use super::inside::{components, BLOCK};
use super::scan::{scan_run, CandidateScan};
use crate::dim::Dim;
use crate::particles::Kind;
use std::ops::Range;

/// Neighbours of the points `start .. start + offsets.len() - 1`, in CSR form.
#[derive(Clone, Debug, Default)]
pub struct NeighbourChunk<V> {
    pub start: usize,
    pub offsets: Vec<u32>,
    pub index: Vec<u32>,
    /// f_ij with grad psi_h(r_i - r_j) = (r_i - r_j) f_ij, of each listed pair.
    pub grad_factor: Vec<f64>,
    /// Scratch of the build: |r_ij|^2 of the kept pairs of the chunk.
    pub(in crate::neighbours) dist2: Vec<f64>,
    /// Candidates the build tested for the chunk's points.
    pub(in crate::neighbours) candidates: usize,
    /// Scratch of the build: the adjacent cell runs of the current cell.
    pub(in crate::neighbours) cells: Vec<(usize, usize, V)>,
}

impl<V> NeighbourChunk<V> {
    /// Neighbour indices and gradient factors of local point `k` (global `start + k`).
    #[inline(always)]
    pub fn of(&self, k: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.offsets[k] as usize, self.offsets[k + 1] as usize);
        (&self.index[a..b], &self.grad_factor[a..b])
    }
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
