//! The AVX-512 scan of sorted slots: eight candidates a group, each group's kept lanes
//! compressed and written whole.

use super::columns::SlotColumns;
use super::inside::{refused_kinds, Inside, WIDE_LANES};
use std::ops::Range;

/// [`splat4`] for 512-bit vectors.
///
/// # Safety
/// The processor has AVX-512 F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn splat8(v: [f64; 3]) -> [std::arch::x86_64::__m512d; 3] {
    use std::arch::x86_64::_mm512_set1_pd;
    [
        _mm512_set1_pd(v[0]),
        _mm512_set1_pd(v[1]),
        _mm512_set1_pd(v[2]),
    ]
}

impl Inside {
    /// [`Inside::pack_sorted`] eight candidates at a time with AVX-512: each group's |r|^2 and
    /// slots are compressed to the kept lanes (in lane order) and written whole at the
    /// output's end. The tail group's coordinates are read under its mask, so the columns
    /// need no padding past [`super::columns::LANES`]. The writes run up to [`WIDE_LANES`] entries past the
    /// last kept one.
    ///
    /// # Safety
    /// AVX2, AVX-512 F and VL ([`has_avx512`]); both columns of `out` have room for
    /// `slots.len() + WIDE_LANES` entries from `w` on; `slots` lies within the columns.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(in crate::neighbours) unsafe fn compress_sorted<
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
        debug_assert!(slots.end <= c[0].len() && slots.end <= z.len());
        let col = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()];
        let kind_bit = &cols.kind_bit[..];
        let centre = splat8(self.centre);
        let seam = splat8(self.seam);
        let support2 = _mm512_set1_pd(self.support2);
        let kinds = _mm_set1_epi8(kind_mask as i8);
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let step = _mm256_set1_epi32(WIDE_LANES as i32);
        // Macros, not closures: a closure called from several places may be left out of line,
        // compiled without the features.
        macro_rules! along {
            ($axis:expr, $k:expr, $valid:expr) => {{
                let x = _mm512_maskz_loadu_pd($valid, col[$axis].add($k));
                let d = _mm512_sub_pd(centre[$axis], x);
                if SEAM {
                    _mm512_add_pd(d, seam[$axis])
                } else {
                    d
                }
            }};
        }
        // One group: the lanes `valid` (a mask) of the candidates from slot k, the slots as
        // `slot` (k in every lane plus its lane).
        macro_rules! group {
            ($k:expr, $slot:expr, $valid:expr) => {{
                let (k, slot, valid): (usize, __m256i, __mmask8) = ($k, $slot, $valid);
                let (x, y) = (along!(0, k, valid), along!(1, k, valid));
                let mut r2 = _mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y));
                if N == 3 {
                    let z = along!(2, k, valid);
                    r2 = _mm512_add_pd(r2, _mm512_mul_pd(z, z));
                }
                // Ordered and quiet: false for a NaN, as the scalar `<`.
                let mut m = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, r2, support2);
                if FILTER {
                    m &= !(refused_kinds(kind_bit, k, kinds) as u8);
                }
                // In 2D (about three candidates in ten kept) the branch on an empty group
                // costs more than it saves. In 3D it pays where the empty groups come in a
                // pattern the branch predictor learns (a lattice), and costs 1.4x in the list
                // build where they do not (a flow that has moved): the simulation measures
                // which (`every_group`).
                if N == 2 || self.every_group || m != 0 {
                    _mm512_storeu_pd(dist2.add(w), _mm512_maskz_compress_pd(m, r2));
                    let packed = _mm256_maskz_compress_epi32(m, slot);
                    _mm256_storeu_si256(index.add(w).cast(), packed);
                    w += m.count_ones() as usize;
                }
            }};
        }
        let (mut k, b) = (slots.start, slots.end);
        let mut slot = _mm256_add_epi32(_mm256_set1_epi32(k as i32), iota);
        while k + WIDE_LANES <= b {
            group!(k, slot, 0xFF);
            slot = _mm256_add_epi32(slot, step);
            k += WIDE_LANES;
        }
        // The lanes past the run's end are not candidates (and not read).
        if k < b {
            group!(k, slot, ((1u32 << (b - k)) - 1) as __mmask8);
        }
        w
    }
}
