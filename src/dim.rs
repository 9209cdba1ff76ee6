//! Spatial dimension as a type: 2D and 3D share every code path through [`Dim`].

use serde::{de::DeserializeOwned, Serialize};
use std::fmt::{Debug, Display};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A point or vector of the simulation space (glam's `DVec2` or `DVec3`).
pub trait Vector:
    Copy
    + Send
    + Sync
    + Debug
    + Display
    + PartialEq
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + Neg<Output = Self>
    + Serialize
    + DeserializeOwned
    + 'static
{
    const ZERO: Self;
    fn dot(self, other: Self) -> f64;
    fn length_squared(self) -> f64;
    fn comp(self, axis: usize) -> f64;
    fn set_comp(&mut self, axis: usize, value: f64);
    /// Builds a vector from exactly `N` components (checked by the caller).
    fn from_slice(values: &[f64]) -> Self;
    fn to_vec(self) -> Vec<f64>;
    fn is_finite(self) -> bool;
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
}

/// The dimension `n` of the paper: 2 or 3.
pub trait Dim: Copy + Send + Sync + Debug + Default + 'static {
    const N: usize;
    /// The "up" axis (y: against gravity, the board's thickness direction).
    const UP: usize = Self::N - 2;
    /// The "flow" axis (z: along the inflow, the board's long axis, Z of the paper).
    const FLOW: usize = Self::N - 1;
    type V: Vector;
    /// alpha_n of the cubic kernel (3.3).
    const KERNEL_ALPHA: f64;
    const NAME: &'static str;
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct D2;
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct D3;

impl Dim for D2 {
    const N: usize = 2;
    type V = glam::DVec2;
    const KERNEL_ALPHA: f64 = 15.0 / (7.0 * std::f64::consts::PI); // (3.3), n = 2
    const NAME: &'static str = "2D";
}

impl Dim for D3 {
    const N: usize = 3;
    type V = glam::DVec3;
    const KERNEL_ALPHA: f64 = 3.0 / (2.0 * std::f64::consts::PI); // (3.3), n = 3
    const NAME: &'static str = "3D";
}

impl Vector for glam::DVec2 {
    const ZERO: Self = glam::DVec2::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        self.x * other.x + self.y * other.y
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        self.x * self.x + self.y * self.y
    }
    #[inline(always)]
    fn comp(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline(always)]
    fn set_comp(&mut self, axis: usize, value: f64) {
        self[axis] = value;
    }
    fn from_slice(values: &[f64]) -> Self {
        glam::DVec2::new(values[0], values[1])
    }
    fn to_vec(self) -> Vec<f64> {
        vec![self.x, self.y]
    }
    fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl Vector for glam::DVec3 {
    const ZERO: Self = glam::DVec3::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        self.x * other.x + self.y * other.y + self.z * other.z
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        self.x * self.x + self.y * self.y + self.z * self.z
    }
    #[inline(always)]
    fn comp(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline(always)]
    fn set_comp(&mut self, axis: usize, value: f64) {
        self[axis] = value;
    }
    fn from_slice(values: &[f64]) -> Self {
        glam::DVec3::new(values[0], values[1], values[2])
    }
    fn to_vec(self) -> Vec<f64> {
        vec![self.x, self.y, self.z]
    }
    fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

/// [`Dim::UP`] of the dimension `n` known only at run time (a scene's `dimension`).
pub const fn up_axis(n: usize) -> usize {
    n - 2
}

/// [`Dim::FLOW`] of the dimension `n` known only at run time (a scene's `dimension`).
pub const fn flow_axis(n: usize) -> usize {
    n - 1
}
