//! Density rate by the anti-symmetrised continuity equation (3.9).

use crate::dim::{Dim, Vector};
use crate::neighbours::{min_len, NeighbourLists};
use crate::particles::Kind;
use rayon::prelude::*;
use std::cell::RefCell;

thread_local! {
    /// m_j / rho_j of every point, reused from call to call by the thread that calls.
    static VOLUMES: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// d rho_i / dt = rho_i sum_j (m_j / rho_j) (u_i - u_j) . grad psi_h(r_i - r_j)   (3.9)
/// for fluid points, and with `dynamic_boundaries` for walls and body points too (their sums
/// run over fluid neighbours); zero for every other kind (density held at rho0).
pub fn density_rates<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    vel: &[D::V],
    rho: &[f64],
    mass: &[f64],
    dynamic_boundaries: bool,
    out: &mut [f64],
) {
    // m_j / rho_j once per point rather than once per pair: the same quotient, so the same sum.
    // The buffer is taken out of the thread-local for the loop: a job this thread steals
    // meanwhile (another simulation's step) then finds none and makes its own.
    let mut volume = VOLUMES.with(|v| std::mem::take(&mut *v.borrow_mut()));
    volume.clear();
    volume.par_extend(
        mass.par_iter()
            .zip(rho)
            .with_min_len(min_len(4096))
            .map(|(&m, &r)| m / r),
    );
    {
        let volume = &volume[..];
        lists.par_for_each_point(out, |i, slot, pairs| {
            if !kind[i].has_density_rate(dynamic_boundaries) {
                *slot = 0.0;
                return;
            }
            let ui = vel[i];
            let mut sum = 0.0;
            for pair in pairs {
                let j = pair.j;
                sum += volume[j] * (ui - vel[j]).dot(pair.grad); // (3.9)
            }
            *slot = rho[i] * sum;
        });
    }
    VOLUMES.with(|v| *v.borrow_mut() = volume);
}
