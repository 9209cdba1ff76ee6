//! The candidate test of the list build: every point of the adjacent cells is a candidate, and
//! a pair is kept when it lies inside the support, is not the point itself and is of a kind the
//! point sees. The distance test runs on coordinate columns in slot (cell) order, 64
//! candidates at a time into a bit mask, which the compiler vectorises (with AVX2 where the
//! processor has it, detected at run time; the result is the same bit for bit, as each lane
//! does the scalar operations in the scalar order).
//!
//! In dependency order: `columns` (the slot columns),
//! `inside` (the block test), `scan` (what a build reads, the scalar scan of a run),
//! `pack_avx2` and `compress_avx512` (the packed scans of sorted slots), `directed` (the
//! directed lists' scan). The half lists' scan is `super::half_pairs`.

mod columns;
mod compress_avx512;
mod directed;
mod inside;
mod pack_avx2;
mod scan;
#[cfg(test)]
mod tests;

pub(super) use columns::SlotColumns;
pub use directed::NeighbourChunk;
pub(super) use inside::{components, crosses_seam, Inside, BLOCK, WIDE_LANES};
pub(super) use scan::{listed_masks, scan_slots, seen_masks, CandidateScan};
