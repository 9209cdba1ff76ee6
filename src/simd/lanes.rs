//! The lane abstraction: a pair term is written once over [`Lanes`] and compiled for one pair
//! at a time (`f64`) or for four (`F64x4`, AVX2), as simba's `SimdReal` serves rapier's
//! constraints and GROMACS instantiates one nbnxm kernel per SIMD width.
//!
//! Each operation is the IEEE operation of `f64` in every lane (Rust never fuses a multiply and
//! an add, and the wide forms are the same single instructions per lane), so a body gives the
//! same bits in every lane of any width as it gives pair by pair.

use crate::dim::{Dim, Vector};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Up to three components of lanes, by axis; zero past the dimension.
pub type Axes<L> = [L; 3];

/// Lanes of f64, one pair in each.
///
/// A wide implementation's values exist only on a processor that has its instructions: the
/// pair sums make them only behind the run-time check ([`crate::simd::has_avx2`]).
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The number of lanes.
    const WIDTH: usize;
    /// The second points of a group, one a lane.
    type Index: Copy;
    /// A truth value a lane.
    type Mask: Copy;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// The IEEE square root of every lane.
    fn sqrt(self) -> Self;
    /// Where `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// Where `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `x` where `mask` is set, `y` elsewhere.
    fn select(mask: Self::Mask, x: Self, y: Self) -> Self;
    /// `self` where `mask` is set, +0.0 elsewhere (the bits and-ed, no branch).
    fn and(self, mask: Self::Mask) -> Self;
    /// Whether any lane of `mask` is set.
    fn any(mask: Self::Mask) -> bool;
    /// Set in the lanes below `n`.
    fn first(n: usize) -> Self::Mask;
    /// `f` of each lane's second point.
    fn mask_of(j: &Self::Index, f: impl Fn(usize) -> bool) -> Self::Mask;
    /// `f` of each lane.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    /// The second point of lane `l`.
    fn index(j: &Self::Index, l: usize) -> usize;

    /// The group of pairs from `s` on of the chunk's `second` and `factor`: their second
    /// points and factors f_ij. The lanes past the pairs the caller uses take the chunk's next
    /// pairs or, at its end, repeat its last.
    ///
    /// # Safety
    /// `s < second.len() == factor.len()`.
    unsafe fn group(second: &[u32], factor: &[f64], s: usize) -> (Self::Index, Self);

    /// `column[j_l]`, unchecked.
    ///
    /// # Safety
    /// Every `j_l` is within `column`.
    unsafe fn gather(column: &[f64], j: &Self::Index) -> Self;

    /// `v[j_l]` by axis, unchecked (zero past the vectors' dimension).
    ///
    /// # Safety
    /// Every `j_l` is within `v`.
    unsafe fn gather_vectors<V: Vector>(v: &[V], j: &Self::Index) -> Axes<Self>;

    /// Adds the lanes of `to_i` to `own` and of `to_j` to `window[j_l - lo]`, a pair at a time
    /// in lane order, as a loop over the pairs adds them.
    ///
    /// # Safety
    /// Every `j_l - lo` indexes `window`.
    unsafe fn add_scalar(
        own: &mut f64,
        window: &mut [f64],
        lo: usize,
        j: &Self::Index,
        to_i: Self,
        to_j: Self,
    );

    /// [`Self::add_scalar`] for vector sums.
    ///
    /// # Safety
    /// As [`Self::add_scalar`].
    unsafe fn add_vector<V: Vector>(
        own: &mut V,
        window: &mut [V],
        lo: usize,
        j: &Self::Index,
        to_i: &Axes<Self>,
        to_j: &Axes<Self>,
    );
}

/// The number of f64 components of `V` (glam's vectors are `#[repr(C)]` structs of them).
#[inline(always)]
pub const fn components<V: Vector>() -> usize {
    std::mem::size_of::<V>() / 8
}

/// `x` by axis, splatted.
#[inline(always)]
pub fn splat_vector<D: Dim, L: Lanes>(x: D::V) -> Axes<L> {
    let mut a = [L::splat(0.0); 3];
    for (axis, a) in a.iter_mut().enumerate().take(D::N) {
        *a = L::splat(x.comp(axis));
    }
    a
}

