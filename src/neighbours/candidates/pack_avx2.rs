//! The AVX2 scan of sorted slots: four candidates a group, each group's kept lanes packed by a
//! permutation and written whole, with no branch per candidate.

use super::columns::{SlotColumns, LANES};
use super::inside::{refused_kinds, splat4, Inside};
use std::ops::Range;

/// For each 4-bit mask of kept lanes, the kept lanes' positions in order, then zeros: where
/// each packed entry comes from ([`Inside::pack_sorted`]).
const PACKED_LANES: [[i32; 4]; 16] = {
    let mut t = [[0; 4]; 16];
    let mut m = 0usize;
    while m < 16 {
        let (mut lane, mut o) = (0i32, 0usize);
        while lane < 4 {
            if m & (1 << lane) != 0 {
                t[m][o] = lane;
                o += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

/// The number of lanes each 4-bit mask keeps (a table: POPCNT is not among the features
/// detected).
const PACKED_COUNT: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// [`PACKED_LANES`] as the 32-bit halves of four f64 lanes (2l, 2l + 1), for a permutation of
/// a vector of four f64.
const PACKED_HALVES: [[i32; 8]; 16] = {
    let mut t = [[0; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let mut o = 0;
        while o < 4 {
            t[m][2 * o] = 2 * PACKED_LANES[m][o];
            t[m][2 * o + 1] = 2 * PACKED_LANES[m][o] + 1;
            o += 1;
        }
        m += 1;
    }
    t
};

impl Inside {
    /// [`scan_slots`] for slots that are point indices ([`SlotColumns::sorted`]), four
    /// candidates at a time with no branch per candidate: each group's |r|^2 and slots are
    /// packed to the kept lanes (a permutation) and written whole at the output's end, which
    /// then advances by the number kept. The same |r|^2 (each lane does the scalar operations
    /// in the scalar order) and the same slots in the same order as [`scan_slots`] with a
    /// `point` that keeps a slot whose `kind_bit` meets `kind_mask` (`FILTER`) or every slot.
    /// The writes run up to [`LANES`] entries past the last kept one.
    ///
    /// # Safety
    /// AVX2; both columns of `out` have room for `slots.len() + LANES` entries from `w` on;
    /// `cols` has coordinate columns that hold `slots.end + LANES` entries (their padding).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(in crate::neighbours) unsafe fn pack_sorted<
        const N: usize,
        const SEAM: bool,
        const FILTER: bool,
    >(
        self,
        cols: &SlotColumns,
        slots: Range<usize>,
        (index, dist2): (*mut u32, *mut f64),
        mut w: usize,
        kind_mask: u8,
    ) -> usize {
        use std::arch::x86_64::*;
        let c = &cols.coords;
        // A 2D build has no third column; its lanes read the first and are not used.
        let z = if N == 3 { &c[2] } else { &c[0] };
        debug_assert!(slots.end + LANES <= c[0].len() && slots.end + LANES <= z.len());
        let col = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()];
        let kind_bit = &cols.kind_bit[..];
        let centre = splat4(self.centre);
        let seam = splat4(self.seam);
        let support2 = _mm256_set1_pd(self.support2);
        let kinds = _mm_set1_epi8(kind_mask as i8);
        // Macros, not closures: a closure called from several places may be left out of line,
        // compiled without AVX2 (it was, at twice the build's time).
        macro_rules! along {
            ($axis:expr, $k:expr) => {{
                let d = _mm256_sub_pd(centre[$axis], _mm256_loadu_pd(col[$axis].add($k)));
                if SEAM {
                    _mm256_add_pd(d, seam[$axis])
                } else {
                    d
                }
            }};
        }
        let step = _mm_set1_epi32(LANES as i32);
        // One group: the lanes `valid` (a mask) of the candidates from slot k, the slots as
        // `slot` (k in every lane).
        macro_rules! group {
            ($k:expr, $slot:expr, $valid:expr) => {{
                let (k, slot, valid): (usize, __m128i, usize) = ($k, $slot, $valid);
                let (x, y) = (along!(0, k), along!(1, k));
                let mut r2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
                if N == 3 {
                    let z = along!(2, k);
                    r2 = _mm256_add_pd(r2, _mm256_mul_pd(z, z));
                }
                // Ordered and quiet: false for a NaN, as the scalar `<`.
                let inside = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r2, support2)) as usize;
                let mut m = inside & valid;
                if FILTER {
                    m &= !(refused_kinds(kind_bit, k, kinds) as usize);
                }
                let halves = _mm256_loadu_si256(PACKED_HALVES[m].as_ptr().cast());
                let packed = _mm256_permutevar8x32_ps(_mm256_castpd_ps(r2), halves);
                _mm256_storeu_pd(dist2.add(w), _mm256_castps_pd(packed));
                let lanes = _mm_loadu_si128(PACKED_LANES[m].as_ptr().cast());
                _mm_storeu_si128(index.add(w).cast(), _mm_add_epi32(slot, lanes));
                w += PACKED_COUNT[m] as usize;
            }};
        }
        let (mut k, b) = (slots.start, slots.end);
        let mut slot = _mm_set1_epi32(k as i32);
        while k + LANES <= b {
            group!(k, slot, 0xF);
            slot = _mm_add_epi32(slot, step);
            k += LANES;
        }
        // The lanes past the run's end read the next cells' points: not candidates.
        if k < b {
            group!(k, slot, (1 << (b - k)) - 1);
        }
        w
    }
}
