//! The SIMD machinery, apart from the physics: run-time feature detection ([`detect`]) and the
//! lanes a pair term is written over ([`Lanes`]: one pair in an `f64`, four in an [`F64x4`]).

mod detect;
#[cfg(target_arch = "x86_64")]
mod f64x4;
mod lanes;

pub use detect::{has_avx2, has_avx512, with_avx2};
#[cfg(target_arch = "x86_64")]
pub(crate) use f64x4::F64x4;
pub use lanes::{and_axes, dot, minus, negated, scaled, splat_vector, vector_lane, Axes, Lanes};
