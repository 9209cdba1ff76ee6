//! The chunk and task sizes of the step's loops, in one place.
//!
//! The sizes that cut the pair sums into chunks ([`HALF_CHUNK`], [`LIST_CHUNK`]) fix which
//! partial sums are added in which order, so they are part of the results' bits: a change of
//! either changes the trajectories in their last bits (on any thread count, as before). The
//! task sizes ([`PER_POINT_TASK`], [`SORT_TASK`]) and the split thresholds
//! ([`INLINE_BELOW_CHUNKS`], [`SMALL_CHUNKS`]) only decide how the same work is shared among
//! threads.

/// Slots per chunk of the half lists (512): each chunk is one task of the list build and of a
/// pair sum, and sums into its own window. Small enough that a 2D slice's thousand points
/// make two chunks (something to split), large enough that a task's rayon overhead is a few
/// percent of its work.
pub const HALF_CHUNK: usize = 512;

/// Points per chunk of the directed lists and of a pair sum's output (512, the default of
/// `NeighbourLists::chunk_size`): the same reasoning as [`HALF_CHUNK`].
pub const LIST_CHUNK: usize = 512;

/// Items per rayon task of a per-point loop (4096), and the size below which it runs on the
/// calling thread: a loop over a 2D scene's thousand points is cheaper inline than through
/// rayon.
pub const PER_POINT_TASK: usize = 4096;

/// Points per run of the parallel counting sort (16,384); fewer sort in one plain loop. The
/// sort is stable, so its order does not depend on how it is split.
pub(crate) const SORT_TASK: usize = 16384;

/// Up to this many chunks (1) a loop runs on the calling thread: a scene of one chunk (a few
/// hundred points) gains less from splitting than a rayon call costs. Above it, and up to
/// [`SMALL_CHUNKS`], as the simulation's `SplitChoice` measures pays; above that every chunk
/// is a task of its own, so that the last one to finish keeps the other threads waiting for no
/// more than one chunk (a few tenths of a millisecond in 3D).
pub const INLINE_BELOW_CHUNKS: usize = 1;

/// Scenes of more than [`INLINE_BELOW_CHUNKS`] and at most this many chunks (16) choose whether
/// to split by timing both ways (`SplitChoice`); larger ones always split.
pub const SMALL_CHUNKS: usize = 16;
