//! Acceleration by the anti-symmetrised momentum equation (3.11), with the optional artificial
//! viscosity (not the paper's) summed in the same pass over the pairs.

use crate::dim::{Dim, Vector};
use crate::fluid::artificial_viscosity::ViscousState;
use crate::neighbours::{LaneTerm, NeighbourLists, PairTerm, SumWindows};
use crate::particles::Kind;

/// The pair term of (3.11): with s_ij = p_i / rho_i^2 + p_j / rho_j^2 (the same from both
/// sides) and grad psi_ji = -grad psi_ij, i receives m_j s_ij grad psi_ij and j receives
/// -m_i s_ij grad psi_ij. The viscous Pi_ij is symmetric too; it is added for fluid receivers
/// only. The sums are of what is subtracted from b.
struct Momentum<'a, V: Vector, const VISCOUS: bool> {
    kind: &'a [Kind],
    mass: &'a [f64],
    p_over_rho2: &'a [f64],
    viscosity: Option<&'a ViscousState<'a, V>>,
}

impl<V: Vector, const VISCOUS: bool> PairTerm<V> for Momentum<'_, V, VISCOUS> {
    type Sum = V;
    /// i, p_i / rho_i^2, m_i, whether i is fluid.
    type Point = (usize, f64, f64, bool);

    #[inline(always)]
    fn point(&self, i: usize) -> Self::Point {
        (
            i,
            self.p_over_rho2[i],
            self.mass[i],
            self.kind[i] == Kind::Fluid,
        )
    }

    #[inline(always)]
    fn pair(&self, &(i, pi, mi, fluid_i): &Self::Point, j: usize, r: V, grad: V) -> (V, V) {
        let s = pi + self.p_over_rho2[j];
        let mj = self.mass[j];
        match self.viscosity {
            Some(visc) if VISCOUS => {
                let viscous = visc.pair_pi(i, j, r);
                let fluid_j = self.kind[j] == Kind::Fluid;
                let si = if fluid_i { s + viscous } else { s };
                let sj = if fluid_j { s + viscous } else { s };
                (grad * (mj * si), -(grad * (mi * sj)))
            }
            _ => (grad * (mj * s), -(grad * (mi * s))),
        }
    }
}

/// [`Momentum::pair`] for four pairs: lane by lane the same operations.
#[cfg(target_arch = "x86_64")]
impl<D: Dim, const VISCOUS: bool> LaneTerm<D> for Momentum<'_, D::V, VISCOUS> {
    #[inline(always)]
    unsafe fn four_pairs(
        &self,
        &(i, pi, mi, fluid_i): &Self::Point,
        pairs: &crate::neighbours::FourPairs,
    ) -> (crate::neighbours::LaneSums, crate::neighbours::LaneSums) {
        use crate::neighbours::{gather, select};
        use std::arch::x86_64::*;
        let s = _mm256_add_pd(_mm256_set1_pd(pi), gather(self.p_over_rho2, &pairs.j));
        let mj = gather(self.mass, &pairs.j);
        let (si, sj) = match self.viscosity {
            Some(visc) if VISCOUS => {
                let viscous = visc.four_pi::<D>(i, pairs);
                let with = _mm256_add_pd(s, viscous);
                let fluid_j = pairs
                    .j
                    .map(|j| -i64::from(self.kind[j as usize] == Kind::Fluid));
                let fluid_j = _mm256_castsi256_pd(_mm256_loadu_si256(fluid_j.as_ptr().cast()));
                (if fluid_i { with } else { s }, select(fluid_j, with, s))
            }
            _ => (s, s),
        };
        let (ki, kj) = (_mm256_mul_pd(mj, si), _mm256_mul_pd(_mm256_set1_pd(mi), sj));
        let sign = _mm256_set1_pd(-0.0);
        let (mut to_i, mut to_j) = ([_mm256_setzero_pd(); 3], [_mm256_setzero_pd(); 3]);
        for axis in 0..D::N {
            to_i[axis] = _mm256_mul_pd(pairs.grad[axis], ki);
            // -(x): the sign bit flipped, as the scalar negation does.
            to_j[axis] = _mm256_xor_pd(_mm256_mul_pd(pairs.grad[axis], kj), sign);
        }
        (to_i, to_j)
    }

    fn points(&self) -> usize {
        let own = self
            .kind
            .len()
            .min(self.mass.len())
            .min(self.p_over_rho2.len());
        match self.viscosity {
            Some(visc) if VISCOUS => own.min(visc.points()),
            _ => own,
        }
    }

    #[inline(always)]
    fn lane_sum(c: &[[f64; 4]; 3], l: usize) -> D::V {
        let mut v = D::V::ZERO;
        for axis in 0..D::N {
            v.set_comp(axis, c[axis][l]);
        }
        v
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl<D: Dim, const VISCOUS: bool> LaneTerm<D> for Momentum<'_, D::V, VISCOUS> {}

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
    if viscosity.is_some() {
        let term = Momentum::<D::V, true> {
            kind,
            mass,
            p_over_rho2,
            viscosity,
        };
        lists.pair_sums_lanes(&term, windows, out, finish);
    } else {
        let term = Momentum::<D::V, false> {
            kind,
            mass,
            p_over_rho2,
            viscosity: None,
        };
        lists.pair_sums_lanes(&term, windows, out, finish);
    }
}
