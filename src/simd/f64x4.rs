//! Four lanes of f64 in a 256-bit AVX2 register.
//!
//! The loops build their small arrays element by element, not with `array::map`: where the
//! compiler did not inline the `try_map` behind `map`, every group made calls, and the 3D sums
//! ran 10-15 % slower after changes in unrelated modules.

#![cfg(target_arch = "x86_64")]

use super::lanes::{components, Axes, Lanes};
use crate::dim::Vector;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four f64 lanes. A value exists only on a processor with AVX2, which is what makes the safe
/// operations below sound: the type is the crate's own, and the pair sums make its values only
/// behind [`crate::simd::has_avx2`], in code compiled for AVX2.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x4(__m256d);

macro_rules! binary {
    ($trait:ident, $method:ident, $op:ident) => {
        impl $trait for F64x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                // SAFETY: an F64x4 exists only where the processor has AVX2.
                Self(unsafe { $op(self.0, other.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for F64x4 {
    type Output = Self;
    /// The sign bits flipped, as `-x` of an f64.
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: AVX2, as above.
        Self(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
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

/// The four lanes as an array.
#[inline(always)]
fn stored(x: F64x4) -> [f64; 4] {
    let mut a = [0.0; 4];
    // SAFETY: AVX2, as above; `a` holds four f64.
    unsafe { _mm256_storeu_pd(a.as_mut_ptr(), x.0) };
    a
}

impl Lanes for F64x4 {
    const WIDTH: usize = 4;
    type Index = [u32; 4];
    /// All ones in a set lane.
    type Mask = __m256d;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: AVX2, as above (the pair sums call this only in their AVX2 path).
        Self(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn lt(self, other: Self) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0) }
    }
    #[inline(always)]
    fn gt(self, other: Self) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, other.0) }
    }
    #[inline(always)]
    fn select(mask: __m256d, x: Self, y: Self) -> Self {
        Self(unsafe { _mm256_blendv_pd(y.0, x.0, mask) })
    }
    #[inline(always)]
    fn and(self, mask: __m256d) -> Self {
        Self(unsafe { _mm256_and_pd(self.0, mask) })
    }
    #[inline(always)]
    fn any(mask: __m256d) -> bool {
        unsafe { _mm256_movemask_pd(mask) != 0 }
    }
    #[inline(always)]
    fn first(n: usize) -> __m256d {
        unsafe {
            _mm256_castsi256_pd(_mm256_cmpgt_epi64(
                _mm256_set1_epi64x(n as i64),
                _mm256_setr_epi64x(0, 1, 2, 3),
            ))
        }
    }
    #[inline(always)]
    fn mask_of(j: &[u32; 4], f: impl Fn(usize) -> bool) -> __m256d {
        let m = [
            -i64::from(f(j[0] as usize)),
            -i64::from(f(j[1] as usize)),
            -i64::from(f(j[2] as usize)),
            -i64::from(f(j[3] as usize)),
        ];
        unsafe { _mm256_castsi256_pd(_mm256_loadu_si256(m.as_ptr().cast())) }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = stored(self);
        let m = [f(a[0]), f(a[1]), f(a[2]), f(a[3])];
        Self(unsafe { _mm256_loadu_pd(m.as_ptr()) })
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        stored(self)[l]
    }
    #[inline(always)]
    fn index(j: &[u32; 4], l: usize) -> usize {
        j[l] as usize
    }

    #[inline(always)]
    unsafe fn group(second: &[u32], factor: &[f64], s: usize) -> ([u32; 4], Self) {
        if s + 4 <= second.len() {
            // SAFETY: s + 4 <= second.len() = factor.len().
            let j = four_indices(second.as_ptr().add(s));
            (j, Self(_mm256_loadu_pd(factor.as_ptr().add(s))))
        } else {
            // The chunk's last pairs: the spare lanes repeat the last one.
            let last = |l: usize| (s + l).min(second.len() - 1);
            let f = [
                factor[last(0)],
                factor[last(1)],
                factor[last(2)],
                factor[last(3)],
            ];
            (
                [
                    second[last(0)],
                    second[last(1)],
                    second[last(2)],
                    second[last(3)],
                ],
                Self(_mm256_loadu_pd(f.as_ptr())),
            )
        }
    }

    /// Four scalar loads: on the machines measured they beat the AVX2 gather instruction.
    #[inline(always)]
    unsafe fn gather(column: &[f64], j: &[u32; 4]) -> Self {
        Self(_mm256_set_pd(
            *column.get_unchecked(j[3] as usize),
            *column.get_unchecked(j[2] as usize),
            *column.get_unchecked(j[1] as usize),
            *column.get_unchecked(j[0] as usize),
        ))
    }

    /// x and y by [`gather_two`], z on its own.
    #[inline(always)]
    unsafe fn gather_vectors<V: Vector>(v: &[V], j: &[u32; 4]) -> Axes<Self> {
        // glam's vectors are #[repr(C)] structs of their f64: x and y lie side by side.
        let n = components::<V>();
        let mut g = [Self(_mm256_setzero_pd()); 3];
        let [x, y] = gather_two(v.as_ptr().cast::<f64>(), n, j);
        (g[0], g[1]) = (Self(x), Self(y));
        if n == 3 {
            g[2] = Self(_mm256_set_pd(
                v.get_unchecked(j[3] as usize).comp(2),
                v.get_unchecked(j[2] as usize).comp(2),
                v.get_unchecked(j[1] as usize).comp(2),
                v.get_unchecked(j[0] as usize).comp(2),
            ));
        }
        g
    }

    #[inline(always)]
    unsafe fn add_scalar(
        own: &mut f64,
        window: &mut [f64],
        lo: usize,
        j: &[u32; 4],
        to_i: Self,
        to_j: Self,
    ) {
        let (ti, tj) = (stored(to_i), stored(to_j));
        for l in 0..4 {
            *own += ti[l];
            *window.get_unchecked_mut(j[l] as usize - lo) += tj[l];
        }
    }

    /// The lanes transposed in registers, x and y of each added as one 128-bit pair (each
    /// lane's IEEE addition is the scalar one), z on its own.
    #[inline(always)]
    unsafe fn add_vector<V: Vector>(
        own: &mut V,
        window: &mut [V],
        lo: usize,
        j: &[u32; 4],
        to_i: &Axes<Self>,
        to_j: &Axes<Self>,
    ) {
        // glam's vectors are #[repr(C)] structs of their f64: x and y lie side by side.
        let n = components::<V>();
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
        let (xy_i, xy_j) = (
            transpose(to_i[0].0, to_i[1].0),
            transpose(to_j[0].0, to_j[1].0),
        );
        let (mut zi, mut zj) = ([0.0; 4], [0.0; 4]);
        if n == 3 {
            (zi, zj) = (stored(to_i[2]), stored(to_j[2]));
        }
        let own = (own as *mut V).cast::<f64>();
        let base = window.as_mut_ptr();
        let mut own_xy = _mm_loadu_pd(own);
        let mut own_z = if n == 3 { *own.add(2) } else { 0.0 };
        for l in 0..4 {
            own_xy = _mm_add_pd(own_xy, xy_i[l]);
            let w = base.add(j[l] as usize - lo).cast::<f64>();
            _mm_storeu_pd(w, _mm_add_pd(_mm_loadu_pd(w), xy_j[l]));
            if n == 3 {
                own_z += zi[l];
                *w.add(2) += zj[l];
            }
        }
        _mm_storeu_pd(own, own_xy);
        if n == 3 {
            *own.add(2) = own_z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D3;
    use crate::simd::{dot, has_avx2, negated, scaled};

    /// Values of many magnitudes and both signs (a fixed LCG), zeros among them.
    fn values(n: usize) -> Vec<f64> {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        (0..n)
            .map(|k| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let unit = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                if k % 17 == 0 {
                    0.0
                } else {
                    unit * 10f64.powi((x % 9) as i32 - 4)
                }
            })
            .collect()
    }

    /// Every lane of every operation is the f64 operation, bit for bit, and the r_ji form of a
    /// term is the r_ij form: grad_ij k = -(grad_ji k) and r_ij . b = -(r_ji . b) exactly, but
    /// for the sign of a zero.
    #[test]
    fn each_lane_is_the_f64_operation_bit_for_bit() {
        if !has_avx2() {
            return;
        }
        #[target_feature(enable = "avx2")]
        unsafe fn check(v: &[f64]) {
            let j = [3u32, 0, 7, 5];
            let (a, b) = (F64x4::gather(v, &j), F64x4::gather(&v[8..], &j));
            type Op = fn(f64, f64) -> f64;
            let ops: [(F64x4, Op); 5] = [
                (a + b, |x, y| x + y),
                (a - b, |x, y| x - y),
                (a * b, |x, y| x * y),
                (a / b, |x, y| x / y),
                (
                    F64x4::select(a.lt(b), a, -b),
                    |x, y| if x < y { x } else { -y },
                ),
            ];
            for (wide, op) in ops {
                for l in 0..4 {
                    let (x, y) = (v[j[l] as usize], v[8 + j[l] as usize]);
                    assert_eq!(wide.lane(l).to_bits(), op(x, y).to_bits(), "{x} {y}");
                }
            }
            for l in 0..4 {
                let x = v[j[l] as usize].abs();
                assert_eq!(F64x4::splat(x).sqrt().lane(l).to_bits(), x.sqrt().to_bits());
            }
            // Equal, but for the sign of a zero (+0.0 == -0.0).
            let same = |x: f64, y: f64| x == y;
            let r_ij = [a, b, a * b];
            let r_ji = negated::<D3, F64x4>(&r_ij);
            let k = F64x4::gather(&v[16..], &j);
            let (by_ij, by_ji) = (
                scaled::<D3, F64x4>(&r_ij, k),
                negated::<D3, F64x4>(&scaled::<D3, F64x4>(&r_ji, k)),
            );
            let (d_ij, d_ji) = (
                dot::<D3, F64x4>(&r_ij, &[k; 3]),
                dot::<D3, F64x4>(&r_ji, &[k; 3]),
            );
            for l in 0..4 {
                for axis in 0..3 {
                    assert!(same(by_ij[axis].lane(l), by_ji[axis].lane(l)));
                }
                assert!(same(d_ij.lane(l), -d_ji.lane(l)));
            }
        }
        let v = values(4000);
        for start in (0..v.len() - 32).step_by(24) {
            // SAFETY: the processor has AVX2, and every index is within the slices.
            unsafe { check(&v[start..start + 32]) };
        }
    }
}
