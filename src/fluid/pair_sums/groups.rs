//! One chunk's pairs in groups of a lane width: a first point's pairs are taken `L::WIDTH` at a
//! time, each pair in its own lane, the second points' data gathered by index.
//!
//! Every lane does the term's operations in one order whatever the width, and the lanes'
//! results are then added to the sums one pair at a time in pair order, as a loop over the
//! pairs adds them: the four-lane sums are the pair-by-pair sums bit for bit
//! (`lanes_match_the_pair_by_pair_sums_bit_for_bit` in `sim/tests.rs`). A group short of a full width
//! fills its spare lanes with the chunk's next pairs (or, at the chunk's end, its last pair
//! again) and adds +0.0 from them, which changes no sum.

use super::{LanePairs, NeighbourLists, PairTerm, Sum};
use crate::dim::Dim;
use crate::neighbours::{HalfChunk, MinimumImage};
use crate::simd::{minus, Lanes};

/// [`MinimumImage::apply`] on one axis of lanes: x + shift, the shift selected.
#[inline(always)]
fn image_axis<L: Lanes>(image: &MinimumImage, axis: usize, x: L) -> L {
    let (half, len) = image.axis(axis);
    let above = x.gt(L::splat(half));
    let below = x.lt(L::splat(-half));
    let zero = L::splat(0.0);
    let shift = L::select(above, L::splat(-len), L::select(below, L::splat(len), zero));
    x + shift
}

/// Where a chunk's sums go: [`Dense`], a window over every point the chunk's pairs touch, or
/// [`Ranked`], one over the ranked points among them only. Either adds the same terms in the
/// same order to each point it keeps.
pub(super) trait Windowing<S: Sum>: Sync {
    /// `window` sized for `chunk` and zero where it will be read.
    fn clear<V>(&self, chunk: &HalfChunk<V>, window: &mut Vec<S>);

    /// Adds the first `used` lanes of `to_i` to `own` and of `to_j` to the window's slots of
    /// the j_l, in lane order.
    ///
    /// # Safety
    /// Every j_l lies in the chunk's window, which starts at point `lo`.
    #[allow(clippy::too_many_arguments)]
    unsafe fn add<L: Lanes>(
        &self,
        own: &mut S,
        window: &mut [S],
        lo: usize,
        j: &L::Index,
        to_i: &S::Lanes<L>,
        to_j: &S::Lanes<L>,
        used: usize,
    );

    /// Adds the first point's own sum to its slot.
    fn close(&self, window: &mut [S], lo: usize, i: usize, own: S);
}

/// Every point of the chunk's window has a slot.
pub(super) struct Dense;

impl<S: Sum> Windowing<S> for Dense {
    #[inline(always)]
    fn clear<V>(&self, chunk: &HalfChunk<V>, window: &mut Vec<S>) {
        chunk.clear_window(window);
    }

    #[inline(always)]
    unsafe fn add<L: Lanes>(
        &self,
        own: &mut S,
        window: &mut [S],
        lo: usize,
        j: &L::Index,
        to_i: &S::Lanes<L>,
        to_j: &S::Lanes<L>,
        _used: usize,
    ) {
        // The spare lanes hold +0.0 (masked), which changes no sum.
        S::add_lanes::<L>(own, window, lo, j, to_i, to_j);
    }

    #[inline(always)]
    fn close(&self, window: &mut [S], lo: usize, i: usize, own: S) {
        window[i - lo] += own;
    }
}

/// Only the ranked points have slots: point p is ranked when `rank[p + 1] > rank[p]`, and its
/// slot is `rank[p]` less the rank of the window's start (`rank` counts the ranked points
/// before each point, `n + 1` entries). The unranked points' sums are not formed; the ranked
/// ones get the [`Dense`] additions less those of +0.0 (the spare lanes), so the same bits.
pub(super) struct Ranked<'a> {
    pub rank: &'a [u32],
}

impl Ranked<'_> {
    /// The slot of point `p` in a window starting at point `lo`, if `p` is ranked.
    #[inline(always)]
    unsafe fn slot(&self, p: usize, lo: usize) -> Option<usize> {
        let (r, next) = (*self.rank.get_unchecked(p), *self.rank.get_unchecked(p + 1));
        (next > r).then(|| (r - *self.rank.get_unchecked(lo)) as usize)
    }
}

impl<S: Sum> Windowing<S> for Ranked<'_> {
    #[inline(always)]
    fn clear<V>(&self, chunk: &HalfChunk<V>, window: &mut Vec<S>) {
        let w = &chunk.window;
        let len = (self.rank[w.end] - self.rank[w.start]) as usize;
        window.clear();
        window.resize(len, S::default());
    }

    #[inline(always)]
    unsafe fn add<L: Lanes>(
        &self,
        own: &mut S,
        window: &mut [S],
        lo: usize,
        j: &L::Index,
        to_i: &S::Lanes<L>,
        to_j: &S::Lanes<L>,
        used: usize,
    ) {
        for l in 0..used {
            *own += S::lane::<L>(to_i, l);
            if let Some(k) = self.slot(L::index(j, l), lo) {
                *window.get_unchecked_mut(k) += S::lane::<L>(to_j, l);
            }
        }
    }

    #[inline(always)]
    fn close(&self, window: &mut [S], lo: usize, i: usize, own: S) {
        // SAFETY: i and lo lie in the chunk's window, below the points `rank` counts.
        if let Some(k) = unsafe { self.slot(i, lo) } {
            window[k] += own;
        }
    }
}

