//! Monaghan's artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, eq. 4.1):
//! NOT part of the paper, whose fluid is inviscid. Off (alpha = 0) unless a scene sets
//! `numerics.artificial_viscosity`; scenes that set it say why.
//!
//! a_i += -sum_j m_j Pi_ij grad psi_ij, for approaching pairs (u_ij . r_ij < 0)
//! Pi_ij = -alpha c h (u_ij . r_ij) / ((|r_ij|^2 + 0.01 h^2) rho_ij), rho_ij = (rho_i + rho_j) / 2,
//! and Pi_ij = 0 otherwise. Pi_ij is symmetric and grad psi_ij antisymmetric, so pairs of fluid
//! points exchange equal and opposite momentum.
//!
//! The sum is taken in the same pass over the pairs as (3.11) (`momentum::accelerations`), which
//! reads the lists once; this module owns the pair term.

use crate::dim::Vector;
use crate::neighbours::Pair;

/// The term's constants, derived once when the simulation is built.
#[derive(Clone, Debug)]
pub struct ArtificialViscosity {
    /// alpha c h.
    alpha_c_h: f64,
    /// 0.01 h^2, which keeps the term finite for close pairs.
    eps: f64,
}

/// What the pair term reads, borrowed for one evaluation of the accelerations.
pub struct ViscousState<'a, V: Vector> {
    params: &'a ArtificialViscosity,
    /// u(t) of every point (walls carry their Dirichlet velocity, the board its rigid velocity).
    vel: &'a [V],
    rho: &'a [f64],
}

impl ArtificialViscosity {
    pub fn new(alpha: f64, speed_of_sound: f64, h: f64) -> Self {
        Self {
            alpha_c_h: alpha * speed_of_sound * h,
            eps: 0.01 * h * h,
        }
    }

    pub fn state<'a, V: Vector>(&'a self, vel: &'a [V], rho: &'a [f64]) -> ViscousState<'a, V> {
        ViscousState {
            params: self,
            vel,
            rho,
        }
    }
}

impl<V: Vector> ViscousState<'_, V> {
    /// u(t) and rho of every point, and the constants alpha c h and 0.01 h^2: what the
    /// single-precision form of the term reads.
    pub fn parts(&self) -> (&[V], &[f64], f64, f64) {
        (self.vel, self.rho, self.params.alpha_c_h, self.params.eps)
    }

    /// The arrays and constants by value, for the pair term ([`ViscousTerm`]).
    pub fn term(&self) -> ViscousTerm<'_, V> {
        ViscousTerm {
            vel: self.vel,
            rho: self.rho,
            alpha_c_h: self.params.alpha_c_h,
            eps: self.params.eps,
        }
    }

    /// m_j Pi_ij grad psi_ij for the pair (i, j), zero for separating pairs. r_ij is the
    /// pair's minimum image (periodic axes), as the lists give it. The term is computed for
    /// every pair and then selected: in 2D, where about half the pairs approach in no
    /// predictable pattern, a branch costs more than the division (the selected value is the
    /// same).
    #[inline(always)]
    pub fn pair_term(&self, i: usize, pair: &Pair<V>, mass_j: f64) -> V {
        let (j, r) = (pair.j, pair.r);
        let ur = (self.vel[i] - self.vel[j]).dot(r);
        let c = self.params;
        let pi =
            -c.alpha_c_h * ur / ((r.length_squared() + c.eps) * 0.5 * (self.rho[i] + self.rho[j]));
        let term = pair.grad * (mass_j * pi);
        if ur < 0.0 {
            term
        } else {
            V::ZERO
        }
    }
}

/// [`ViscousState`]'s arrays and constants held by value, for the pair term in the momentum
/// sum ([`ViscousState::term`]): its lane loop reads them through the sum's own reference
/// rather than through a second one, which the compiler re-reads in every group of four pairs.
/// Empty where a scene has no viscosity.
#[derive(Clone, Copy, Debug, Default)]
pub struct ViscousTerm<'a, V> {
    vel: &'a [V],
    rho: &'a [f64],
    /// alpha c h.
    alpha_c_h: f64,
    /// 0.01 h^2.
    eps: f64,
}

impl<V: Vector> ViscousTerm<'_, V> {
    /// The number of points the arrays hold.
    pub fn points(&self) -> usize {
        self.vel.len().min(self.rho.len())
    }

    /// Pi_ij of the pair (i, j) with r = r_i - r_j, zero for separating pairs: the same from
    /// both sides, so one evaluation serves both points of a pair. The value is computed for
    /// every pair and then masked.
    #[inline(always)]
    pub fn pair_pi(&self, i: usize, j: usize, r: V) -> f64 {
        let ur = (self.vel[i] - self.vel[j]).dot(r);
        let pi = -self.alpha_c_h * ur
            / ((r.length_squared() + self.eps) * 0.5 * (self.rho[i] + self.rho[j]));
        // A mask rather than a branch (which the compiler would put around the division):
        // about half the pairs approach, in no pattern a predictor learns.
        let approaching = u64::from(ur < 0.0).wrapping_neg();
        f64::from_bits(pi.to_bits() & approaching)
    }

    /// u_i and rho_i, what [`Self::four_pi`] reads of the first point.
    ///
    /// # Safety
    /// `i` indexes the arrays ([`Self::points`]).
    #[inline(always)]
    pub unsafe fn point_unchecked(&self, i: usize) -> (V, f64) {
        (*self.vel.get_unchecked(i), *self.rho.get_unchecked(i))
    }

    /// [`Self::pair_pi`] for four pairs (i, j_l), with `vel_i` and `rho_i` u_i and
    /// rho_i: lane by lane the same operations.
    ///
    /// # Safety
    /// AVX2, and every j_l indexes the arrays.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub unsafe fn four_pi<D: crate::dim::Dim<V = V>>(
        &self,
        vel_i: V,
        rho_i: f64,
        pairs: &crate::neighbours::FourPairs,
    ) -> std::arch::x86_64::__m256d {
        use crate::neighbours::{dot, gather, negated_difference};
        use std::arch::x86_64::*;
        // (u_j - u_i) . (r_j - r_i) = u_ij . r_ij and |r_ji|^2 = |r_ij|^2: each product's
        // factors negated or squared.
        let du_ji = negated_difference::<D>(vel_i, self.vel, &pairs.j);
        let ur = dot::<D>(&du_ji, &pairs.r_ji);
        let r2 = dot::<D>(&pairs.r_ji, &pairs.r_ji);
        let rho_sum = _mm256_add_pd(_mm256_set1_pd(rho_i), gather(self.rho, &pairs.j));
        let denominator = _mm256_mul_pd(
            _mm256_mul_pd(
                _mm256_add_pd(r2, _mm256_set1_pd(self.eps)),
                _mm256_set1_pd(0.5),
            ),
            rho_sum,
        );
        let pi = _mm256_div_pd(
            _mm256_mul_pd(_mm256_set1_pd(-self.alpha_c_h), ur),
            denominator,
        );
        let approaching = _mm256_cmp_pd::<_CMP_LT_OQ>(ur, _mm256_setzero_pd());
        _mm256_and_pd(pi, approaching)
    }
}
