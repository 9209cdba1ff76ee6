//! The support test of a block of candidates: |r|^2 against the support squared, scalar or
//! four lanes at a time with AVX2 (the same bits: each lane does the scalar operations in the
//! scalar order, and Rust never fuses a multiply and an add).

use super::columns::LANES;
use crate::dim::{Dim, Vector};

/// Candidates tested per mask.
pub(in crate::neighbours) const BLOCK: usize = 64;

/// Whether a run's seam shift is not zero. Without one the shift is not added: adding 0.0 to
/// c - x changes at most the sign of a zero, which squaring removes, so |r|^2 has the same
/// bits.
#[inline(always)]
pub(in crate::neighbours) fn crosses_seam(seam: &[f64; 3]) -> bool {
    *seam != [0.0; 3]
}

/// The support test of one block: |r|^2 = x*x + y*y (+ z*z) summed left to right, as
/// [`Vector::length_squared`] does, against the support squared.
#[derive(Clone, Copy)]
pub(in crate::neighbours) struct Inside {
    pub(super) centre: [f64; 3],
    pub(super) seam: [f64; 3],
    pub(super) support2: f64,
    /// Whether the AVX-512 scan of a 3D build stores every group, without a branch on
    /// whether it kept a candidate ([`CandidateScan::every_group`]).
    pub(super) every_group: bool,
}

/// Each of the three coordinates in every lane of a 256-bit vector. Written out rather than
/// with `array::map`, whose `try_map` the compiler does not always inline (pair_lanes.rs).
///
/// # Safety
/// The processor has AVX.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) unsafe fn splat4(v: [f64; 3]) -> [std::arch::x86_64::__m256d; 3] {
    use std::arch::x86_64::_mm256_set1_pd;
    [
        _mm256_set1_pd(v[0]),
        _mm256_set1_pd(v[1]),
        _mm256_set1_pd(v[2]),
    ]
}

impl Inside {
    /// The test of the candidates around `centre`, across a seam shifting them by `seam`
    /// (r_ij = (r_i - r_j) + seam, axis by axis), within the support squared `support2`.
    #[inline(always)]
    pub(in crate::neighbours) fn new(centre: [f64; 3], seam: [f64; 3], support2: f64) -> Self {
        Self {
            centre,
            seam,
            support2,
            every_group: false,
        }
    }

    /// The same test, storing every group in a 3D AVX-512 scan if `every_group`.
    #[inline(always)]
    pub(in crate::neighbours) fn storing_every_group(self, every_group: bool) -> Self {
        Self {
            every_group,
            ..self
        }
    }

    /// Whether the candidates lie across a seam ([`crosses_seam`]).
    #[inline(always)]
    pub(in crate::neighbours) fn across(&self) -> bool {
        crosses_seam(&self.seam)
    }

    /// The bits of the first `len` candidates of `cols` inside the support, their |r|^2 in `d2`.
    #[inline(always)]
    pub(super) fn scalar<const N: usize, const SEAM: bool>(
        self,
        cols: [&[f64]; 3],
        len: usize,
        d2: &mut [f64; BLOCK],
    ) -> u64 {
        let Inside {
            centre,
            seam,
            support2,
            ..
        } = self;
        let mut bits = 0u64;
        // Whole groups of LANES, reading past `len` into the next cells (or the padding) so
        // that no scalar remainder loop runs; the bits past `len` are cleared below.
        for g in 0..len.div_ceil(LANES) {
            let k0 = g * LANES;
            let (xs, ys, zs) = (
                &cols[0][k0..k0 + LANES],
                &cols[1][k0..k0 + LANES],
                &cols[2][k0..k0 + LANES],
            );
            let mut group = 0u64;
            for l in 0..LANES {
                let along = |axis: usize, x: f64| {
                    let d = centre[axis] - x;
                    if SEAM {
                        d + seam[axis]
                    } else {
                        d
                    }
                };
                let (x, y) = (along(0, xs[l]), along(1, ys[l]));
                let mut r2 = x * x + y * y;
                if N == 3 {
                    let z = along(2, zs[l]);
                    r2 += z * z;
                }
                d2[k0 + l] = r2;
                group |= u64::from(r2 < support2) << l;
            }
            bits |= group << k0;
        }
        first_bits(bits, len)
    }

    /// [`Inside::scalar`] four candidates at a time: each lane does the scalar operations in the
    /// scalar order (Rust never fuses a multiply and an add), so the same bits.
    ///
    /// # Safety
    /// AVX2, and each of `cols` holds `len.div_ceil(LANES) * LANES` entries.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) unsafe fn lanes<const N: usize, const SEAM: bool>(
        self,
        cols: [&[f64]; 3],
        len: usize,
        d2: &mut [f64; BLOCK],
    ) -> u64 {
        use std::arch::x86_64::*;
        let centre = splat4(self.centre);
        let seam = splat4(self.seam);
        let support2 = _mm256_set1_pd(self.support2);
        let along = |axis: usize, k0: usize| {
            let d = _mm256_sub_pd(centre[axis], _mm256_loadu_pd(cols[axis].as_ptr().add(k0)));
            if SEAM {
                _mm256_add_pd(d, seam[axis])
            } else {
                d
            }
        };
        let mut bits = 0u64;
        for g in 0..len.div_ceil(LANES) {
            let k0 = g * LANES;
            let (x, y) = (along(0, k0), along(1, k0));
            let mut r2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
            if N == 3 {
                let z = along(2, k0);
                r2 = _mm256_add_pd(r2, _mm256_mul_pd(z, z));
            }
            _mm256_storeu_pd(d2.as_mut_ptr().add(k0), r2);
            // Ordered and quiet: false for a NaN, as the scalar `<`.
            let inside = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, support2));
            bits |= (inside as u64) << k0;
        }
        first_bits(bits, len)
    }
}

/// Bit l set where the slot `k + l` (l < 8) holds a point whose kind bit misses every bit of
/// `kinds` (a kind mask in each byte), or lies past the columns' end: the slots a packed scan
/// of a non-fluid point refuses.
///
/// # Safety
/// SSE2 (every x86-64 processor); `k <= kind_bit.len()`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) unsafe fn refused_kinds(
    kind_bit: &[u8],
    k: usize,
    kinds: std::arch::x86_64::__m128i,
) -> u32 {
    use std::arch::x86_64::*;
    // The eight slots' kind bits (fewer at the columns' end, where the rest are 0).
    let bits = if k + WIDE_LANES <= kind_bit.len() {
        kind_bit.as_ptr().add(k).cast::<u64>().read_unaligned()
    } else {
        (k..kind_bit.len())
            .map(|t| u64::from(kind_bit[t]) << (8 * (t - k)))
            .fold(0, |a, v| a | v)
    };
    let met = _mm_and_si128(_mm_cvtsi64_si128(bits as i64), kinds);
    _mm_movemask_epi8(_mm_cmpeq_epi8(met, _mm_setzero_si128())) as u32
}

/// Candidates tested together by [`Inside::compress_sorted`].
pub(in crate::neighbours) const WIDE_LANES: usize = 8;

/// `bits` with the bits from `len` on cleared.
#[inline(always)]
fn first_bits(bits: u64, len: usize) -> u64 {
    if len < BLOCK {
        bits & ((1u64 << len) - 1)
    } else {
        bits
    }
}

/// The components of `v`, zero past `D::N`, built whole (no per-axis stores to reload).
#[inline(always)]
pub(in crate::neighbours) fn components<D: Dim>(v: D::V) -> [f64; 3] {
    let z = if D::N == 3 { v.comp(2) } else { 0.0 };
    [v.comp(0), v.comp(1), z]
}
