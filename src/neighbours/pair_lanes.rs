//! The pair sums four pairs at a time (AVX2): a first point's pairs are taken in groups of four,
//! each pair in its own lane of a 256-bit vector, the second points' data gathered by index.
//!
//! Every lane does the scalar term's operations in the scalar order (Rust never fuses a multiply
//! and an add), and the lanes' results are then added to the sums one pair at a time in pair
//! order, as the scalar loop adds them: the sums are the same bit for bit
//! (`lanes_match_the_scalar_sums` in `sim.rs`). A group short of four pairs fills its spare
//! lanes with the chunk's next pairs (or, at the chunk's end, its last pair again) and adds
//! +0.0 from them, which changes no sum.
//!
//! The loops build their small arrays element by element, not with `array::map`: where the
//! compiler did not inline the `try_map` behind `map`, every group made calls, and the 3D sums
//! ran 10-15 % slower after changes in unrelated modules.

#![cfg(target_arch = "x86_64")]

use super::half_pairs::HalfChunk;
use super::neighbour_lists::{MinimumImage, NeighbourLists};
use super::pair_sums::PairTerm;
use crate::dim::{Dim, Vector};
use std::arch::x86_64::*;

/// Four pairs (i, j_l) of one first point i, by lane, seen from j: the differences are
/// r_j - r_i, so that the first point's coordinates (and a term's u_i) are the subtrahend, which
/// the processor can read from memory, rather than registers held across the loop.
///
/// Each is the negation of the scalar term's r_i - r_j exactly (IEEE subtraction, the image's
/// shift and multiplication are symmetric in sign), except that where r_i = r_j it is +0.0
/// where the negation would be -0.0. No sum's bits depend on the sign of a zero: every sum
/// starts at +0.0, so it is never -0.0, and a zero term adds nothing either way.
pub struct FourPairs {
    /// The second points j_l.
    pub j: [u32; 4],
    /// r_j_l - r_i (minimum image), by axis; zero past `D::N`.
    pub r_ji: [__m256d; 3],
    /// grad psi_h(r_j_l - r_i) = (r_j_l - r_i) f_ij = -grad psi_ij, by axis; zero past `D::N`.
    pub grad_ji: [__m256d; 3],
}

/// Up to three components of four lanes: what four pairs give one of their points.
pub type LaneSums = [__m256d; 3];

/// A pair term with a four-lane form: [`PairTerm::pair`] for four pairs at once.
pub trait LaneTerm<D: Dim>: PairTerm<D::V> {
    /// What the four-lane form reads of the first point, once for all its pairs.
    type LanePoint: Copy;

    /// The first point's data, read without bounds checks.
    ///
    /// # Safety
    /// `i` indexes the term's arrays (is below [`Self::points`]).
    unsafe fn lane_point(&self, i: usize) -> Self::LanePoint;

    /// The contributions to i and to each j_l of four pairs, as [`PairTerm::pair`] computes
    /// them lane by lane, component by component.
    ///
    /// # Safety
    /// The processor has AVX2, and every j_l indexes the term's arrays.
    unsafe fn four_pairs(&self, i: &Self::LanePoint, pairs: &FourPairs) -> (LaneSums, LaneSums);

    /// The number of points the term's arrays hold (the shortest of them): every second point
    /// a gather reads is below it.
    fn points(&self) -> usize;

    /// Adds the four lanes of `to_i` to `own` and of `to_j` to `window[j_l - lo]`, a pair at a
    /// time in lane order: the scalar loop's additions ([`add_scalar_lanes`] or
    /// [`add_vector_lanes`]). A spare lane holds +0.0 ([`spare_lanes_zeroed`]), which changes
    /// no sum: every sum starts at +0.0, so it is never -0.0, and v + 0.0 = v for any other v.
    ///
    /// # Safety
    /// AVX2, and every `j_l - lo` indexes `window`.
    unsafe fn add_lanes(
        own: &mut Self::Sum,
        window: &mut [Self::Sum],
        lo: usize,
        j: &[u32; 4],
        to_i: &LaneSums,
        to_j: &LaneSums,
    );
}

/// The four indices from `p` on, as four scalar loads. Left to itself the compiler may load
/// them as one vector and extract each lane (vpextrd, two micro-ops and three cycles more on
/// the path of every gather of the group); volatile loads are never merged.
///
/// # Safety
/// `p .. p + 4` is readable.
#[inline(always)]
unsafe fn four_indices(p: *const u32) -> [u32; 4] {
    [
        p.read_volatile(),
        p.add(1).read_volatile(),
        p.add(2).read_volatile(),
        p.add(3).read_volatile(),
    ]
}

