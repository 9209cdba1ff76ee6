//! Uniform cell grid with counting sort; cells are at least the kernel support (2h) wide so that
//! every neighbour of a point lies in its own or an adjacent cell. The cells a point scans are
//! `super::stencils`.

use crate::dim::{Dim, Vector};
use crate::error::SimError;
use crate::exec::{fill_with, runs_inline, serial_mode, SharedSlots, PER_POINT_TASK, SORT_TASK};
use rayon::prelude::*;
use std::ops::Range;

/// How one axis of the grid is laid out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridAxis {
    /// Cells cover the points' extent along this axis.
    Open,
    /// Positions wrap on [min, min + length); cells tile that interval exactly.
    Periodic { min: f64, length: f64 },
}

/// Cells never exceed this count: a wider spread of points means the run has blown up.
const MAX_CELLS: usize = 1 << 26;

/// The least and greatest coordinates of `pos` on each of its `D::N` axes (the bounds past
/// them stay infinite), NaN ignored as `f64::min` ignores it, in parallel for a large scene:
/// min and max are exact, so the result does not depend on how the points are split (but for
/// the sign of a zero bound, which no cell index depends on).
fn extent<D: Dim>(pos: &[D::V]) -> Bounds3 {
    if runs_inline(pos.len()) {
        return extent_of::<D>(pos);
    }
    // A plain fold per task: rayon's fold over single points pays its bookkeeping per point.
    pos.par_chunks(PER_POINT_TASK)
        .map(extent_of::<D>)
        .reduce(|| EMPTY, |a, b| widen::<D>(a, b.0, b.1))
}

/// Per axis the least and the greatest coordinate.
type Bounds3 = ([f64; 3], [f64; 3]);
const EMPTY: Bounds3 = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);

/// `(lo, hi)` widened to take in `[a, b]` on the first `D::N` axes. A compare and a select
/// per bound (`x < lo` is false for a NaN, which is skipped), which compiles to one `minpd` /
/// `maxpd` for two axes together; `f64::min` and `max` order NaN themselves and take several
/// instructions per axis and point.
#[inline(always)]
fn widen<D: Dim>((mut lo, mut hi): Bounds3, a: [f64; 3], b: [f64; 3]) -> Bounds3 {
    for axis in 0..D::N {
        lo[axis] = if a[axis] < lo[axis] {
            a[axis]
        } else {
            lo[axis]
        };
        hi[axis] = if b[axis] > hi[axis] {
            b[axis]
        } else {
            hi[axis]
        };
    }
    (lo, hi)
}

/// [`extent`] of one run of points, in one loop.
fn extent_of<D: Dim>(run: &[D::V]) -> Bounds3 {
    run.iter().fold(EMPTY, |e, p| {
        let mut x = [0.0; 3];
        for (axis, x) in x.iter_mut().enumerate().take(D::N) {
            *x = p.comp(axis);
        }
        widen::<D>(e, x, x)
    })
}

/// Runs of the counting sort: one per thread for a large, dense grid (a sparse one, more cells
/// than points, would count more cells than it sorts points), else one.
fn sort_tasks(points: usize, ncells: usize) -> usize {
    if points < 2 * SORT_TASK || ncells > points || serial_mode() {
        1
    } else {
        rayon::current_num_threads().min(points / SORT_TASK)
    }
}

/// Keys per run of equal keys from which the serial sort takes them a run at a time.
const LONG_RUNS: usize = 5;

/// Calls `f(key, run)` for each run of equal consecutive keys, `run` their indices.
#[inline(always)]
fn for_each_run(keys: &[u32], mut f: impl FnMut(u32, Range<usize>)) {
    let Some(&first) = keys.first() else {
        return;
    };
    let (mut key, mut start) = (first, 0);
    for (i, &k) in keys.iter().enumerate().skip(1) {
        if k != key {
            f(key, start..i);
            (key, start) = (k, i);
        }
    }
    f(key, start..keys.len());
}

#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    pub origin: [f64; 3],
    pub inv_cell: [f64; 3],
    pub dims: [usize; 3],
    /// `dims - 1` as floats: the last cell's coordinate, the clamp of [`Self::cell_coords`].
    last: [f64; 3],
    pub periodic_len: [Option<f64>; 3],
    /// Points of cell `c` are `cell_start[c]..cell_start[c + 1]` after sorting.
    pub cell_start: Vec<u32>,
    /// The runs of [`Self::adjacent_cells`] and [`Self::forward_cells`] of a cell away from
    /// every grid edge, relative to its linear index: the same for every such cell, so they
    /// are laid out once per layout rather than once per scanned cell. Empty when the grid has
    /// no such cell (an axis under 3 cells).
    pub(super) interior_runs: [Vec<(isize, isize)>; 2],
    keys: Vec<u32>,
    counts: Vec<u32>,
    /// Per-run cell counts of the parallel sort.
    task_counts: Vec<Vec<u32>>,
    /// Whether the last serial sort's keys came in runs of [`LONG_RUNS`] or more on average.
    long_runs: bool,
}

