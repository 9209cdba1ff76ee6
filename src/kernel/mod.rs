//! Smoothing kernels. Only the paper's piecewise cubic (3.3) exists today; others go beside it.

mod cubic_spline;

pub use cubic_spline::CubicSpline;
