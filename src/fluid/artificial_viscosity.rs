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

/// The term's constants, derived once when the simulation is built.
#[derive(Clone, Debug)]
pub struct ArtificialViscosity {
    /// alpha c h.
    alpha_c_h: f64,
    /// 0.01 h^2, which keeps the term finite for close pairs.
    eps: f64,
    /// (axis, length, length / 2) of every periodic axis: r_ij is taken by the minimum image
    /// along them.
    periodic: Vec<(usize, f64, f64)>,
}

/// What the pair term reads, borrowed for one evaluation of the accelerations.
pub struct ViscousState<'a, V: Vector> {
    params: &'a ArtificialViscosity,
    pos: &'a [V],
    /// u(t) of every point (walls carry their Dirichlet velocity, the board its rigid velocity).
    vel: &'a [V],
    rho: &'a [f64],
}

impl ArtificialViscosity {
    /// `periodic`: (axis, length) of every periodic axis.
    pub fn new(alpha: f64, speed_of_sound: f64, h: f64, periodic: &[(usize, f64)]) -> Self {
        Self {
            alpha_c_h: alpha * speed_of_sound * h,
            eps: 0.01 * h * h,
            periodic: periodic.iter().map(|&(a, l)| (a, l, 0.5 * l)).collect(),
        }
    }

    pub fn state<'a, V: Vector>(
        &'a self,
        pos: &'a [V],
        vel: &'a [V],
        rho: &'a [f64],
    ) -> ViscousState<'a, V> {
        ViscousState {
            params: self,
            pos,
            vel,
            rho,
        }
    }
}

impl<V: Vector> ViscousState<'_, V> {
    /// r_i - r_j by the minimum image along the periodic axes. Neighbours are within 2h, far
    /// less than half a period, so one shift by the period is enough (and is exactly what
    /// `x - len * round(x / len)` gives there).
    #[inline(always)]
    fn separation(&self, i: usize, j: usize) -> V {
        let mut r = self.pos[i] - self.pos[j];
        for &(axis, len, half) in &self.params.periodic {
            let x = r.comp(axis);
            if x > half {
                r.set_comp(axis, x - len);
            } else if x < -half {
                r.set_comp(axis, x + len);
            }
        }
        r
    }

    /// m_j Pi_ij grad psi_ij for the pair (i, j), zero for separating pairs.
    #[inline(always)]
    pub fn pair_term(&self, i: usize, j: usize, mass_j: f64, grad: V) -> V {
        let r = self.separation(i, j);
        let ur = (self.vel[i] - self.vel[j]).dot(r);
        if ur < 0.0 {
            let c = self.params;
            let pi = -c.alpha_c_h * ur
                / ((r.length_squared() + c.eps) * 0.5 * (self.rho[i] + self.rho[j]));
            grad * (mass_j * pi)
        } else {
            V::ZERO
        }
    }
}
