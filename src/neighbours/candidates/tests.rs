//! The scans agree: the AVX2 and AVX-512 scans write the scalar scan's bits and lists.

use super::columns::{column, SlotColumns, LANES};
use super::inside::{Inside, BLOCK, WIDE_LANES};
use super::scan::{scan_run, scan_slots};
use crate::dim::Dim;
use crate::particles::Kind;
use crate::simd::{has_avx2, has_avx512};
use std::ops::Range;

#[test]
fn the_avx2_support_test_gives_the_scalar_bits() {
    if !has_avx2() {
        return;
    }
    let support2 = 0.026f64 * 0.026;
    // Set bits per variant (2D, 2D across a seam, 3D, 3D across a seam), over all blocks.
    let mut kept = [0u32; 4];
    for len in 1..=BLOCK {
        let cols: Vec<Vec<f64>> = (0..3).map(|a| column(len, 7 + a + len as u64)).collect();
        let padded = len.div_ceil(LANES) * LANES;
        let block = [&cols[0][..padded], &cols[1][..padded], &cols[2][..padded]];
        for seam in [[0.0; 3], [0.0, -0.03, 0.0], [0.03, 0.0, -0.02]] {
            let test = Inside::new([0.001, -0.002, 0.003], seam, support2);
            let (mut d_scalar, mut d_lanes) = ([0.0; BLOCK], [0.0; BLOCK]);
            let pairs = [
                (test.scalar::<2, false>(block, len, &mut d_scalar), unsafe {
                    test.lanes::<2, false>(block, len, &mut d_lanes)
                }),
                (test.scalar::<2, true>(block, len, &mut d_scalar), unsafe {
                    test.lanes::<2, true>(block, len, &mut d_lanes)
                }),
                (test.scalar::<3, false>(block, len, &mut d_scalar), unsafe {
                    test.lanes::<3, false>(block, len, &mut d_lanes)
                }),
                (test.scalar::<3, true>(block, len, &mut d_scalar), unsafe {
                    test.lanes::<3, true>(block, len, &mut d_lanes)
                }),
            ];
            for (v, (scalar, lanes)) in pairs.into_iter().enumerate() {
                assert_eq!(scalar, lanes, "len {len}, seam {seam:?}");
                kept[v] += lanes.count_ones();
            }
            for k in 0..len {
                assert_eq!(d_scalar[k].to_bits(), d_lanes[k].to_bits());
            }
        }
    }
    // Neither all in nor all out: the bits were tested both ways in every variant.
    let total = 3 * (1..=BLOCK as u32).sum::<u32>();
    assert!(
        kept.iter().all(|&k| k > total / 50 && k < total / 2),
        "{kept:?} of {total}"
    );
}

/// The lists (slots, |r|^2 bits) that the scans of the slots `slots` around `test` write,
/// keeping the slots whose kind bit meets `kinds`: the scalar [`scan_slots`], then
/// [`Inside::pack_sorted`] (AVX2), then [`Inside::compress_sorted`] where the processor
/// has AVX-512.
fn run_lists<D: Dim, const N: usize, const SEAM: bool, const FILTER: bool>(
    cols: &SlotColumns,
    test: Inside,
    slots: Range<usize>,
    kinds: u8,
) -> Vec<(Vec<u32>, Vec<u64>)> {
    type Out = (*mut u32, *mut f64);
    #[target_feature(enable = "avx2")]
    unsafe fn packed<const N: usize, const SEAM: bool, const FILTER: bool>(
        test: Inside,
        cols: &SlotColumns,
        slots: Range<usize>,
        out: Out,
        kinds: u8,
    ) -> usize {
        test.pack_sorted::<N, SEAM, FILTER>(cols, slots, out, 0, kinds)
    }
    #[target_feature(enable = "avx2,avx512f,avx512vl,popcnt")]
    unsafe fn compressed<const N: usize, const SEAM: bool, const FILTER: bool>(
        test: Inside,
        cols: &SlotColumns,
        slots: Range<usize>,
        out: Out,
        kinds: u8,
    ) -> usize {
        test.compress_sorted::<N, SEAM, FILTER>(cols, slots, out, 0, kinds)
    }
    let room = slots.len() + WIDE_LANES;
    let mut lists = Vec::new();
    for scan in 0..3 {
        if scan == 2 && !has_avx512() {
            break;
        }
        let (mut index, mut dist2) = (vec![0u32; room], vec![0.0f64; room]);
        let out = (index.as_mut_ptr(), dist2.as_mut_ptr());
        let point = |t: usize| (t as u32, !FILTER || cols.kind_bit[t] & kinds != 0);
        let mut d2 = [0.0; BLOCK];
        let r = slots.clone();
        // SAFETY: AVX2 (and for the last scan AVX-512) was detected; the lists have room
        // for the run and WIDE_LANES more; the columns carry their padding.
        let len = unsafe {
            match scan {
                0 => scan_slots::<D, SEAM>(cols, test, r, false, &mut d2, out, 0, point),
                1 => packed::<N, SEAM, FILTER>(test, cols, r, out, kinds),
                _ => compressed::<N, SEAM, FILTER>(test, cols, r, out, kinds),
            }
        };
        index.truncate(len);
        lists.push((index, dist2[..len].iter().map(|d| d.to_bits()).collect()));
    }
    lists
}

