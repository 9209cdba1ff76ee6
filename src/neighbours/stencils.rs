//! The stencils of the cell grid: the cells adjacent to a cell (the directed lists' scan) and
//! their forward half (the half lists'), as runs of consecutive cells with their seam shift.

use super::cell_grid::CellGrid;
use crate::dim::{Dim, Vector};

impl CellGrid {
    /// Fills [`Self::interior_runs`] from the general stencil of one interior cell: away from
    /// the edges no neighbour is cut off or shifted across a seam, so every interior cell's
    /// runs are that cell's, moved by the difference of linear indices.
    pub(super) fn lay_out_interior_runs<D: Dim>(&mut self) {
        let interior = (0..D::N).all(|axis| self.dims[axis] >= 3);
        let mut runs = Vec::new();
        for forward in [false, true] {
            let out = usize::from(forward);
            let mut relative = std::mem::take(&mut self.interior_runs[out]);
            relative.clear();
            if interior {
                let mut c = [0usize; 3];
                c[..D::N].fill(1);
                let lin = self.linear(c) as isize;
                self.general_stencil::<D>(c, forward, &mut runs);
                relative.extend(
                    runs.iter()
                        .map(|&(a, b, _)| (a as isize - lin, b as isize - lin)),
                );
            }
            self.interior_runs[out] = relative;
        }
    }

    /// Whether `c` is at least one cell from every edge of the grid.
    #[inline(always)]
    fn is_interior<D: Dim>(&self, c: [usize; 3]) -> bool {
        (0..D::N).all(|axis| c[axis] >= 1 && c[axis] + 1 < self.dims[axis])
    }

    /// The cells adjacent to `c` (including `c`), each with the shift to add to `x_i - x_j`
    /// for a point `j` in it: across a periodic seam the shift is -L or +L, elsewhere zero. Adding
    /// it to the difference (rather than to a position) keeps r_ij = -r_ji exact.
    /// Consecutive cells with the same shift are merged into one run `(first, end, shift)`
    /// (cells `first..end`): along the fastest axis the three neighbours are adjacent in
    /// memory, so a point scans 9 (3D) or 3 (2D) contiguous ranges, in the same order as cell
    /// by cell.
    pub fn adjacent_cells<D: Dim>(&self, c: [usize; 3], out: &mut Vec<(usize, usize, D::V)>) {
        self.stencil::<D>(c, false, out);
    }

    /// The forward half of [`Self::adjacent_cells`]: `c` itself and the adjacent cells whose
    /// offset (dz, dy, dx) is lexicographically positive. Of two adjacent cells exactly one
    /// is forward of the other (a periodic axis has at least 3 cells), so a scan of the points
    /// after `i` in its own cell and of every point in the forward cells meets each unordered
    /// pair once. The first run always starts at `c`.
    pub fn forward_cells<D: Dim>(&self, c: [usize; 3], out: &mut Vec<(usize, usize, D::V)>) {
        self.stencil::<D>(c, true, out);
    }

    fn stencil<D: Dim>(&self, c: [usize; 3], forward: bool, out: &mut Vec<(usize, usize, D::V)>) {
        let runs = &self.interior_runs[usize::from(forward)];
        if !runs.is_empty() && self.is_interior::<D>(c) {
            out.clear();
            let lin = self.linear(c) as isize;
            out.extend(
                runs.iter()
                    .map(|&(a, b)| ((lin + a) as usize, (lin + b) as usize, D::V::ZERO)),
            );
            return;
        }
        self.general_stencil::<D>(c, forward, out);
    }

