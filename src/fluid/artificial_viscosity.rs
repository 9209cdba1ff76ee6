//! Monaghan's artificial viscosity (Monaghan 1992, "Smoothed particle hydrodynamics", Annu.
//! Rev. Astron. Astrophys. 30, eq. 4.1): NOT part of the paper, whose fluid is inviscid. It is
//! off (alpha = 0) unless a scene sets `numerics.artificial_viscosity`, and scenes that set it
//! say why.
//!
//! a_i += -sum_j m_j Pi_ij grad psi_ij with, for approaching pairs (u_ij . r_ij < 0),
//! Pi_ij = -alpha c mu_ij / rho_ij,  mu_ij = h u_ij . r_ij / (|r_ij|^2 + 0.01 h^2),
//! rho_ij = (rho_i + rho_j) / 2; Pi_ij = 0 otherwise. Pairwise antisymmetric: momentum is kept.

use crate::dim::Vector;
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct ArtificialViscosity {
    pub alpha: f64,
    pub speed_of_sound: f64,
    pub h: f64,
}

impl ArtificialViscosity {
    /// Adds the viscous acceleration of fluid points to `acc`. Needs lists built with
    /// `keep_separation`.
    pub fn add_accelerations<V: Vector>(
        &self,
        lists: &NeighbourLists<V>,
        kind: &[Kind],
        vel: &[V],
        rho: &[f64],
        mass: &[f64],
        acc: &mut [V],
    ) {
        let (alpha_c, h, eps) = (
            self.alpha * self.speed_of_sound,
            self.h,
            0.01 * self.h * self.h,
        );
        acc.par_chunks_mut(lists.chunk_size)
            .zip(lists.chunks.par_iter())
            .for_each(|(acc, chunk)| {
                for (k, slot) in acc.iter_mut().enumerate() {
                    let i = chunk.start + k;
                    if kind[i] != Kind::Fluid {
                        continue;
                    }
                    let (js, grads) = chunk.of(k);
                    let seps = chunk.separations(k);
                    let mut sum = V::ZERO;
                    for ((&j, &g), &r) in js.iter().zip(grads).zip(seps) {
                        let j = j as usize;
                        let ur = (vel[i] - vel[j]).dot(r);
                        if ur < 0.0 {
                            let mu = h * ur / (r.length_squared() + eps);
                            let pi = -alpha_c * mu / (0.5 * (rho[i] + rho[j]));
                            sum += g * (mass[j] * pi);
                        }
                    }
                    *slot -= sum;
                }
            });
    }
}