/// `sums` with the lanes from `n` on set to +0.0: what a group of `n` pairs adds, without a
/// branch on `n` (which varies from point to point in no pattern a predictor learns).
///
/// # Safety
/// AVX2.
#[inline(always)]
unsafe fn spare_lanes_zeroed(sums: LaneSums, n: usize) -> LaneSums {
    let used = _mm256_castsi256_pd(_mm256_cmpgt_epi64(
        _mm256_set1_epi64x(n as i64),
        _mm256_setr_epi64x(0, 1, 2, 3),
    ));
    [
        _mm256_and_pd(sums[0], used),
        _mm256_and_pd(sums[1], used),
        _mm256_and_pd(sums[2], used),
    ]
}

/// [`LaneTerm::add_lanes`] for a scalar sum (component 0 of the lanes).
///
/// # Safety
/// As [`LaneTerm::add_lanes`].
#[inline(always)]
pub unsafe fn add_scalar_lanes(
    own: &mut f64,
    window: &mut [f64],
    lo: usize,
    j: &[u32; 4],
    to_i: &LaneSums,
    to_j: &LaneSums,
) {
    let (mut ti, mut tj) = ([0.0; 4], [0.0; 4]);
    _mm256_storeu_pd(ti.as_mut_ptr(), to_i[0]);
    _mm256_storeu_pd(tj.as_mut_ptr(), to_j[0]);
    for l in 0..4 {
        *own += ti[l];
        *window.get_unchecked_mut(j[l] as usize - lo) += tj[l];
    }
}

/// [`LaneTerm::add_lanes`] for a vector sum: the lanes transposed in registers, x and y of
/// each added as one 128-bit pair (each lane's IEEE addition is the scalar one), z on its own.
///
/// # Safety
/// As [`LaneTerm::add_lanes`].
#[inline(always)]
pub unsafe fn add_vector_lanes<D: Dim>(
    own: &mut D::V,
    window: &mut [D::V],
    lo: usize,
    j: &[u32; 4],
    to_i: &LaneSums,
    to_j: &LaneSums,
) {
    // glam's vectors are #[repr(C)] structs of D::N f64: x and y lie side by side.
    const { assert!(std::mem::size_of::<D::V>() == 8 * D::N) };
    /// Lane l's (x, y) of the four lanes of `x` and `y`.
    #[inline(always)]
    unsafe fn transpose(x: __m256d, y: __m256d) -> [__m128d; 4] {
        let (even, odd) = (_mm256_unpacklo_pd(x, y), _mm256_unpackhi_pd(x, y));
        [
            _mm256_castpd256_pd128(even),
            _mm256_castpd256_pd128(odd),
            _mm256_extractf128_pd::<1>(even),
            _mm256_extractf128_pd::<1>(odd),
        ]
    }
    let (xy_i, xy_j) = (transpose(to_i[0], to_i[1]), transpose(to_j[0], to_j[1]));
    let (mut zi, mut zj) = ([0.0; 4], [0.0; 4]);
    if D::N == 3 {
        _mm256_storeu_pd(zi.as_mut_ptr(), to_i[2]);
        _mm256_storeu_pd(zj.as_mut_ptr(), to_j[2]);
    }
    let own = (own as *mut D::V).cast::<f64>();
    let base = window.as_mut_ptr();
    let mut own_xy = _mm_loadu_pd(own);
    let mut own_z = if D::N == 3 { *own.add(2) } else { 0.0 };
    for l in 0..4 {
        own_xy = _mm_add_pd(own_xy, xy_i[l]);
        let w = base.add(j[l] as usize - lo).cast::<f64>();
        _mm_storeu_pd(w, _mm_add_pd(_mm_loadu_pd(w), xy_j[l]));
        if D::N == 3 {
            own_z += zi[l];
            *w.add(2) += zj[l];
        }
    }
    _mm_storeu_pd(own, own_xy);
    if D::N == 3 {
        *own.add(2) = own_z;
    }
}

/// Column `v[j_l]` of four lanes. Four scalar loads: on the machines measured they beat the
/// AVX2 gather instruction.
///
/// # Safety
/// AVX2, and every `j_l` is within `v`.
#[inline(always)]
pub unsafe fn gather(v: &[f64], j: &[u32; 4]) -> __m256d {
    _mm256_set_pd(
        *v.get_unchecked(j[3] as usize),
        *v.get_unchecked(j[2] as usize),
        *v.get_unchecked(j[1] as usize),
        *v.get_unchecked(j[0] as usize),
    )
}

/// Component `axis` of `v[j_l]` of four lanes, for `v` of glam vectors.
///
/// # Safety
/// AVX2, every `j_l` within `v`, `axis < D::N`.
#[inline(always)]
pub unsafe fn gather_comp<D: Dim>(v: &[D::V], j: &[u32; 4], axis: usize) -> __m256d {
    _mm256_set_pd(
        v.get_unchecked(j[3] as usize).comp(axis),
        v.get_unchecked(j[2] as usize).comp(axis),
        v.get_unchecked(j[1] as usize).comp(axis),
        v.get_unchecked(j[0] as usize).comp(axis),
    )
}