impl CellGrid {
    /// Copies the layout and the cell starts of `other` (not its sort scratch), reusing the
    /// storage.
    pub fn copy_layout_from(&mut self, other: &CellGrid) {
        self.origin = other.origin;
        self.inv_cell = other.inv_cell;
        self.dims = other.dims;
        self.last = other.last;
        self.periodic_len = other.periodic_len;
        self.cell_start.clone_from(&other.cell_start);
        self.interior_runs.clone_from(&other.interior_runs);
    }

    /// Lays out cells for `pos` and returns the counting-sort order (new index -> old index).
    /// The sort is stable, so the order depends only on positions, never on thread count.
    pub fn sort<D: Dim>(
        &mut self,
        pos: &[D::V],
        axes: &[GridAxis],
        support: f64,
        order: &mut Vec<u32>,
    ) -> Result<(), SimError> {
        self.layout::<D>(pos, axes, support)?;
        let ncells = self.dims.iter().product::<usize>();
        let mut keys = std::mem::take(&mut self.keys);
        let grid = &*self;
        fill_with(&mut keys, pos.len(), |i| grid.cell_of::<D>(pos[i]) as u32);
        self.keys = keys;
        let tasks = sort_tasks(pos.len(), ncells);
        if tasks > 1 {
            self.sort_in_parallel(ncells, tasks, order);
            return Ok(());
        }
        self.counts.clear();
        self.counts.resize(ncells + 1, 0);
        // Local slices: through `self` the compiler reloads each vector's pointer after every
        // store, which might (for all it knows) have changed it.
        let (keys, counts) = (&self.keys[..], &mut self.counts[..]);
        // Where the last sort found long runs of equal keys (the arrays were sorted by cell
        // at the last step, so most points follow one of their cell: runs of about 7 points in
        // 3D), the keys are counted and placed a run at a time. A count per point chains each
        // increment through memory (a store, then a load of the same counter) for the whole
        // run; with short runs (about 4 in the 2D surf scene) the branch at each run's end
        // costs more. Both give the same order.
        let by_runs = self.long_runs;
        let mut runs = 0;
        if by_runs {
            for_each_run(keys, |k, run| {
                counts[k as usize + 1] += run.len() as u32;
                runs += 1;
            });
        } else {
            let mut last = u32::MAX;
            for &k in keys {
                counts[k as usize + 1] += 1;
                runs += usize::from(k != last);
                last = k;
            }
        }
        self.long_runs = keys.len() >= LONG_RUNS * runs;
        for c in 0..ncells {
            counts[c + 1] += counts[c];
        }
        self.cell_start.clear();
        self.cell_start.extend_from_slice(counts);
        order.clear();
        order.resize(pos.len(), 0);
        let order = &mut order[..];
        if by_runs {
            for_each_run(keys, |k, run| {
                let slot = &mut counts[k as usize];
                let (start, len) = (*slot as usize, run.len());
                for (out, i) in order[start..start + len].iter_mut().zip(run) {
                    *out = i as u32;
                }
                *slot += len as u32;
            });
        } else {
            for (i, &k) in keys.iter().enumerate() {
                let slot = &mut counts[k as usize];
                order[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        Ok(())
    }

    /// The counting sort of [`Self::sort`] over `tasks` runs of the keys at once: each run
    /// counts its keys per cell, a run's points of a cell go after those of the runs before it,
    /// and each run then places its points. A stable sort has one result, so this is the serial
    /// order exactly, whatever the number of runs.
    fn sort_in_parallel(&mut self, ncells: usize, tasks: usize, order: &mut Vec<u32>) {
        let per = self.keys.len().div_ceil(tasks);
        let keys = &self.keys[..];
        self.task_counts.resize_with(tasks, Vec::new);
        let counts = &mut self.task_counts[..tasks];
        keys.par_chunks(per)
            .zip(counts.par_iter_mut())
            .for_each(|(keys, counts)| {
                counts.clear();
                counts.resize(ncells, 0);
                for &k in keys {
                    counts[k as usize] += 1;
                }
            });
        // Each run's count becomes the first slot of its points in the cell.
        self.cell_start.clear();
        let mut next = 0u32;
        for c in 0..ncells {
            self.cell_start.push(next);
            for run in counts.iter_mut() {
                let n = run[c];
                run[c] = next;
                next += n;
            }
        }
        self.cell_start.push(next);
        order.clear();
        order.resize(keys.len(), 0);
        let out = SharedSlots::new(order.as_mut_ptr());
        keys.par_chunks(per)
            .zip(counts.par_iter_mut())
            .enumerate()
            .for_each(|(run, (keys, next))| {
                let out = &out;
                for (k, &cell) in keys.iter().enumerate() {
                    let slot = &mut next[cell as usize];
                    // SAFETY: the slots of all runs together are 0..n, each taken once.
                    unsafe { out.write(*slot as usize, (run * per + k) as u32) };
                    *slot += 1;
                }
            });
    }

    fn layout<D: Dim>(
        &mut self,
        pos: &[D::V],
        axes: &[GridAxis],
        support: f64,
    ) -> Result<(), SimError> {
        self.dims = [1; 3];
        self.origin = [0.0; 3];
        self.inv_cell = [0.0; 3];
        self.periodic_len = [None; 3];
        // Every open axis's bounds from one pass over the points, taken at the first.
        let mut open_extent = None;
        for (axis, layout) in axes.iter().enumerate().take(D::N) {
            match *layout {
                GridAxis::Periodic { min, length } => {
                    // At least 3 cells so that the -1, 0, +1 neighbours are distinct cells.
                    let n = ((length / support).floor() as usize).max(1);
                    if n < 3 {
                        return Err(SimError::scene(
                            "domain.periodic",
                            format!("a periodic axis must be at least 3 kernel supports (6h) long; axis {axis} is {length} for support {support}"),
                        ));
                    }
                    self.dims[axis] = n;
                    self.origin[axis] = min;
                    self.inv_cell[axis] = n as f64 / length;
                    self.periodic_len[axis] = Some(length);
                }
                GridAxis::Open => {
                    let bounds = *open_extent.get_or_insert_with(|| extent::<D>(pos));
                    let (mut lo, mut hi) = (bounds.0[axis], bounds.1[axis]);
                    if pos.is_empty() {
                        lo = 0.0;
                        hi = 0.0;
                    }
                    if !(lo.is_finite() && hi.is_finite()) {
                        return Err(SimError::NonFinite {
                            what: "position".into(),
                        });
                    }
                    let n = ((hi - lo) / support).floor() as usize + 1;
                    self.dims[axis] = n;
                    self.origin[axis] = lo;
                    self.inv_cell[axis] = 1.0 / support;
                }
            }
        }
        let total = self
            .dims
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d));
        match total {
            Some(t) if t <= MAX_CELLS => {
                self.last = self.dims.map(|d| (d - 1) as f64);
                self.lay_out_interior_runs::<D>();
                Ok(())
            }
            _ => Err(SimError::Spread {
                dims: self.dims,
                limit: MAX_CELLS,
            }),
        }
    }

    /// The cell of `p`, clamped to the grid. `f.max(0.0)` maps anything below zero (and NaN)
    /// to 0, `.min(last)` anything past the last cell to it, and truncating the result (in
    /// 0..=last) is its floor: the same cell as `floor` then clamp, without the libm call
    /// `floor` is on baseline x86-64, and the clamp done first lets the conversion be the one
    /// instruction [`truncate`].
    #[inline(always)]
    pub fn cell_coords<D: Dim>(&self, p: D::V) -> [usize; 3] {
        let mut c = [0usize; 3];
        for (axis, slot) in c.iter_mut().enumerate().take(D::N) {
            let f = (p.comp(axis) - self.origin[axis]) * self.inv_cell[axis];
            *slot = truncate(f.max(0.0).min(self.last[axis]));
        }
        c
    }

    #[inline(always)]
    pub fn linear(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    #[inline(always)]
    pub fn cell_of<D: Dim>(&self, p: D::V) -> usize {
        self.linear(self.cell_coords::<D>(p))
    }
}

/// `x as usize` for `x` in `0..=MAX_CELLS` (integral or not): the truncation, without the
/// checks of Rust's saturating float-to-integer cast.
#[inline(always)]
fn truncate(x: f64) -> usize {
    debug_assert!((0.0..=MAX_CELLS as f64).contains(&x));
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvttsd_si64, _mm_set_sd};
        // SAFETY: SSE2 is part of baseline x86-64.
        unsafe { _mm_cvttsd_si64(_mm_set_sd(x)) as usize }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x as usize
    }
}

