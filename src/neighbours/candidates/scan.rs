//! What a list build reads ([`CandidateScan`]), the kinds each kind sees, and the scan of a
//! run of slots: the block test ([`Inside`]) into a bit mask, then the kept slots appended in
//! slot order.

use super::columns::{SlotColumns, LANES};
use super::inside::{components, Inside, BLOCK};
use crate::dim::Dim;
use crate::kernel::Kernel;
use crate::neighbours::cell_grid::CellGrid;
use crate::particles::Kind;
use std::ops::Range;

/// `SEEN[k]` has bit `l` set when a point of kind `k` sums its interaction with kind `l`
/// ([`Kind::sees`]).
pub fn seen_masks() -> [u8; 5] {
    let mut masks = [0u8; 5];
    for k in Kind::ALL {
        for l in Kind::ALL {
            if k.sees(l) {
                masks[k as usize] |= 1 << (l as u8);
            }
        }
    }
    masks
}

/// `LISTED[k]` has bit `l` set when the directed lists of a point of kind `k` hold its
/// neighbours of kind `l` (it needs lists, [`Kind::needs_neighbours`], and sees `l`).
pub fn listed_masks(dynamic_walls: bool) -> [u8; 5] {
    let seen = seen_masks();
    Kind::ALL.map(|k| {
        if k.needs_neighbours(dynamic_walls) {
            seen[k as usize]
        } else {
            0
        }
    })
}

/// What one build reads: the grid, its slot columns, the points (positions, kinds), the
/// kernel, whether walls need lists, the support squared, the kinds each kind sees
/// ([`seen_masks`]) and whether to run compiled for AVX2 ([`has_avx2`]).
pub struct CandidateScan<'a, D: Dim> {
    pub grid: &'a CellGrid,
    pub columns: &'a SlotColumns,
    pub pos: &'a [D::V],
    pub kind: &'a [Kind],
    pub kernel: &'a Kernel<D>,
    pub dynamic_walls: bool,
    pub support2: f64,
    pub seen: [u8; 5],
    pub avx2: bool,
    /// Whether to run the half build compiled for AVX-512 ([`has_avx512`]).
    pub avx512: bool,
    /// Whether the half build of a 3D scene stores every group of candidates without a branch
    /// on what it kept: the AVX-512 build's compress of every group, the AVX2 build's pack
    /// instead of its loop over the kept bits (the same lists either way).
    pub every_group: bool,
}

/// Appends, in slot order, `point(slot)` and |r_ij|^2 to `index` and `dist2` for every slot of
/// `slots` inside the support of the point at `centre` that `point` keeps (its flag).
/// `shift` is the seam shift of the run's cells ([`CellGrid::adjacent_cells`]); `avx2` runs
/// the test with AVX2 intrinsics (the same bits). `d2` is scratch for one block.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(in crate::neighbours) fn scan_run<D: Dim>(
    cols: &SlotColumns,
    centre: [f64; 3],
    shift: D::V,
    slots: Range<usize>,
    support2: f64,
    avx2: bool,
    d2: &mut [f64; BLOCK],
    (index, dist2): (&mut Vec<u32>, &mut Vec<f64>),
    point: impl Fn(usize) -> (u32, bool),
) {
    // The scan writes both from the same entry on: the reservations below cover it only if
    // the lengths agree.
    assert_eq!(index.len(), dist2.len());
    let test = Inside::new(centre, components::<D>(shift), support2);
    index.reserve(slots.len());
    dist2.reserve(slots.len());
    let out = (index.as_mut_ptr(), dist2.as_mut_ptr());
    // SAFETY: both have room for every slot of the run past their (equal) lengths, and `avx2`
    // is set only where the processor has it.
    let len = unsafe {
        if test.across() {
            scan_slots::<D, true>(cols, test, slots, avx2, d2, out, index.len(), point)
        } else {
            scan_slots::<D, false>(cols, test, slots, avx2, d2, out, index.len(), point)
        }
    };
    // SAFETY: entries up to `len` were written by the scan.
    unsafe {
        index.set_len(len);
        dist2.set_len(len);
    }
}

/// Writes, in slot order, `point(slot)` and |r_ij|^2 for every slot of `slots` inside the
/// support of `test` that `point` keeps (its flag) to `out` (an index and a |r|^2 column) from
/// entry `w` on, and returns the entry after the last written: the scan of [`scan_run`] for a
/// caller that reserves once for several runs. `SEAM` is `test.across()`. A refused slot is
/// written over by the next one, so no entry is checked against a capacity.
///
/// # Safety
/// Both columns of `out` have room for `slots.len()` entries from `w` on; `avx2` only where
/// the processor has AVX2.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(in crate::neighbours) unsafe fn scan_slots<D: Dim, const SEAM: bool>(
    cols: &SlotColumns,
    test: Inside,
    slots: Range<usize>,
    avx2: bool,
    d2: &mut [f64; BLOCK],
    (index, dist2): (*mut u32, *mut f64),
    mut w: usize,
    point: impl Fn(usize) -> (u32, bool),
) -> usize {
    let c = &cols.coords;
    // A 2D build has no third column; its lanes read the first and are not used.
    let z = if D::N == 3 { &c[2] } else { &c[0] };
    let (mut s, b) = (slots.start, slots.end);
    debug_assert!(b + LANES <= c[0].len() && b + LANES <= z.len());
    while s < b {
        let len = (b - s).min(BLOCK);
        let padded = len.div_ceil(LANES) * LANES;
        // SAFETY: every column holds each slot and LANES padding entries past the last, so the
        // whole groups from `s` lie within it.
        let block = [c[0].as_ptr(), c[1].as_ptr(), z.as_ptr()]
            .map(|col| unsafe { std::slice::from_raw_parts(col.add(s), padded) });
        let mut bits = match (D::N, avx2) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `avx2` is set only where the processor has it; `block` holds whole groups.
            (2, true) => unsafe { test.lanes::<2, SEAM>(block, len, d2) },
            #[cfg(target_arch = "x86_64")]
            (_, true) => unsafe { test.lanes::<3, SEAM>(block, len, d2) },
            (2, _) => test.scalar::<2, SEAM>(block, len, d2),
            _ => test.scalar::<3, SEAM>(block, len, d2),
        };
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let (j, kept) = point(s + k);
            // SAFETY: w is below the entry count at the call plus the slots tested so far,
            // for which the caller has room; k < len <= BLOCK.
            unsafe {
                index.add(w).write(j);
                dist2.add(w).write(*d2.get_unchecked(k));
            }
            w += usize::from(kept);
        }
        s += len;
    }
    w
}
