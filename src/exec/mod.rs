//! How the step runs, apart from what it computes: the thread mode (parallel, or serial inside
//! a batch that already fills the threads), the chunk and task sizes of its loops, and the
//! wall-clock tuner that decides whether a small scene's loops split into tasks.
//!
//! Nothing here changes a result: every loop visits the same chunks and adds their sums in the
//! same order whatever the mode, the thread count or the tuner's choice.

mod chunks;
mod split_choice;
mod thread_mode;

pub(crate) use chunks::SORT_TASK;
pub use chunks::{HALF_CHUNK, INLINE_BELOW_CHUNKS, LIST_CHUNK, PER_POINT_TASK, SMALL_CHUNKS};
pub use split_choice::{SplitChoice, SplitPolicy};
pub use thread_mode::{fill_with, min_len, serially};
pub(crate) use thread_mode::{runs_inline, serial_mode, SharedSlots};
