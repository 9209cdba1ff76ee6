//! Monaghan's artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, eq. 4.1):
//! NOT part of the paper, whose fluid is inviscid. Off (alpha = 0) unless a scene sets
//! `numerics.artificial_viscosity`; scenes that set it say why.
//!
//! a_i += -sum_j m_j Pi_ij grad psi_ij, for approaching pairs (u_ij . r_ij < 0)
//! Pi_ij = -alpha c h (u_ij . r_ij) / ((|r_ij|^2 + 0.01 h^2) rho_ij), rho_ij = (rho_i + rho_j) / 2,
//! and Pi_ij = 0 otherwise. Pi_ij is symmetric and grad psi_ij antisymmetric, so pairs of fluid
//! points exchange equal and opposite momentum.

use crate::dim::Vector;
use crate::neighbours::{min_len, NeighbourLists, MIN_CHUNKS_PER_TASK};
use crate::particles::Kind;
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct ArtificialViscosity {
    pub alpha: f64,
    pub speed_of_sound: f64,
    pub h: f64,
    /// (axis, length) of every periodic axis: r_ij is taken by the minimum image along them.
    pub periodic: Vec<(usize, f64)>,
}

/// r_i - r_j by the minimum image along periodic axes `(axis, length)`.
#[inline(always)]
fn separation<V: Vector>(a: V, b: V, periodic: &[(usize, f64)]) -> V {
    let mut r = a - b;
    for &(axis, len) in periodic {
        let x = r.comp(axis);
        r.set_comp(axis, x - len * (x / len).round());
    }
    r
}

impl ArtificialViscosity {
    /// Adds the viscous acceleration of fluid points to `acc`. `vel` is u(t) of every point
    /// (walls carry their Dirichlet velocity, the board its rigid velocity).
    #[allow(clippy::too_many_arguments)]
    pub fn add_accelerations<V: Vector>(
        &self,
        lists: &NeighbourLists<V>,
        kind: &[Kind],
        pos: &[V],
        vel: &[V],
        rho: &[f64],
        mass: &[f64],
        acc: &mut [V],
    ) {
        let alpha_c_h = self.alpha * self.speed_of_sound * self.h;
        let eps = 0.01 * self.h * self.h;
        let periodic = self.periodic.as_slice();
        acc.par_chunks_mut(lists.chunk_size)
            .zip(lists.chunks.par_iter())
            .with_min_len(min_len(MIN_CHUNKS_PER_TASK))
            .for_each(|(acc, chunk)| {
                for (k, slot) in acc.iter_mut().enumerate() {
                    let i = chunk.start + k;
                    if kind[i] != Kind::Fluid {
                        continue;
                    }
                    let (js, grads) = chunk.of(k);
                    let mut sum = V::ZERO;
                    for (&j, &g) in js.iter().zip(grads) {
                        let j = j as usize;
                        let r = separation(pos[i], pos[j], periodic);
                        let ur = (vel[i] - vel[j]).dot(r);
                        if ur < 0.0 {
                            let pi = -alpha_c_h * ur
                                / ((r.length_squared() + eps) * 0.5 * (rho[i] + rho[j]));
                            sum += g * (mass[j] * pi);
                        }
                    }
                    *slot -= sum;
                }
            });
    }
}
