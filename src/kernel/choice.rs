//! The kernel a scene chose (`numerics.kernel`), behind the one API every sum calls.

use super::cubic_spline::CubicSpline;
use super::wendland_c2::WendlandC2;
use crate::dim::Dim;
use serde::{Deserialize, Serialize};

/// Which smoothing kernel the sums use; both have support 2h.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelChoice {
    /// The paper's piecewise cubic (3.3).
    #[default]
    CubicSpline,
    /// Wendland C2 (not the paper).
    WendlandC2,
}

/// The chosen kernel. The choice is the same for every pair, so the match predicts perfectly
/// (and the compiler may lift it out of a loop over pairs); the cubic spline's arithmetic is
/// that of [`CubicSpline`] unchanged.
#[derive(Clone, Copy, Debug)]
pub enum Kernel<D: Dim> {
    CubicSpline(CubicSpline<D>),
    WendlandC2(WendlandC2<D>),
}

impl<D: Dim> Kernel<D> {
    pub fn new(choice: KernelChoice, h: f64) -> Self {
        match choice {
            KernelChoice::CubicSpline => Self::CubicSpline(CubicSpline::new(h)),
            KernelChoice::WendlandC2 => Self::WendlandC2(WendlandC2::new(h)),
        }
    }

    pub fn h(&self) -> f64 {
        match self {
            Self::CubicSpline(k) => k.h(),
            Self::WendlandC2(k) => k.h(),
        }
    }

    /// Radius beyond which the kernel is zero: 2h for both.
    pub fn support(&self) -> f64 {
        2.0 * self.h()
    }

    /// W(r) for |r| = `dist`.
    #[inline(always)]
    pub fn value(&self, dist: f64) -> f64 {
        match self {
            Self::CubicSpline(k) => k.value(dist),
            Self::WendlandC2(k) => k.value(dist),
        }
    }

    /// The factor `f` with grad W(r) = r f, for `dist2 = |r|^2`; zero outside the support.
    #[inline(always)]
    pub fn grad_factor(&self, dist2: f64) -> f64 {
        match self {
            Self::CubicSpline(k) => k.grad_factor(dist2),
            Self::WendlandC2(k) => k.grad_factor(dist2),
        }
    }

    /// `out` replaced by [`Self::grad_factor`] of each of `dist2`: the match taken once, and a
    /// plain loop over the slice, which vectorises wherever it is inlined (a `Vec::extend`
    /// over a map is not always inlined, and then neither is the kernel's arithmetic).
    #[inline(always)]
    pub fn grad_factors(&self, dist2: &[f64], out: &mut Vec<f64>) {
        #[inline(always)]
        fn fill(dist2: &[f64], out: &mut Vec<f64>, f: impl Fn(f64) -> f64) {
            out.clear();
            out.reserve(dist2.len());
            let spare = &mut out.spare_capacity_mut()[..dist2.len()];
            for (slot, &d2) in spare.iter_mut().zip(dist2) {
                slot.write(f(d2));
            }
            // SAFETY: the first dist2.len() entries were written above.
            unsafe { out.set_len(dist2.len()) };
        }
        match self {
            Self::CubicSpline(k) => fill(dist2, out, |d2| k.grad_factor(d2)),
            Self::WendlandC2(k) => fill(dist2, out, |d2| k.grad_factor(d2)),
        }
    }

    /// Each |r|^2 of `values` replaced by its [`Self::grad_factor`]: [`Self::grad_factors`] in
    /// place.
    #[inline(always)]
    pub fn grad_factors_in_place(&self, values: &mut [f64]) {
        #[inline(always)]
        fn map(values: &mut [f64], f: impl Fn(f64) -> f64) {
            for v in values {
                *v = f(*v);
            }
        }
        match self {
            Self::CubicSpline(k) => map(values, |d2| k.grad_factor(d2)),
            Self::WendlandC2(k) => map(values, |d2| k.grad_factor(d2)),
        }
    }

    /// grad W(r) where `r = x_i - x_j` and `dist2 = |r|^2`; odd in r.
    #[inline(always)]
    pub fn gradient(&self, r: D::V, dist2: f64) -> D::V {
        r * self.grad_factor(dist2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{Vector, D2, D3};

    /// Sum of W dx^n over a lattice around the origin: the discrete normalisation.
    fn lattice_sum<D: Dim>(kernel: &Kernel<D>, dx: f64) -> f64 {
        let n = (kernel.support() / dx).ceil() as i64 + 1;
        let mut sum = 0.0;
        let range = -n..=n;
        let third = if D::N == 3 { range.clone() } else { 0..=0 };
        for i in range.clone() {
            for j in range.clone() {
                for l in third.clone() {
                    let r = [i as f64 * dx, j as f64 * dx, l as f64 * dx];
                    sum += kernel.value(D::V::from_slice(&r[..D::N]).length());
                }
            }
        }
        sum * dx.powi(D::N as i32)
    }

    #[test]
    fn both_kernels_integrate_to_one_in_2d_and_3d() {
        for choice in [KernelChoice::CubicSpline, KernelChoice::WendlandC2] {
            let s2 = lattice_sum(&Kernel::<D2>::new(choice, 0.02), 0.002);
            let s3 = lattice_sum(&Kernel::<D3>::new(choice, 0.02), 0.004);
            assert!((s2 - 1.0).abs() < 1e-3, "{choice:?} 2D {s2}");
            assert!((s3 - 1.0).abs() < 1e-3, "{choice:?} 3D {s3}");
        }
    }

    #[test]
    fn the_wendland_gradient_is_the_derivative_of_its_value_and_vanishes_at_2h() {
        let k = Kernel::<D2>::new(KernelChoice::WendlandC2, 0.02);
        for &d in &[0.003, 0.011, 0.019, 0.021, 0.03, 0.0399] {
            let eps = 1e-7;
            let fd = (k.value(d + eps) - k.value(d - eps)) / (2.0 * eps);
            let radial = k.grad_factor(d * d) * d;
            assert!((radial - fd).abs() < 1e-4 * fd.abs().max(1.0), "d={d}");
        }
        assert_eq!(k.value(0.04), 0.0);
        assert_eq!(k.value(0.05), 0.0);
        assert_eq!(k.grad_factor(0.05 * 0.05), 0.0);
    }

    #[test]
    fn the_cubic_choice_is_the_cubic_spline_bit_for_bit() {
        let (k, c) = (
            Kernel::<D3>::new(KernelChoice::CubicSpline, 0.02),
            CubicSpline::<D3>::new(0.02),
        );
        for d in [0.0, 0.005, 0.02, 0.031, 0.04] {
            assert_eq!(k.value(d).to_bits(), c.value(d).to_bits());
            assert_eq!(
                k.grad_factor(d * d).to_bits(),
                c.grad_factor(d * d).to_bits()
            );
        }
    }
}
