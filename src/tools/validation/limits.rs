//! The pass limits of the validation problems: one set, read by the tests that assert them and
//! by `surf-sim validate`'s verdicts, so the two cannot drift apart.

/// Hydrostatic pressure: the largest relative error of an interior layer.
pub const HYDROSTATIC_INTERIOR_ERROR: f64 = 0.05;
/// Hydrostatic pressure: the fewest interior layers a run must check.
pub const HYDROSTATIC_MIN_INTERIOR_LAYERS: usize = 5;

/// Dam-break front against Martin & Moyce: its late speed dZ/dT (over T >= 2), relative to
/// the data's. The raw RMS against the data is reported, not judged: every scheme's front
/// converges about 13.5 % ahead of it, a fact of the experiment's release (docs/validation.md).
pub const FRONT_LATE_SPEED_ERROR: f64 = 0.05;
/// Dam-break front: its RMS relative error once delayed by the one best shift in time (the
/// shift reported beside it).
pub const FRONT_SHIFTED_RMS_ERROR: f64 = 0.03;
/// Dam-break front (2D), code to code: the RMS relative difference from PySPH's stock WCSPH
/// front on the same case at the finest resolution both ran (`benchmarks/pysph/dam_break_2d.sh`).
pub const FRONT_PYSPH_RMS_DIFFERENCE: f64 = 0.02;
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

/// Buchner's dam break, at the finest spacing run: P1's impact time (the first reading above
/// 0.1 rho g H) and plateau, and P2's impact time, each against the record's.
pub const BUCHNER_IMPACT_TIME_ERROR: f64 = 0.05;
pub const BUCHNER_PLATEAU_ERROR: f64 = 0.15;
pub const BUCHNER_P2_IMPACT_TIME_ERROR: f64 = 0.10;
