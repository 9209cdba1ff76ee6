//! Pair sums over the half lists ([`super::half_pairs`]): each unordered pair's term is
//! computed once and added to both of its points.
//!
//! The reduction is deterministic whatever the number of threads. Each chunk of the half
//! lists accumulates its terms, in its pair order, into a window of its own (the range of
//! points its pairs touch); then each point's sum is its windows added in chunk order. Chunks
//! are fixed-size runs of slots, so the order of every addition depends on the points alone.

use super::candidates::with_avx2;
use super::half_pairs::HalfChunk;
use super::neighbour_lists::NeighbourLists;
use super::{has_avx2, min_len};
use crate::dim::Dim;
use rayon::prelude::*;
use std::ops::AddAssign;

#[cfg(target_arch = "x86_64")]
pub use super::pair_lanes::LaneTerm;

/// A pair term with a four-lane form; off x86-64 there is none, and the sums run pair by pair.
#[cfg(not(target_arch = "x86_64"))]
pub trait LaneTerm<D: Dim>: PairTerm<D::V> {}

/// Whether [`NeighbourLists::pair_sums_lanes`] takes its four-lane path (tests compare it with
/// the pair-by-pair one).
#[cfg(target_arch = "x86_64")]
pub static LANES_ENABLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// The term of one pair of a sum: what point `i` and point `j` receive from their pair.
pub trait PairTerm<V>: Sync {
    /// What a point sums (a scalar or a vector).
    type Sum: Copy + Default + AddAssign + Send + Sync;
    /// What the term reads of the first point, read once for all its pairs.
    type Point: Copy;

    fn point(&self, i: usize) -> Self::Point;

    /// The contributions to i and to j of the pair, with r = r_i - r_j (minimum image) and
    /// grad = grad psi_h(r) (so that grad psi_ji = -grad).
    fn pair(&self, i: &Self::Point, j: usize, r: V, grad: V) -> (Self::Sum, Self::Sum);
}

/// The per-chunk windows of a pair sum, kept from step to step (no allocation in the step).
#[derive(Debug, Default)]
pub struct SumWindows<T> {
    windows: Vec<Vec<T>>,
}

impl<D: Dim> NeighbourLists<D> {
    /// `out[i] = finish(i, sum over the pairs of i of what i receives)` for every point.
    pub fn pair_sums<P: PairTerm<D::V>>(
        &self,
        term: &P,
        scratch: &mut SumWindows<P::Sum>,
        out: &mut [P::Sum],
        finish: impl Fn(usize, P::Sum) -> P::Sum + Sync + Send,
    ) {
        let avx2 = has_avx2();
        self.reduce(scratch, out, finish, |chunk, window| {
            with_avx2(avx2, || self.accumulate(chunk, term, window));
        });
    }