/// `a - x` by axis, with the first point's `x` as the subtrahend.
#[inline(always)]
pub fn minus<D: Dim, L: Lanes>(a: &Axes<L>, x: D::V) -> Axes<L> {
    let mut d = *a;
    for (axis, d) in d.iter_mut().enumerate().take(D::N) {
        *d = *d - L::splat(x.comp(axis));
    }
    d
}

/// a . b over the first `D::N` axes, summed left to right as glam's `dot` does.
#[inline(always)]
pub fn dot<D: Dim, L: Lanes>(a: &Axes<L>, b: &Axes<L>) -> L {
    let mut d = a[0] * b[0] + a[1] * b[1];
    if D::N == 3 {
        d = d + a[2] * b[2];
    }
    d
}

/// `a k` by axis.
#[inline(always)]
pub fn scaled<D: Dim, L: Lanes>(a: &Axes<L>, k: L) -> Axes<L> {
    let mut s = *a;
    for (axis, s) in s.iter_mut().enumerate().take(D::N) {
        *s = a[axis] * k;
    }
    s
}

/// `-a` by axis: the sign bits flipped, an exact negation.
#[inline(always)]
pub fn negated<D: Dim, L: Lanes>(a: &Axes<L>) -> Axes<L> {
    let mut n = *a;
    for (axis, n) in n.iter_mut().enumerate().take(D::N) {
        *n = -a[axis];
    }
    n
}

/// `a` where `mask` is set, +0.0 elsewhere, by axis.
#[inline(always)]
pub fn and_axes<L: Lanes>(a: &Axes<L>, mask: L::Mask) -> Axes<L> {
    [a[0].and(mask), a[1].and(mask), a[2].and(mask)]
}

/// Lane `l` of `a` as a vector.
#[inline(always)]
pub fn vector_lane<V: Vector, L: Lanes>(a: &Axes<L>, l: usize) -> V {
    let mut v = V::ZERO;
    for (axis, a) in a.iter().enumerate().take(components::<V>()) {
        v.set_comp(axis, a.lane(l));
    }
    v
}

/// One pair at a time.
impl Lanes for f64 {
    const WIDTH: usize = 1;
    type Index = usize;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, x: Self, y: Self) -> Self {
        if mask {
            x
        } else {
            y
        }
    }
    #[inline(always)]
    fn and(self, mask: bool) -> Self {
        // A mask rather than a branch (which the compiler would put around what computes
        // `self`, such as a division): the masks follow no pattern a predictor learns.
        f64::from_bits(self.to_bits() & u64::from(mask).wrapping_neg())
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn first(n: usize) -> bool {
        n > 0
    }
    #[inline(always)]
    fn mask_of(&j: &usize, f: impl Fn(usize) -> bool) -> bool {
        f(j)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn index(&j: &usize, _: usize) -> usize {
        j
    }

    #[inline(always)]
    unsafe fn group(second: &[u32], factor: &[f64], s: usize) -> (usize, f64) {
        (*second.get_unchecked(s) as usize, *factor.get_unchecked(s))
    }

    #[inline(always)]
    unsafe fn gather(column: &[f64], &j: &usize) -> Self {
        *column.get_unchecked(j)
    }

    #[inline(always)]
    unsafe fn gather_vectors<V: Vector>(v: &[V], &j: &usize) -> Axes<Self> {
        let v = *v.get_unchecked(j);
        let mut a = [0.0; 3];
        for (axis, a) in a.iter_mut().enumerate().take(components::<V>()) {
            *a = v.comp(axis);
        }
        a
    }

    #[inline(always)]
    unsafe fn add_scalar(
        own: &mut f64,
        window: &mut [f64],
        lo: usize,
        &j: &usize,
        to_i: f64,
        to_j: f64,
    ) {
        *own += to_i;
        *window.get_unchecked_mut(j - lo) += to_j;
    }

    #[inline(always)]
    unsafe fn add_vector<V: Vector>(
        own: &mut V,
        window: &mut [V],
        lo: usize,
        &j: &usize,
        to_i: &Axes<f64>,
        to_j: &Axes<f64>,
    ) {
        *own += vector_lane::<V, f64>(to_i, 0);
        *window.get_unchecked_mut(j - lo) += vector_lane::<V, f64>(to_j, 0);
    }
}
