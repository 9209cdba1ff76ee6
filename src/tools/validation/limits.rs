//! The pass limits of the validation problems: one set, read by the tests that assert them and
//! by `surf-sim validate`'s verdicts, so the two cannot drift apart.

/// Hydrostatic pressure: the largest relative error of an interior layer.
pub const HYDROSTATIC_INTERIOR_ERROR: f64 = 0.05;
/// Hydrostatic pressure: the fewest interior layers a run must check.
pub const HYDROSTATIC_MIN_INTERIOR_LAYERS: usize = 5;

/// Dam-break front against Martin & Moyce: the largest relative error of one sample.
pub const FRONT_SAMPLE_ERROR: f64 = 0.2;
/// Dam-break front: the RMS relative error over the samples.
pub const FRONT_RMS_ERROR: f64 = 0.15;
/// Dam-break front: the position Z = z/a the front must pass by the end of the run.
pub const FRONT_FINAL_Z: f64 = 3.5;
/// Dam-break residual column: the RMS relative error in 2D (a/25) and in 3D (a/10).
pub const COLUMN_RMS_ERROR_2D: f64 = 0.035;
pub const COLUMN_RMS_ERROR_3D: f64 = 0.07;
/// Dam-break residual column: the fewest samples compared.
pub const COLUMN_MIN_SAMPLES: usize = 10;

/// Floating box: the relative error of the draft against linear hydrostatics.
pub const BOX_DRAFT_ERROR: f64 = 0.03;
/// Floating box: the heave period's ceiling as a multiple of the period without added mass
/// (its floor is that period itself).
pub const BOX_HEAVE_PERIOD_RATIO: f64 = 2.5;
/// Floating box: the largest |roll| in rad (not excited: it stays upright).
pub const BOX_MAX_ROLL: f64 = 0.1;

/// Thin free board: the relative error of the draft against Archimedes' at every spacing from
/// 0.01 down (tests/board.rs asserts it as 0.5 mm of the 10 mm draft).
pub const BOARD_DRAFT_ERROR: f64 = 0.05;
