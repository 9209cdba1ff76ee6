//! Pair sums over the half lists (`neighbours/half_pairs.rs`): each unordered pair's term is
//! computed once and added to both of its points.
//!
//! A term ([`PairTerm`]) is written once over the lanes ([`Lanes`]); the sums run it four
//! pairs at a time ([`crate::simd::F64x4`]) where the processor has AVX2 and one at a time
//! elsewhere, with the same bits ([`groups`]).
//!
//! The reduction is deterministic whatever the number of threads. Each chunk of the half
//! lists accumulates its terms, in its pair order, into a window of its own (the range of
//! points its pairs touch); then each point's sum is its windows added in chunk order. Chunks
//! are fixed-size runs of slots, so the order of every addition depends on the points alone.

mod groups;

use groups::{Dense, Ranked, Windowing};

use crate::dim::{Dim, Vector};
use crate::exec::min_len;
use crate::neighbours::{HalfChunk, NeighbourLists};
use crate::simd::{Axes, Lanes};
use rayon::prelude::*;
use std::ops::AddAssign;

/// Whether [`NeighbourLists::pair_sums`] takes its four-lane path where the processor has
/// AVX2 (tests compare it with the pair-by-pair one).
pub static LANES_ENABLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// A group of pairs (i, j_l) of one first point i, one a lane, seen from j: the differences
/// are r_j - r_i, so that the first point's coordinates (and a term's u_i) are the subtrahend,
/// which the processor can read from memory, rather than registers held across the loop.
///
/// Each is the negation of r_ij = r_i - r_j exactly (IEEE subtraction, the image's shift and
/// multiplication are symmetric in sign), except that where r_i = r_j it is +0.0 where the
/// negation would be -0.0. So a term that needs r_ij or grad psi_ij takes them negated, which
/// is exact: grad_ij k = -(grad_ji k) bit for bit. No sum's bits depend on the sign of a zero:
/// every sum starts at +0.0, so it is never -0.0, and a zero term adds nothing either way.
pub struct LanePairs<L: Lanes> {
    /// The second points j_l.
    pub j: L::Index,
    /// r_j_l - r_i (minimum image), by axis; zero past `D::N`.
    pub r_ji: Axes<L>,
    /// grad psi_h(r_j_l - r_i) = (r_j_l - r_i) f_ij = -grad psi_ij, by axis; zero past `D::N`.
    pub grad_ji: Axes<L>,
}

/// What a point sums (a scalar, a vector or a term's own record), and its form in lanes.
pub trait Sum: Copy + Default + AddAssign + Send + Sync {
    /// What a group of pairs gives its points, lane by lane.
    type Lanes<L: Lanes>: Copy;

    /// `x` with the lanes not in `used` set to +0.0: what a group short of a full width adds.
    fn masked<L: Lanes>(x: &Self::Lanes<L>, used: L::Mask) -> Self::Lanes<L>;

    /// Lane `l` of `x`.
    fn lane<L: Lanes>(x: &Self::Lanes<L>, l: usize) -> Self;

    /// Adds the lanes of `to_i` to `own` and of `to_j` to `window[j_l - lo]`, a pair at a time
    /// in lane order: the additions of a loop over the pairs. A masked lane holds +0.0, which
    /// changes no sum: every sum starts at +0.0, so it is never -0.0, and v + 0.0 = v for any
    /// other v.
    ///
    /// By default lane by lane through [`Self::lane`]; the scalar and vector sums add their
    /// lanes in registers ([`Lanes::add_scalar`], [`Lanes::add_vector`]), in the same order.
    ///
    /// # Safety
    /// Every `j_l - lo` indexes `window`.
    #[inline(always)]
    unsafe fn add_lanes<L: Lanes>(
        own: &mut Self,
        window: &mut [Self],
        lo: usize,
        j: &L::Index,
        to_i: &Self::Lanes<L>,
        to_j: &Self::Lanes<L>,
    ) {
        for l in 0..L::WIDTH {
            *own += Self::lane::<L>(to_i, l);
            *window.get_unchecked_mut(L::index(j, l) - lo) += Self::lane::<L>(to_j, l);
        }
    }
}

impl Sum for f64 {
    type Lanes<L: Lanes> = L;

    #[inline(always)]
    fn masked<L: Lanes>(x: &L, used: L::Mask) -> L {
        x.and(used)
    }

    #[inline(always)]
    fn lane<L: Lanes>(x: &L, l: usize) -> f64 {
        x.lane(l)
    }

    #[inline(always)]
    unsafe fn add_lanes<L: Lanes>(
        own: &mut f64,
        window: &mut [f64],
        lo: usize,
        j: &L::Index,
        to_i: &L,
        to_j: &L,
    ) {
        L::add_scalar(own, window, lo, j, *to_i, *to_j);
    }
}

impl<V: Vector> Sum for V {
    type Lanes<L: Lanes> = Axes<L>;