impl<D: Dim> NeighbourLists<D> {
    /// [`Self::accumulate`] four pairs at a time.
    ///
    /// # Safety
    /// The processor has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn accumulate_avx2<P: PairTerm<D>, W: Windowing<P::Sum>>(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        windowing: &W,
        window: &mut Vec<P::Sum>,
    ) {
        self.accumulate::<crate::simd::F64x4, P, W>(chunk, term, windowing, window);
    }

    /// The terms of one chunk's pairs, summed into its window in pair order, `L::WIDTH` pairs
    /// at a time.
    ///
    /// # Safety
    /// The processor has `L`'s instructions (always, for one lane).
    #[inline(always)]
    pub(super) unsafe fn accumulate<L: Lanes, P: PairTerm<D>, W: Windowing<P::Sum>>(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        windowing: &W,
        window: &mut Vec<P::Sum>,
    ) {
        // The periodic axes as constants: the loop carries the image code of those axes only,
        // with no test per group (which the compiler left in the loop or hoisted out of it
        // as its inlining of the crate fell).
        let periodic = [0, 1, 2].map(|axis| self.image.axis(axis).1 != 0.0);
        macro_rules! on {
            ($x:literal, $y:literal, $z:literal) => {
                self.accumulate_on::<L, P, W, $x, $y, $z>(chunk, term, windowing, window)
            };
        }
        match periodic {
            [false, false, false] => on!(false, false, false),
            [true, false, false] => on!(true, false, false),
            [false, true, false] => on!(false, true, false),
            [false, false, true] => on!(false, false, true),
            [true, true, false] => on!(true, true, false),
            [true, false, true] => on!(true, false, true),
            [false, true, true] => on!(false, true, true),
            [true, true, true] => on!(true, true, true),
        }
    }

    /// [`Self::accumulate`] with the minimum image on the axes whose flag is set (the
    /// periodic ones).
    ///
    /// # Safety
    /// As [`Self::accumulate`].
    #[inline(always)]
    unsafe fn accumulate_on<
        L: Lanes,
        P: PairTerm<D>,
        W: Windowing<P::Sum>,
        const X: bool,
        const Y: bool,
        const Z: bool,
    >(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        windowing: &W,
        window: &mut Vec<P::Sum>,
    ) {
        let pos = &self.pos[..];
        let image = self.image;
        let lo = chunk.window.start;
        // The reads are unchecked: every point of the chunk's pairs lies in its window.
        assert!(chunk.window.end <= pos.len().min(term.points()));
        windowing.clear(chunk, window);
        let periodic = [X, Y, Z];
        let (all_j, all_f) = (&chunk.second[..], &chunk.factor[..]);
        for (i, range) in chunk.first_points() {
            // SAFETY: i lies in the window, below the arrays' lengths (asserted above).
            let (xi, p) = unsafe { (*pos.get_unchecked(i), term.point(i)) };
            let mut own = P::Sum::default();
            let mut s = range.start;
            while s < range.end {
                let n = (range.end - s).min(L::WIDTH);
                // SAFETY: s < range.end <= all_j.len() = all_f.len(). The lanes past n take
                // pairs of the chunk, whose points lie in its window, and their results are
                // masked to +0.0.
                let (j, f) = unsafe { L::group(all_j, all_f, s) };
                // SAFETY: the j_l are points of the window, below `term.points()`.
                if unsafe { term.gives_nothing::<L>(&p, &j) } {
                    s += n;
                    continue;
                }
                // SAFETY: the j_l are points of the window.
                let mut r_ji = minus::<D, L>(&unsafe { L::gather_vectors(pos, &j) }, xi);
                let mut grad_ji = [L::splat(0.0); 3];
                for axis in 0..D::N {
                    // On an open axis the image's x + 0.0 changes at most the sign of a zero,
                    // and no sum's bits depend on that sign (they start at +0.0). On a periodic
                    // one the image of -x is minus the image of x.
                    if periodic[axis] {
                        r_ji[axis] = image_axis(&image, axis, r_ji[axis]);
                    }
                    grad_ji[axis] = r_ji[axis] * f;
                }
                let pairs = LanePairs { j, r_ji, grad_ji };
                // SAFETY: the j_l are below `term.points()`, and the caller runs where the
                // processor has L's instructions.
                let (li, lj) = unsafe { term.pairs(&p, &pairs) };
                let (li, lj) = if L::WIDTH > 1 {
                    let used = L::first(n);
                    (P::Sum::masked(&li, used), P::Sum::masked(&lj, used))
                } else {
                    (li, lj)
                };
                // In pair order. SAFETY: the chunk's window spans every point of its pairs (it
                // is their minimum to maximum, `fill_half_chunk`), and `window` is sized for it.
                unsafe { windowing.add::<L>(&mut own, window, lo, &j, &li, &lj, n) };
                s += n;
            }
            windowing.close(window, lo, i, own);
        }
    }
}