/// The f64 at `base + stride * j_l` and the one after it, of four lanes: each point's two
/// values are one 128-bit load, two points' loads are put side by side and unpacked into the
/// two columns (four loads where gathering each column on its own takes eight).
///
/// # Safety
/// AVX2, and both values of every `j_l` are readable.
#[inline(always)]
unsafe fn gather_two(base: *const f64, stride: usize, j: &[u32; 4]) -> [__m256d; 2] {
    let at = |l: usize| _mm_loadu_pd(base.add(stride * j[l] as usize));
    // [a0, b0, a2, b2] and [a1, b1, a3, b3].
    let even = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(at(0)), at(2));
    let odd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(at(1)), at(3));
    [_mm256_unpacklo_pd(even, odd), _mm256_unpackhi_pd(even, odd)]
}

/// `v[j_l]` by axis, of four lanes (zero past `D::N`): x and y by [`gather_two`], z on its own.
///
/// # Safety
/// AVX2, and every `j_l` is within `v`.
#[inline(always)]
pub unsafe fn gather_vectors<D: Dim>(v: &[D::V], j: &[u32; 4]) -> [__m256d; 3] {
    // glam's vectors are #[repr(C)] structs of D::N f64: x and y lie side by side.
    const { assert!(std::mem::size_of::<D::V>() == 8 * D::N) };
    let mut g = [_mm256_setzero_pd(); 3];
    [g[0], g[1]] = gather_two(v.as_ptr().cast::<f64>(), D::N, j);
    if D::N == 3 {
        g[2] = gather_comp::<D>(v, j, 2);
    }
    g
}

/// `a - v[j_l]` by axis, of four lanes (zero past `D::N`): the scalar `a - v[j]`.
///
/// # Safety
/// AVX2, and every `j_l` is within `v`.
#[inline(always)]
pub unsafe fn difference<D: Dim>(a: D::V, v: &[D::V], j: &[u32; 4]) -> [__m256d; 3] {
    let g = gather_vectors::<D>(v, j);
    let mut d = [_mm256_setzero_pd(); 3];
    for (axis, d) in d.iter_mut().enumerate().take(D::N) {
        *d = _mm256_sub_pd(_mm256_set1_pd(a.comp(axis)), g[axis]);
    }
    d
}

/// `v[j_l] - a` by axis, of four lanes (zero past `D::N`): [`difference`] negated (but for the
/// sign of a zero, see [`FourPairs`]), with `a` as the subtrahend.
///
/// # Safety
/// AVX2, and every `j_l` is within `v`.
#[inline(always)]
pub unsafe fn negated_difference<D: Dim>(a: D::V, v: &[D::V], j: &[u32; 4]) -> [__m256d; 3] {
    let g = gather_vectors::<D>(v, j);
    let mut d = [_mm256_setzero_pd(); 3];
    for (axis, d) in d.iter_mut().enumerate().take(D::N) {
        *d = _mm256_sub_pd(g[axis], _mm256_set1_pd(a.comp(axis)));
    }
    d
}

/// a . b over the first `D::N` axes, summed left to right as glam's `dot` does.
///
/// # Safety
/// The processor has AVX.
#[inline(always)]
pub unsafe fn dot<D: Dim>(a: &[__m256d; 3], b: &[__m256d; 3]) -> __m256d {
    let mut d = _mm256_add_pd(_mm256_mul_pd(a[0], b[0]), _mm256_mul_pd(a[1], b[1]));
    if D::N == 3 {
        d = _mm256_add_pd(d, _mm256_mul_pd(a[2], b[2]));
    }
    d
}

/// `x` where `mask` (all ones per lane) is set, `y` elsewhere.
///
/// # Safety
/// The processor has AVX.
#[inline(always)]
pub unsafe fn select(mask: __m256d, x: __m256d, y: __m256d) -> __m256d {
    _mm256_blendv_pd(y, x, mask)
}

/// [`MinimumImage::apply`] on one axis of four lanes: x + shift, the shift selected.
#[inline(always)]
pub(super) unsafe fn image_axis(image: &MinimumImage, axis: usize, x: __m256d) -> __m256d {
    let (half, len) = image.axis(axis);
    let above = _mm256_cmp_pd::<_CMP_GT_OQ>(x, _mm256_set1_pd(half));
    let below = _mm256_cmp_pd::<_CMP_LT_OQ>(x, _mm256_set1_pd(-half));
    let zero = _mm256_setzero_pd();
    let shift = select(
        above,
        _mm256_set1_pd(-len),
        select(below, _mm256_set1_pd(len), zero),
    );
    _mm256_add_pd(x, shift)
}