    #[inline(always)]
    fn masked<L: Lanes>(x: &Axes<L>, used: L::Mask) -> Axes<L> {
        crate::simd::and_axes(x, used)
    }

    #[inline(always)]
    fn lane<L: Lanes>(x: &Axes<L>, l: usize) -> V {
        crate::simd::vector_lane::<V, L>(x, l)
    }

    #[inline(always)]
    unsafe fn add_lanes<L: Lanes>(
        own: &mut V,
        window: &mut [V],
        lo: usize,
        j: &L::Index,
        to_i: &Axes<L>,
        to_j: &Axes<L>,
    ) {
        L::add_vector(own, window, lo, j, to_i, to_j);
    }
}

/// The lanes of what a pair term gives a point.
pub type SumLanes<P, D, L> = <<P as PairTerm<D>>::Sum as Sum>::Lanes<L>;

/// The term of one pair of a sum, written once over the lanes: what point `i` and each point
/// `j_l` receive from their pairs.
pub trait PairTerm<D: Dim>: Sync {
    type Sum: Sum;
    /// What the term reads of the first point, read once for all its pairs.
    type Point: Copy;

    /// The number of points the term's arrays hold (the shortest of them): every point a pair
    /// sum reads is below it.
    fn points(&self) -> usize;

    /// The first point's data, read without bounds checks.
    ///
    /// # Safety
    /// `i` is below [`Self::points`].
    unsafe fn point(&self, i: usize) -> Self::Point;

    /// Whether the group gives +0.0 to every sum of both sides in every lane, known from the
    /// points alone: the sum then skips it before gathering anything. Skipping it changes no
    /// bit, since a sum is never -0.0 and x + 0.0 = x for every other x. None by default.
    ///
    /// # Safety
    /// Every j_l is below [`Self::points`].
    #[inline(always)]
    unsafe fn gives_nothing<L: Lanes>(&self, _i: &Self::Point, _j: &L::Index) -> bool {
        false
    }

    /// The contributions to i and to each j_l of a group of pairs, lane by lane.
    ///
    /// # Safety
    /// Every j_l is below [`Self::points`], and the processor has `L`'s instructions.
    unsafe fn pairs<L: Lanes>(
        &self,
        i: &Self::Point,
        pairs: &LanePairs<L>,
    ) -> (SumLanes<Self, D, L>, SumLanes<Self, D, L>);
}

/// The per-chunk windows of a pair sum, kept from step to step (no allocation in the step).
#[derive(Debug, Default)]
pub struct SumWindows<T> {
    windows: Vec<Vec<T>>,
}

impl<D: Dim> NeighbourLists<D> {
    /// `out[i] = finish(i, sum over the pairs of i of what i receives)` for every point: four
    /// pairs at a time where the processor has AVX2, else one at a time (the same bits).
    pub fn pair_sums<P: PairTerm<D>>(
        &self,
        term: &P,
        scratch: &mut SumWindows<P::Sum>,
        out: &mut [P::Sum],
        finish: impl Fn(usize, P::Sum) -> P::Sum + Sync + Send,
    ) {
        self.accumulate_all(term, &Dense, scratch, out.len());
        self.combine(scratch, out, finish);
    }

    /// `out[k]` = the sum of the k-th ranked point, where point p is ranked when
    /// `rank[p + 1] > rank[p]` (`rank` counts the ranked points before each point, one entry
    /// more than there are points): bitwise what [`Self::pair_sums`] gives that point, without
    /// forming the other points' sums. A sum that only a few points read (the walls'
    /// extrapolation) so skips the windows of all the rest.
    pub fn pair_sums_ranked<P: PairTerm<D>>(
        &self,
        term: &P,
        rank: &[u32],
        scratch: &mut SumWindows<P::Sum>,
        out: &mut [P::Sum],
    ) {
        let n = self.pos.len();
        assert_eq!(rank.len(), n + 1, "rank: one entry per point and one more");
        assert_eq!(
            out.len(),
            rank[n] as usize,
            "out: one slot per ranked point"
        );
        self.accumulate_all(term, &Ranked { rank }, scratch, n);
        self.combine_ranked(scratch, rank, out);
    }

    /// Every chunk's terms into its window ([`Windowing`]), four pairs at a time where the
    /// processor has AVX2, else one at a time (the same bits).
    fn accumulate_all<P: PairTerm<D>, W: Windowing<P::Sum>>(
        &self,
        term: &P,
        windowing: &W,
        scratch: &mut SumWindows<P::Sum>,
        n: usize,
    ) {
        let avx2 = crate::simd::has_avx2();
        let lanes = avx2 && LANES_ENABLED.load(std::sync::atomic::Ordering::Relaxed);
        let accumulate = |(chunk, window): (&HalfChunk<D::V>, &mut Vec<P::Sum>)| {
            #[cfg(target_arch = "x86_64")]
            if lanes {
                // SAFETY: the processor has AVX2.
                return unsafe { self.accumulate_avx2(chunk, term, windowing, window) };
            }
            // SAFETY: one lane is plain f64.
            crate::simd::with_avx2(avx2, || unsafe {
                self.accumulate::<f64, P, W>(chunk, term, windowing, window)
            });
        };
        let half = &self.half[..];
        scratch.windows.resize_with(half.len(), Vec::new);
        let windows = &mut scratch.windows[..];
        if self.inline_below(n) {
            half.iter().zip(windows.iter_mut()).for_each(accumulate);
        } else {
            half.par_iter()
                .zip(windows.par_iter_mut())
                .with_min_len(min_len(1))
                .for_each(accumulate);
        }
    }

