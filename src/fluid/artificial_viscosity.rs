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

use crate::dim::{Dim, Vector};
use crate::fluid::pair_sums::LanePairs;
#[cfg(test)]
use crate::neighbours::Pair;
use crate::simd::{dot, minus, Lanes};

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
    #[cfg(test)]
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

    /// u_i and rho_i, what [`Self::pi`] reads of the first point.
    ///
    /// # Safety
    /// `i` indexes the arrays ([`Self::points`]).
    #[inline(always)]
    pub unsafe fn point_unchecked(&self, i: usize) -> (V, f64) {
        (*self.vel.get_unchecked(i), *self.rho.get_unchecked(i))
    }

    /// Pi_ij of a group of pairs (i, j_l), with `vel_i` and `rho_i` u_i and rho_i, zero for
    /// separating pairs: the same from both sides, so one evaluation serves both points of a
    /// pair. (u_j - u_i) . (r_j - r_i) = u_ij . r_ij and |r_ji|^2 = |r_ij|^2 bit for bit: each
    /// product's factors negated or squared.
    ///
    /// # Safety
    /// Every j_l indexes the arrays, and the processor has `L`'s instructions.
    #[inline(always)]
    pub unsafe fn pi<D: Dim<V = V>, L: Lanes>(
        &self,
        vel_i: V,
        rho_i: f64,
        pairs: &LanePairs<L>,
    ) -> L {
        let du_ji = minus::<D, L>(&L::gather_vectors(self.vel, &pairs.j), vel_i);
        let ur = dot::<D, L>(&du_ji, &pairs.r_ji);
        let r2 = dot::<D, L>(&pairs.r_ji, &pairs.r_ji);
        let rho_sum = L::splat(rho_i) + L::gather(self.rho, &pairs.j);
        let denominator = (r2 + L::splat(self.eps)) * L::splat(0.5) * rho_sum;
        let pi = L::splat(-self.alpha_c_h) * ur / denominator;
        // Computed for every pair and then masked rather than branched on (which the compiler
        // would put around the division): about half the pairs approach, in no pattern a
        // predictor learns.
        pi.and(ur.lt(L::splat(0.0)))
    }
}