impl<D: Dim> NeighbourLists<D> {
    /// [`NeighbourLists::accumulate`] four pairs at a time.
    ///
    /// # Safety
    /// The processor has AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn accumulate_lanes<P: LaneTerm<D>>(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        window: &mut Vec<P::Sum>,
    ) {
        // The periodic axes as constants: the loop carries the image code of those axes only,
        // with no test per group (which the compiler left in the loop or hoisted out of it
        // as its inlining of the crate fell).
        let periodic = [0, 1, 2].map(|axis| self.image.axis(axis).1 != 0.0);
        match periodic {
            [false, false, false] => {
                self.accumulate_lanes_on::<P, false, false, false>(chunk, term, window)
            }
            [true, false, false] => {
                self.accumulate_lanes_on::<P, true, false, false>(chunk, term, window)
            }
            [false, true, false] => {
                self.accumulate_lanes_on::<P, false, true, false>(chunk, term, window)
            }
            [false, false, true] => {
                self.accumulate_lanes_on::<P, false, false, true>(chunk, term, window)
            }
            [true, true, false] => {
                self.accumulate_lanes_on::<P, true, true, false>(chunk, term, window)
            }
            [true, false, true] => {
                self.accumulate_lanes_on::<P, true, false, true>(chunk, term, window)
            }
            [false, true, true] => {
                self.accumulate_lanes_on::<P, false, true, true>(chunk, term, window)
            }
            [true, true, true] => {
                self.accumulate_lanes_on::<P, true, true, true>(chunk, term, window)
            }
        }
    }

    /// [`Self::accumulate_lanes`] with the minimum image on the axes whose flag is set (the
    /// periodic ones).
    ///
    /// # Safety
    /// The processor has AVX2.
    #[inline(always)]
    unsafe fn accumulate_lanes_on<P: LaneTerm<D>, const X: bool, const Y: bool, const Z: bool>(
        &self,
        chunk: &HalfChunk<D::V>,
        term: &P,
        window: &mut Vec<P::Sum>,
    ) {
        let pos = &self.pos[..];
        let image = self.image;
        let lo = chunk.window.start;
        // The gathers read unchecked: every point of the chunk's pairs lies in its window.
        assert!(chunk.window.end <= pos.len().min(term.points()));
        chunk.clear_window(window);
        let periodic = [X, Y, Z];
        let (all_j, all_f) = (&chunk.second[..], &chunk.factor[..]);
        for (i, range) in chunk.first_points() {
            // SAFETY: i lies in the window, below the arrays' lengths (asserted above).
            let (xi, p) = (*pos.get_unchecked(i), term.lane_point(i));
            let mut own = P::Sum::default();
            let mut s = range.start;
            while s < range.end {
                let n = (range.end - s).min(4);
                let (j, f) = if s + 4 <= all_j.len() {
                    // The lanes past n take the chunk's next pairs: points of its window, whose
                    // results are zeroed.
                    // SAFETY: s + 4 <= all_j.len() = all_f.len().
                    let j = four_indices(all_j.as_ptr().add(s));
                    (j, _mm256_loadu_pd(all_f.as_ptr().add(s)))
                } else {
                    // The chunk's last pairs: the spare lanes repeat the last one.
                    let last = |l: usize| s + l.min(n - 1);
                    let f = [
                        all_f[last(0)],
                        all_f[last(1)],
                        all_f[last(2)],
                        all_f[last(3)],
                    ];
                    (
                        [
                            all_j[last(0)],
                            all_j[last(1)],
                            all_j[last(2)],
                            all_j[last(3)],
                        ],
                        _mm256_loadu_pd(f.as_ptr()),
                    )
                };
                let mut r_ji = negated_difference::<D>(xi, pos, &j);
                let mut grad_ji = [_mm256_setzero_pd(); 3];
                for axis in 0..D::N {
                    // On an open axis the image's x + 0.0 changes at most the sign of a zero,
                    // and no sum's bits depend on that sign (they start at +0.0). On a periodic
                    // one the image of -x is minus the image of x.
                    if periodic[axis] {
                        r_ji[axis] = image_axis(&image, axis, r_ji[axis]);
                    }
                    grad_ji[axis] = _mm256_mul_pd(r_ji[axis], f);
                }
                let pairs = FourPairs { j, r_ji, grad_ji };
                let (li, lj) = term.four_pairs(&p, &pairs);
                let (li, lj) = (spare_lanes_zeroed(li, n), spare_lanes_zeroed(lj, n));
                // In pair order. SAFETY: the chunk's window spans every point of its pairs (it
                // is their minimum to maximum, `fill_half_chunk`), and `window` is that long.
                P::add_lanes(&mut own, window, lo, &j, &li, &lj);
                s += n;
            }
            window[i - lo] += own;
        }
    }
}