    /// The stencil of any cell, edges and seams included: the neighbours along each axis
    /// first (at most three, each with its seam shift), then their products in (dz, dy, dx)
    /// order.
    fn general_stencil<D: Dim>(
        &self,
        c: [usize; 3],
        forward: bool,
        out: &mut Vec<(usize, usize, D::V)>,
    ) {
        out.clear();
        // (offset, coordinate, seam shift) of each neighbour along each axis.
        let mut along = [[(0i64, 0usize, 0.0f64); 3]; 3];
        let mut count = [0usize; 3];
        for axis in 0..3 {
            let reach = i64::from(axis < D::N);
            let n = self.dims[axis] as i64;
            for offset in -reach..=reach {
                let v = c[axis] as i64 + offset;
                let neighbour = match self.periodic_len[axis] {
                    // j across the upper seam sits near min: x_i - x_j ~ +L.
                    Some(len) if v >= n => (offset, v.rem_euclid(n) as usize, -len),
                    Some(len) if v < 0 => (offset, v.rem_euclid(n) as usize, len),
                    Some(_) => (offset, v as usize, 0.0),
                    None if v < 0 || v >= n => continue,
                    None => (offset, v as usize, 0.0),
                };
                along[axis][count[axis]] = neighbour;
                count[axis] += 1;
            }
        }
        for &(dz, z, sz) in &along[2][..count[2]] {
            for &(dy, y, sy) in &along[1][..count[1]] {
                for &(dx, x, sx) in &along[0][..count[0]] {
                    if forward && (dz, dy, dx) < (0, 0, 0) {
                        continue;
                    }
                    let mut shift = D::V::ZERO;
                    for (axis, s) in [sx, sy, sz].into_iter().enumerate().take(D::N) {
                        shift.set_comp(axis, s);
                    }
                    let lin = self.linear([x, y, z]);
                    match out.last_mut() {
                        Some((_, end, s)) if *end == lin && *s == shift => *end = lin + 1,
                        _ => out.push((lin, lin + 1, shift)),
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::cell_grid::{CellGrid, GridAxis};
    use crate::dim::{Dim, Vector, D2, D3};

    /// The general stencil as first written, offset by offset: the reference.
    fn reference_stencil<D: Dim>(
        grid: &CellGrid,
        c: [usize; 3],
        forward: bool,
        out: &mut Vec<(usize, usize, D::V)>,
    ) {
        out.clear();
        let reach = |axis: usize| -> i64 { i64::from(axis < D::N) };
        let (r0, r1, r2) = (reach(0), reach(1), reach(2));
        for dz in -r2..=r2 {
            for dy in -r1..=r1 {
                for dx in -r0..=r0 {
                    if forward && (dz, dy, dx) < (0, 0, 0) {
                        continue;
                    }
                    let offs = [dx, dy, dz];
                    let mut cc = [0usize; 3];
                    let mut shift = D::V::ZERO;
                    let mut inside = true;
                    for axis in 0..3 {
                        let n = grid.dims[axis] as i64;
                        let v = c[axis] as i64 + offs[axis];
                        match grid.periodic_len[axis] {
                            Some(len) => {
                                // j across the upper seam sits near min: x_i - x_j ~ +L.
                                if v >= n {
                                    shift.set_comp(axis, -len);
                                } else if v < 0 {
                                    shift.set_comp(axis, len);
                                }
                                cc[axis] = v.rem_euclid(n) as usize;
                            }
                            None if v < 0 || v >= n => {
                                inside = false;
                                break;
                            }
                            None => cc[axis] = v as usize,
                        }
                    }
                    if inside {
                        let lin = grid.linear(cc);
                        match out.last_mut() {
                            Some((_, end, s)) if *end == lin && *s == shift => *end = lin + 1,
                            _ => out.push((lin, lin + 1, shift)),
                        }
                    }
                }
            }
        }
    }

    /// The laid-out interior runs give every cell exactly the general stencil, and the general
    /// stencil is the reference's, on open and periodic grids, in 2D and 3D, including grids too
    /// small to have an interior cell.
    fn check_stencils<D: Dim>(extent: [f64; 3], periodic: [bool; 3]) {
        let support = 0.1;
        let axes: Vec<GridAxis> = (0..D::N)
            .map(|a| match periodic[a] {
                true => GridAxis::Periodic {
                    min: 0.0,
                    length: extent[a],
                },
                false => GridAxis::Open,
            })
            .collect();
        let pos = vec![D::V::ZERO, D::V::from_slice(&extent[..D::N]) * 0.999];
        let mut grid = CellGrid::default();
        grid.sort::<D>(&pos, &axes, support, &mut Vec::new())
            .unwrap();
        let (mut fast, mut general, mut reference) = (Vec::new(), Vec::new(), Vec::new());
        let d = grid.dims;
        for z in 0..d[2] {
            for y in 0..d[1] {
                for x in 0..d[0] {
                    for forward in [false, true] {
                        grid.stencil::<D>([x, y, z], forward, &mut fast);
                        grid.general_stencil::<D>([x, y, z], forward, &mut general);
                        reference_stencil::<D>(&grid, [x, y, z], forward, &mut reference);
                        assert_eq!(
                            general, reference,
                            "cell {x},{y},{z} of {d:?}, forward {forward}"
                        );
                        assert_eq!(
                            fast, general,
                            "cell {x},{y},{z} of {d:?}, forward {forward}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn interior_stencils_are_the_general_stencil() {
        check_stencils::<D2>([0.75, 0.5, 0.0], [false, false, false]);
        check_stencils::<D2>([0.75, 0.5, 0.0], [true, false, false]);
        check_stencils::<D2>([0.35, 0.5, 0.0], [true, true, false]);
        check_stencils::<D2>([0.15, 0.5, 0.0], [false, false, false]);
        check_stencils::<D3>([0.6, 0.45, 0.3], [false, false, false]);
        check_stencils::<D3>([0.6, 0.45, 0.3], [false, true, false]);
        check_stencils::<D3>([0.35, 0.35, 0.35], [true, true, true]);
    }
}
