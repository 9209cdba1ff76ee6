//! Acceleration by the anti-symmetrised momentum equation (3.11), with the optional artificial
//! viscosity (not the paper's) summed in the same pass over the pairs.

use crate::dim::{Dim, Vector};
use crate::fluid::artificial_viscosity::{ViscousState, ViscousTerm};
use crate::fluid::pair_sums::{LanePairs, PairTerm, SumWindows};
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use crate::simd::{negated, scaled, Axes, Lanes};

/// The pair term of (3.11): with s_ij = p_i / rho_i^2 + p_j / rho_j^2 (the same from both
/// sides) and grad psi_ji = -grad psi_ij, i receives m_j s_ij grad psi_ij and j receives
/// -m_i s_ij grad psi_ij. The viscous Pi_ij is symmetric too; it is added for fluid receivers
/// only. The sums are of what is subtracted from b.
struct Momentum<'a, V: Vector, const VISCOUS: bool> {
    kind: &'a [Kind],
    mass: &'a [f64],
    p_over_rho2: &'a [f64],
    /// The viscosity's arrays and constants (empty, and unread, unless `VISCOUS`).
    viscosity: ViscousTerm<'a, V>,
}

impl<D: Dim, const VISCOUS: bool> PairTerm<D> for Momentum<'_, D::V, VISCOUS> {
    type Sum = D::V;
    /// p_i / rho_i^2, m_i, whether i is fluid, and for the viscosity u_i and rho_i.
    type Point = (f64, f64, bool, D::V, f64);

    fn points(&self) -> usize {
        let own = self
            .kind
            .len()
            .min(self.mass.len())
            .min(self.p_over_rho2.len());
        if VISCOUS {
            own.min(self.viscosity.points())
        } else {
            own
        }
    }

    #[inline(always)]
    unsafe fn point(&self, i: usize) -> Self::Point {
        let (vel, rho) = if VISCOUS {
            self.viscosity.point_unchecked(i)
        } else {
            (D::V::ZERO, 0.0)
        };
        (
            *self.p_over_rho2.get_unchecked(i),
            *self.mass.get_unchecked(i),
            *self.kind.get_unchecked(i) == Kind::Fluid,
            vel,
            rho,
        )
    }

    #[inline(always)]
    unsafe fn pairs<L: Lanes>(
        &self,
        &(pi, mi, fluid_i, vel_i, rho_i): &Self::Point,
        pairs: &LanePairs<L>,
    ) -> (Axes<L>, Axes<L>) {
        let s = L::splat(pi) + L::gather(self.p_over_rho2, &pairs.j);
        let mj = L::gather(self.mass, &pairs.j);
        let (si, sj) = if VISCOUS {
            let viscous = self.viscosity.pi::<D, L>(vel_i, rho_i, pairs);
            let with = s + viscous;
            let kind = self.kind;
            let fluid_j = L::mask_of(&pairs.j, |j| *kind.get_unchecked(j) == Kind::Fluid);
            (if fluid_i { with } else { s }, L::select(fluid_j, with, s))
        } else {
            (s, s)
        };
        let (ki, kj) = (mj * si, L::splat(mi) * sj);
        // grad psi_ij k_i = -(grad psi_ji k_i), an exact negation; -(grad psi_ij k_j) =
        // grad psi_ji k_j.
        (
            negated::<D, L>(&scaled::<D, L>(&pairs.grad_ji, ki)),
            scaled::<D, L>(&pairs.grad_ji, kj),
        )
    }
}

/// du_i/dt = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad psi_h(r_i - r_j) + b   (3.11)
///
/// `p_over_rho2[j]` is p_j / rho_j^2. For fluid points `body_force` is added, and with
/// `viscosity` the viscous term is subtracted with the pressure term of each pair. For rigid
/// points the pairs are with fluid only and p_i = 0, so the result is the pressure part of
/// (3.22) divided by m_i c_V; the body adds gravity itself. Other kinds get zero.
#[allow(clippy::too_many_arguments)]
pub fn accelerations<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    mass: &[f64],
    p_over_rho2: &[f64],
    body_force: D::V,
    viscosity: Option<&ViscousState<'_, D::V>>,
    windows: &mut SumWindows<D::V>,
    out: &mut [D::V],
) {
    let finish = |i: usize, sum: D::V| match kind[i] {
        Kind::Fluid => body_force - sum,
        Kind::Rigid => -sum,
        _ => D::V::ZERO,
    };
    if let Some(visc) = viscosity {
        let term = Momentum::<D::V, true> {
            kind,
            mass,
            p_over_rho2,
            viscosity: visc.term(),
        };
        lists.pair_sums(&term, windows, out, finish);
    } else {
        let term = Momentum::<D::V, false> {
            kind,
            mass,
            p_over_rho2,
            viscosity: ViscousTerm::default(),
        };
        lists.pair_sums(&term, windows, out, finish);
    }
}
