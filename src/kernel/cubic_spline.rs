//! The piecewise cubic kernel of Monaghan & Lattanzio (1985), the paper's (3.3),
//! scaled as psi_h(x) = psi(x / h) / h^n with support 2h.

use crate::dim::Dim;
use std::marker::PhantomData;

#[derive(Clone, Copy, Debug)]
pub struct CubicSpline<D: Dim> {
    h: f64,
    inv_h: f64,
    /// alpha_n / (6 h^n): the value prefactor of psi_h.
    value_scale: f64,
    /// alpha_n / (6 h^(n+1)): the gradient prefactor of psi_h.
    grad_scale: f64,
    _dim: PhantomData<D>,
}

impl<D: Dim> CubicSpline<D> {
    pub fn new(h: f64) -> Self {
        let hn = h.powi(D::N as i32);
        Self {
            h,
            inv_h: 1.0 / h,
            value_scale: D::KERNEL_ALPHA / (6.0 * hn),
            grad_scale: D::KERNEL_ALPHA / (6.0 * hn * h),
            _dim: PhantomData,
        }
    }

    pub fn h(&self) -> f64 {
        self.h
    }

    /// Radius beyond which the kernel is zero.
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// psi_h(r) for |r| = `dist`. (3.3)
    #[inline(always)]
    pub fn value(&self, dist: f64) -> f64 {
        let q = dist * self.inv_h;
        let shape = if q < 1.0 {
            let a = 2.0 - q;
            let b = 1.0 - q;
            a * a * a - 4.0 * b * b * b
        } else if q < 2.0 {
            let a = 2.0 - q;
            a * a * a
        } else {
            0.0
        };
        self.value_scale * shape
    }

    /// d psi / dq divided by q, so that grad psi_h(r) = grad_scale * dpsi_over_q * r / h.
    /// Both branches are evaluated and one is selected, so that a loop over pairs vectorises;
    /// the selected value is the one the branch computes.
    #[inline(always)]
    fn dshape_over_q(q: f64) -> f64 {
        // d/dq [(2-q)^3 - 4(1-q)^3] = -3(2-q)^2 + 12(1-q)^2 = -12q + 9q^2
        let near = -12.0 + 9.0 * q;
        let a = 2.0 - q;
        let far = -3.0 * a * a / q;
        if q < 1.0 {
            near
        } else if q < 2.0 {
            far
        } else {
            0.0
        }
    }

    /// The factor `f` with grad psi_h(r) = r f, for `dist2 = |r|^2`;
    /// zero outside the support.
    #[inline(always)]
    pub fn grad_factor(&self, dist2: f64) -> f64 {
        let q = dist2.sqrt() * self.inv_h;
        // grad psi_h = grad_scale * dshape/dq * r / |r|  and  |r| = q h.
        self.grad_scale * Self::dshape_over_q(q) * self.inv_h
    }

    /// grad psi_h(r) where `r = x_i - x_j` and `dist2 = |r|^2`; zero outside the support.
    /// The gradient is odd in r, so grad psi_ij = -grad psi_ji exactly.
    #[inline(always)]
    pub fn gradient(&self, r: D::V, dist2: f64) -> D::V {
        r * self.grad_factor(dist2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use glam::{DVec2, DVec3};

    /// Lattice sum of psi_h * dx^n, the discrete normalisation (should be 1).
    fn lattice_sum_2d(h: f64, dx: f64) -> f64 {
        let k = CubicSpline::<D2>::new(h);
        let n = (2.0 * h / dx).ceil() as i64 + 1;
        let mut sum = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                let r = DVec2::new(i as f64 * dx, j as f64 * dx);
                sum += k.value(r.length()) * dx * dx;
            }
        }
        sum
    }

    fn lattice_sum_3d(h: f64, dx: f64) -> f64 {
        let k = CubicSpline::<D3>::new(h);
        let n = (2.0 * h / dx).ceil() as i64 + 1;
        let mut sum = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                for l in -n..=n {
                    let r = DVec3::new(i as f64, j as f64, l as f64) * dx;
                    sum += k.value(r.length()) * dx * dx * dx;
                }
            }
        }
        sum
    }

    #[test]
    fn kernel_integrates_to_one_on_a_lattice() {
        // Fine lattice: the quadrature converges to the integral of psi_h.
        assert!((lattice_sum_2d(0.02, 0.002) - 1.0).abs() < 1e-3);
        assert!((lattice_sum_3d(0.02, 0.004) - 1.0).abs() < 1e-3);
        // The paper's h = spacing, and the 2D slice's h = 1.3 spacing.
        assert!((lattice_sum_3d(0.02, 0.02) - 1.0).abs() < 1e-3);
        assert!((lattice_sum_2d(0.026, 0.02) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn kernel_gradient_is_antisymmetric_and_sums_to_zero() {
        let k = CubicSpline::<D3>::new(0.02);
        let dx = 0.02;
        let mut sum = DVec3::ZERO;
        for i in -2i32..=2 {
            for j in -2i32..=2 {
                for l in -2i32..=2 {
                    let r = DVec3::new(i as f64 + 0.1, j as f64 - 0.2, l as f64 + 0.05) * dx;
                    let g = k.gradient(r, r.length_squared());
                    let g_back = k.gradient(-r, r.length_squared());
                    assert_eq!(g, -g_back, "grad psi must be odd in r");
                    sum += g;
                }
            }
        }
        // Gradient lattice sum on a symmetric (unshifted) lattice vanishes.
        let mut sym = DVec3::ZERO;
        for i in -2i32..=2 {
            for j in -2i32..=2 {
                for l in -2i32..=2 {
                    let r = DVec3::new(i as f64, j as f64, l as f64) * dx;
                    if r.length_squared() > 0.0 {
                        sym += k.gradient(r, r.length_squared());
                    }
                }
            }
        }
        assert!(sym.length() < 1e-9, "{sym:?}");
        assert!(sum.is_finite());
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let k = CubicSpline::<D2>::new(0.02);
        for &d in &[0.003, 0.011, 0.019, 0.021, 0.03, 0.0399] {
            let r = DVec2::new(d * 0.6, d * 0.8);
            let g = k.gradient(r, r.length_squared());
            let eps = 1e-7;
            let fd = (k.value(d + eps) - k.value(d - eps)) / (2.0 * eps);
            let radial = g.dot(r) / d;
            assert!(
                (radial - fd).abs() < 1e-4 * fd.abs().max(1.0),
                "d={d} {radial} {fd}"
            );
        }
        assert_eq!(k.value(0.04), 0.0);
        assert_eq!(k.gradient(DVec2::new(0.05, 0.0), 0.0025), DVec2::ZERO);
    }
}