#[cfg(test)]
mod tests {
    use super::{CellGrid, GridAxis};
    use crate::dim::{Dim, D2, D3};
    /// A deterministic sequence in [0, 1) from `seed` (a linear congruential generator).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The serial counting sort (a run of equal keys at a time) is the stable sort by cell, on
    /// scattered points (runs of one), on points sorted by cell (runs of a cell's points) and
    /// on those with every 50th point displaced.
    #[test]
    fn the_counting_sort_is_the_stable_sort_by_cell() {
        let mut next = uniform(99);
        let scattered: Vec<_> = (0..5_000)
            .map(|_| <D2 as Dim>::V::new(next(), 0.5 * next()))
            .collect();
        let axes = [GridAxis::Open, GridAxis::Open];
        let sort = |pos: &[<D2 as Dim>::V]| {
            let (mut grid, mut order) = (CellGrid::default(), Vec::new());
            grid.sort::<D2>(pos, &axes, 0.05, &mut order).unwrap();
            (grid, order)
        };
        let (grid, order) = sort(&scattered);
        let sorted: Vec<_> = order.iter().map(|&i| scattered[i as usize]).collect();
        let mut displaced = sorted.clone();
        for k in (0..displaced.len()).step_by(50) {
            displaced[k] = scattered[(7 * k) % scattered.len()];
        }
        // One grid for all: each sort takes the per-point or the run path by the last one's
        // runs, and each set is sorted after a set of long runs and after one of short.
        let mut grid2 = CellGrid::default();
        let mut paths = Vec::new();
        for pos in [&scattered, &sorted, &displaced, &sorted, &scattered] {
            paths.push(grid2.long_runs);
            let mut order = Vec::new();
            grid2.sort::<D2>(pos, &axes, 0.05, &mut order).unwrap();
            assert_eq!(grid2.dims, grid.dims);
            let key = |i: usize| grid2.cell_of::<D2>(pos[i]);
            let mut expected: Vec<u32> = (0..pos.len() as u32).collect();
            expected.sort_by_key(|&i| key(i as usize)); // stable
            assert_eq!(order, expected);
            let ncells = grid2.dims.iter().product::<usize>();
            for c in 0..=ncells {
                let before = (0..pos.len()).filter(|&i| key(i) < c).count();
                assert_eq!(grid2.cell_start[c] as usize, before, "cell {c}");
            }
        }
        assert_eq!(paths, [false, false, true, true, true]);
    }

