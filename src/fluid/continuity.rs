//! Density rate by the anti-symmetrised continuity equation (3.9).

use crate::dim::Dim;
use crate::exec::fill_with;
use crate::fluid::pair_sums::{LanePairs, PairTerm, SumWindows};
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use crate::simd::{dot, minus, Lanes};
use std::cell::RefCell;

thread_local! {
    /// m_j / rho_j of every point, reused from call to call by the thread that calls.
    static VOLUMES: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The pair term of (3.9): d_ij = (u_i - u_j) . grad psi_ij is the same from both sides (both
/// factors change sign), so i receives V_j d_ij and j receives V_i d_ij.
struct Continuity<'a, V> {
    vel: &'a [V],
    volume: &'a [f64],
}

impl<D: Dim> PairTerm<D> for Continuity<'_, D::V> {
    type Sum = f64;
    type Point = (D::V, f64);

    fn points(&self) -> usize {
        self.vel.len().min(self.volume.len())
    }

    #[inline(always)]
    unsafe fn point(&self, i: usize) -> (D::V, f64) {
        (*self.vel.get_unchecked(i), *self.volume.get_unchecked(i))
    }

    #[inline(always)]
    unsafe fn pairs<L: Lanes>(&self, &(ui, vi): &(D::V, f64), pairs: &LanePairs<L>) -> (L, L) {
        // (u_j - u_i) . grad psi_ji = (u_i - u_j) . grad psi_ij: each product's two factors
        // negated.
        let du_ji = minus::<D, L>(&L::gather_vectors(self.vel, &pairs.j), ui);
        let d = dot::<D, L>(&du_ji, &pairs.grad_ji);
        (L::gather(self.volume, &pairs.j) * d, L::splat(vi) * d)
    }
}

/// d rho_i / dt = rho_i sum_j (m_j / rho_j) (u_i - u_j) . grad psi_h(r_i - r_j)   (3.9)
/// for fluid points, and with `dynamic_boundaries` for walls and body points too (their sums
/// run over fluid neighbours); zero for every other kind (density held at rho0).
#[allow(clippy::too_many_arguments)]
pub fn density_rates<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    vel: &[D::V],
    rho: &[f64],
    mass: &[f64],
    dynamic_boundaries: bool,
    windows: &mut SumWindows<f64>,
    out: &mut [f64],
) {
    let finish = |i: usize, sum: f64| {
        if kind[i].has_density_rate(dynamic_boundaries) {
            rho[i] * sum
        } else {
            0.0
        }
    };
    // m_j / rho_j once per point rather than once per pair.
    // The buffer is taken out of the thread-local for the loop: a job this thread steals
    // meanwhile (another simulation's step) then finds none and makes its own.
    let mut volume = VOLUMES.with(|v| std::mem::take(&mut *v.borrow_mut()));
    fill_with(&mut volume, mass.len(), |i| mass[i] / rho[i]);
    let term = Continuity {
        vel,
        volume: &volume,
    };
    lists.pair_sums(&term, windows, out, finish);
    VOLUMES.with(|v| *v.borrow_mut() = volume);
}