    /// [`Self::pair_sums`] four pairs at a time where the processor has AVX2 (the same bits).
    pub fn pair_sums_lanes<P: LaneTerm<D>>(
        &self,
        term: &P,
        scratch: &mut SumWindows<P::Sum>,
        out: &mut [P::Sum],
        finish: impl Fn(usize, P::Sum) -> P::Sum + Sync + Send,
    ) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() && LANES_ENABLED.load(std::sync::atomic::Ordering::Relaxed) {
            return self.reduce(scratch, out, finish, |chunk, window| {
                // SAFETY: the processor has AVX2.
                unsafe { self.accumulate_lanes(chunk, term, window) }
            });
        }
        self.pair_sums(term, scratch, out, finish);
    }

    /// Runs `accumulate` on every chunk into its window, then adds each point's windows in
    /// chunk order and applies `finish`.
    pub(super) fn reduce<S: Copy + Default + AddAssign + Send + Sync>(
        &self,
        scratch: &mut SumWindows<S>,
        out: &mut [S],
        finish: impl Fn(usize, S) -> S + Sync + Send,
        accumulate: impl Fn(&HalfChunk<D::V>, &mut Vec<S>) + Sync + Send,
    ) {
        let half = &self.half[..];
        scratch.windows.resize_with(half.len(), Vec::new);
        let accumulate =
            |(chunk, window): (&HalfChunk<D::V>, &mut Vec<S>)| accumulate(chunk, window);
        let windows = &mut scratch.windows[..];
        let inline = self.inline_below(out.len());
        if inline {
            half.iter().zip(windows.iter_mut()).for_each(accumulate);
        } else {
            half.par_iter()
                .zip(windows.par_iter_mut())
                .with_min_len(min_len(1))
                .for_each(accumulate);
        }
        let windows = &scratch.windows[..];
        let size = self.chunk_size;
        let combine = |(c, out): (usize, &mut [S])| {
            let base = c * size;
            let end = base + out.len();
            out.fill(S::default());
            for (chunk, window) in half.iter().zip(windows) {
                let w = &chunk.window;
                if base.max(w.start) >= end.min(w.end) {
                    continue;
                }
                // Only the touched runs: the rest of the window is zero, and adding +0.0 to a
                // sum that starts at +0.0 changes no bit (it is never -0.0), so the sums are
                // those of adding the whole window.
                for run in &chunk.touched {
                    let (a, b) = (base.max(w.start + run.start), end.min(w.start + run.end));
                    if a < b {
                        let from = &window[a - w.start..b - w.start];
                        for (slot, &v) in out[a - base..b - base].iter_mut().zip(from) {
                            *slot += v;
                        }
                    }
                }
            }
            for (k, slot) in out.iter_mut().enumerate() {
                *slot = finish(base + k, *slot);
            }
        };
        if inline {
            out.chunks_mut(size).enumerate().for_each(combine);
        } else {
            out.par_chunks_mut(size)
                .enumerate()
                .with_min_len(min_len(1))
                .for_each(combine);
        }
    }

    /// The terms of one chunk's pairs, summed into its window in pair order.
    #[inline(always)]
    fn accumulate<P: PairTerm<D::V>>(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        window: &mut Vec<P::Sum>,
    ) {
        let pos = &self.pos[..];
        let image = self.image;
        let lo = chunk.window.start;
        chunk.clear_window(window);
        for (i, range) in chunk.first_points() {
            let (xi, p) = (pos[i], term.point(i));
            let mut own = P::Sum::default();
            for (&j, &f) in chunk.second[range.clone()].iter().zip(&chunk.factor[range]) {
                let j = j as usize;
                let r = image.apply::<D>(xi - pos[j]);
                let (to_i, to_j) = term.pair(&p, j, r, r * f);
                own += to_i;
                window[j - lo] += to_j;
            }
            window[i - lo] += own;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D3;
    use crate::scene::SceneConfig;
    use crate::sim::Simulation;

    /// r_ij . grad to i, twice that to j: a term whose sums depend on every pair.
    struct Probe;

    impl PairTerm<glam::DVec3> for Probe {
        type Sum = f64;
        type Point = ();
        fn point(&self, _: usize) {}
        fn pair(&self, _: &(), _: usize, r: glam::DVec3, grad: glam::DVec3) -> (f64, f64) {
            let x = r.dot(grad);
            (x, 2.0 * x - 1e-3)
        }
    }

    #[test]
    fn sums_over_the_touched_runs_are_the_sums_over_whole_windows() {
        // At half the scene's spacing a 3D window spans a plane of cells, far longer than a
        // chunk.
        let config =
            SceneConfig::load_with("dam_break_3d", &["fluid.spacing=0.005".into()]).unwrap();
        let mut sim = Simulation::<D3>::new(config).unwrap();
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let lists = sim.lists();
        let mut sparse = 0;
        for chunk in &lists.half {
            let runs = &chunk.touched;
            let len = chunk.window.len();
            assert!(
                runs.windows(2).all(|w| w[0].end < w[1].start),
                "sorted, apart"
            );
            assert!(runs.iter().all(|r| r.start < r.end && r.end <= len));
            let covered = |p: usize| runs.iter().any(|r| r.contains(&(p - chunk.window.start)));
            for (i, range) in chunk.first_points() {
                assert!(covered(i), "first point {i} outside the runs");
                assert!(chunk.second[range].iter().all(|&j| covered(j as usize)));
            }
            sparse += usize::from(runs.iter().map(|r| r.len()).sum::<usize>() < len / 2);
        }
        assert!(sparse > lists.half.len() / 2, "{sparse} sparse windows");

        // Whole windows, added in chunk order: the reduction before the runs.
        let n = lists.pos.len();
        let mut dense = vec![0.0; n];
        for chunk in &lists.half {
            let mut window = vec![0.0; chunk.window.len()];
            let lo = chunk.window.start;
            for (i, range) in chunk.first_points() {
                let mut own = 0.0;
                for (&j, &f) in chunk.second[range.clone()].iter().zip(&chunk.factor[range]) {
                    let j = j as usize;
                    let r = lists.image.apply::<D3>(lists.pos[i] - lists.pos[j]);
                    let (to_i, to_j) = Probe.pair(&(), j, r, r * f);
                    own += to_i;
                    window[j - lo] += to_j;
                }
                window[i - lo] += own;
            }
            for (k, v) in window.iter().enumerate() {
                dense[lo + k] += v;
            }
        }
        let mut out = vec![0.0; n];
        lists.pair_sums(&Probe, &mut SumWindows::default(), &mut out, |_, s| s);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(
            bits(&out) == bits(&dense),
            "the sums differ from whole windows'"
        );
        assert!(out.iter().any(|&x| x != 0.0));
    }
}