    /// Each ranked point's windows added in chunk order, from +0.0.
    fn combine_ranked<S: Copy + Default + AddAssign + Send + Sync>(
        &self,
        scratch: &SumWindows<S>,
        rank: &[u32],
        out: &mut [S],
    ) {
        let (half, windows) = (&self.half[..], &scratch.windows[..]);
        let size = self.chunk_size;
        let combine = |(c, out): (usize, &mut [S])| {
            let base = c * size;
            let end = base + out.len();
            out.fill(S::default());
            for (chunk, window) in half.iter().zip(windows) {
                let w = &chunk.window;
                let (a, b) = (rank[w.start] as usize, rank[w.end] as usize);
                let (from, to) = (base.max(a), end.min(b));
                if from >= to {
                    continue;
                }
                // A window holds +0.0 wherever its chunk added nothing: adding it all is
                // adding the touched part.
                for (slot, &v) in out[from - base..to - base]
                    .iter_mut()
                    .zip(&window[from - a..])
                {
                    *slot += v;
                }
            }
        };
        for_each_out_chunk(self.inline_below(self.pos.len()), out, size, combine);
    }

    /// Each point's windows added in chunk order, then `finish`.
    fn combine<S: Copy + Default + AddAssign + Send + Sync>(
        &self,
        scratch: &SumWindows<S>,
        out: &mut [S],
        finish: impl Fn(usize, S) -> S + Sync + Send,
    ) {
        let half = &self.half[..];
        let inline = self.inline_below(out.len());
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
        for_each_out_chunk(inline, out, size, combine);
    }
}

/// `f((c, chunk c of out))` for the chunks of `size` of `out`, on the calling thread if
/// `inline`, else one rayon task per chunk.
fn for_each_out_chunk<S: Send>(
    inline: bool,
    out: &mut [S],
    size: usize,
    f: impl Fn((usize, &mut [S])) + Sync + Send,
) {
    if inline {
        out.chunks_mut(size).enumerate().for_each(f);
    } else {
        out.par_chunks_mut(size)
            .enumerate()
            .with_min_len(min_len(1))
            .for_each(f);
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

    impl PairTerm<D3> for Probe {
        type Sum = f64;
        type Point = ();
        fn points(&self) -> usize {
            usize::MAX
        }
        unsafe fn point(&self, _: usize) {}
        unsafe fn pairs<L: Lanes>(&self, _: &(), pairs: &LanePairs<L>) -> (L, L) {
            let x = crate::simd::dot::<D3, L>(&pairs.r_ji, &pairs.grad_ji);
            (x, L::splat(2.0) * x - L::splat(1e-3))
        }
    }

    /// [`Probe`] of one pair.
    fn probe(r: glam::DVec3, grad: glam::DVec3) -> (f64, f64) {
        let x = r.dot(grad);
        (x, 2.0 * x - 1e-3)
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
                    let (to_i, to_j) = probe(r, r * f);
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

    #[test]
    fn ranked_sums_are_the_sums_of_their_points_bit_for_bit() {
        let config = SceneConfig::load("dam_break_3d").unwrap();
        let mut sim = Simulation::<D3>::new(config).unwrap();
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let lists = sim.lists();
        let n = lists.pos.len();
        let mut all = vec![0.0; n];
        lists.pair_sums(&Probe, &mut SumWindows::default(), &mut all, |_, s| s);
        // Every third point and every wall point ranked, on one thread and on two.
        let kind = &sim.particles.kind;
        let chosen = |p: usize| p.is_multiple_of(3) || kind[p] != crate::particles::Kind::Fluid;
        let mut rank = vec![0u32];
        for p in 0..n {
            rank.push(rank[p] + u32::from(chosen(p)));
        }
        let expected: Vec<u64> = (0..n)
            .filter(|&p| chosen(p))
            .map(|p| all[p].to_bits())
            .collect();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut ranked = vec![f64::NAN; rank[n] as usize];
            pool.install(|| {
                lists.pair_sums_ranked(&Probe, &rank, &mut SumWindows::default(), &mut ranked)
            });
            let got: Vec<u64> = ranked.iter().map(|x| x.to_bits()).collect();
            assert!(got == expected, "ranked sums differ on {threads} threads");
        }
        assert!(expected.iter().any(|&b| f64::from_bits(b) != 0.0));
    }
}