    /// The parallel counting sort gives the serial one's order and cell starts on any number
    /// of threads, on an open and a periodic grid.
    #[test]
    fn parallel_sort_is_the_serial_sort() {
        // A deterministic scatter of 70,000 points (a linear congruential sequence).
        let mut next = uniform(12345);
        let pos: Vec<_> = (0..70_000)
            .map(|_| <D3 as Dim>::V::from_slice(&[next(), 0.5 * next(), 0.3 * next()]))
            .collect();
        for axes in [
            vec![GridAxis::Open; 3],
            vec![
                GridAxis::Periodic {
                    min: 0.0,
                    length: 1.0,
                },
                GridAxis::Open,
                GridAxis::Open,
            ],
        ] {
            let sort = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let (mut grid, mut order) = (CellGrid::default(), Vec::new());
                pool.install(|| grid.sort::<D3>(&pos, &axes, 0.04, &mut order))
                    .unwrap();
                (order, grid.cell_start)
            };
            let serial = sort(1);
            assert_eq!(serial.0.len(), pos.len());
            for threads in [2, 3, 4] {
                assert!(sort(threads) == serial, "{threads} threads, {axes:?}");
            }
        }
    }

    /// `cell_coords` without `floor` puts every point where floor-then-clamp would.
    #[test]
    fn cell_coords_match_floor_then_clamp() {
        let pos: Vec<_> = [[-0.3, 0.0], [1.0, 0.5]]
            .iter()
            .map(|p| <D2 as Dim>::V::from_slice(p))
            .collect();
        let mut grid = CellGrid::default();
        let mut order = Vec::new();
        grid.sort::<D2>(&pos, &[GridAxis::Open, GridAxis::Open], 0.1, &mut order)
            .unwrap();
        let xs = [
            -1e9,
            -0.45,
            -0.3,
            -0.30000001,
            -0.2,
            -1e-17,
            0.0,
            0.05,
            0.1,
            0.3999999,
            0.7,
            1.0,
            1.3,
            1e9,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for &x in &xs {
            for &y in &xs {
                let p = <D2 as Dim>::V::from_slice(&[x, y]);
                let c = grid.cell_coords::<D2>(p);
                for (axis, v) in [x, y].into_iter().enumerate() {
                    let f = ((v - grid.origin[axis]) * grid.inv_cell[axis]).floor();
                    let expected = (f.max(0.0) as usize).min(grid.dims[axis] - 1);
                    assert_eq!(c[axis], expected, "axis {axis}, coordinate {v}");
                }
            }
        }
    }
}