#[test]
fn the_packed_scans_write_the_scalar_scans_lists() {
    if !has_avx2() {
        return;
    }
    use crate::dim::{D2, D3};
    // 90 slots scattered over a few supports, of mixed kinds (fluid about half).
    let n = 90;
    let mut cols = SlotColumns::default();
    for axis in 0..3 {
        cols.coords[axis] = column(n, 21 + axis as u64);
    }
    cols.kind_bit = (0..n)
        .map(|s| 1u8 << [0, 1, 0, 3, 0, 4, 2][s % 7])
        .collect();
    let fluid = 1u8 << (Kind::Fluid as u8);
    let (mut kept, mut tested) = (0, 0);
    // Runs of every length from several starts, the last ones ending at the columns' end
    // (where the kind bits are read one by one).
    for start in [0, 1, 5, 30, 61, 84, 86, 89] {
        for end in start..=n {
            for seam in [[0.0; 3], [0.0, -0.03, 0.01]] {
                let test = Inside::new([0.001, -0.002, 0.003], seam, 0.026f64 * 0.026);
                let r = start..end;
                let variants = match test.across() {
                    false => [
                        run_lists::<D2, 2, false, false>(&cols, test, r.clone(), u8::MAX),
                        run_lists::<D2, 2, false, true>(&cols, test, r.clone(), fluid),
                        run_lists::<D3, 3, false, false>(&cols, test, r.clone(), u8::MAX),
                        run_lists::<D3, 3, false, true>(&cols, test, r, fluid),
                    ],
                    true => [
                        run_lists::<D2, 2, true, false>(&cols, test, r.clone(), u8::MAX),
                        run_lists::<D2, 2, true, true>(&cols, test, r.clone(), fluid),
                        run_lists::<D3, 3, true, false>(&cols, test, r.clone(), u8::MAX),
                        run_lists::<D3, 3, true, true>(&cols, test, r, fluid),
                    ],
                };
                for (v, lists) in variants.iter().enumerate() {
                    for other in &lists[1..] {
                        assert_eq!(&lists[0], other, "{start}..{end}, {seam:?}, variant {v}");
                    }
                    kept += lists[0].0.len();
                    tested += end - start;
                }
            }
        }
    }
    // Some kept and most not: the masks were tested both ways.
    assert!(
        kept > tested / 50 && kept < tested / 2,
        "{kept} of {tested} kept"
    );
}

#[test]
fn a_run_scan_appends_the_kept_slots_inside_the_support_in_order() {
    // 150 slots in 2D (three blocks, the last partial), scattered over a few supports.
    let n = 150;
    let mut cols = SlotColumns::default();
    for axis in 0..2 {
        cols.coords[axis] = column(n, 11 + axis as u64);
    }
    cols.kind_bit = vec![1; n];
    let (centre, support2) = ([0.001, -0.002, 0.0], 0.026f64 * 0.026);
    for (shift, avx2) in [
        (0.0, false),
        (0.0, has_avx2()),
        (-0.03, false),
        (-0.03, has_avx2()),
    ] {
        let (mut index, mut dist2) = (vec![99u32], vec![-1.0]);
        let mut d2 = [0.0; BLOCK];
        // Slots 7..150; keep the even ones.
        let shift = glam::DVec2::new(0.0, shift);
        scan_run::<crate::dim::D2>(
            &cols,
            centre,
            shift,
            7..n,
            support2,
            avx2,
            &mut d2,
            (&mut index, &mut dist2),
            |t| (t as u32, t % 2 == 0),
        );
        let r2 = |t: usize| {
            let (x, y) = (centre[0] - cols.coords[0][t], centre[1] - cols.coords[1][t]);
            let y = if shift.y != 0.0 { y + shift.y } else { y };
            x * x + y * y
        };
        let want: Vec<u32> = (7..n)
            .filter(|&t| r2(t) < support2 && t % 2 == 0)
            .map(|t| t as u32)
            .collect();
        assert!(want.len() > 5 && want.len() < 60, "{} kept", want.len());
        assert_eq!(index[0], 99);
        assert_eq!(index[1..], want[..]);
        let want_d2: Vec<u64> = want.iter().map(|&t| r2(t as usize).to_bits()).collect();
        let got_d2: Vec<u64> = dist2[1..].iter().map(|d| d.to_bits()).collect();
        assert_eq!(got_d2, want_d2);
    }
}
