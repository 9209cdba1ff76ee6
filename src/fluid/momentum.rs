//! Acceleration by the anti-symmetrised momentum equation (3.11), with the optional artificial
//! viscosity (not the paper's) summed in the same pass over the pairs.

use crate::dim::{Dim, Vector};
use crate::fluid::artificial_viscosity::ViscousState;
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;

/// du_i/dt = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad psi_h(r_i - r_j) + b   (3.11)
///
/// `p_over_rho2[j]` is p_j / rho_j^2. For fluid points `body_force` is added, and with
/// `viscosity` the viscous sum is subtracted after it (kept as its own sum, so the result is the
/// same as a separate pass). For rigid points the neighbour lists hold fluid only and p_i = 0, so
/// the result is the pressure part of (3.22) divided by m_i c_V; the body adds gravity itself.
/// Other kinds get zero.
pub fn accelerations<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    mass: &[f64],
    p_over_rho2: &[f64],
    body_force: D::V,
    viscosity: Option<&ViscousState<'_, D::V>>,
    out: &mut [D::V],
) {
    lists.par_for_each_point(out, |i, slot, pairs| {
        let ki = kind[i];
        if !matches!(ki, Kind::Fluid | Kind::Rigid) {
            *slot = D::V::ZERO;
            return;
        }
        let pi = p_over_rho2[i];
        let mut sum = D::V::ZERO;
        *slot = match viscosity {
            Some(visc) if ki == Kind::Fluid => {
                let mut viscous = D::V::ZERO;
                for pair in pairs {
                    let j = pair.j;
                    sum += pair.grad * (mass[j] * (pi + p_over_rho2[j]));
                    viscous += visc.pair_term(i, &pair, mass[j]);
                }
                (body_force - sum) - viscous
            }
            _ => {
                for pair in pairs {
                    let j = pair.j;
                    sum += pair.grad * (mass[j] * (pi + p_over_rho2[j]));
                }
                if ki == Kind::Fluid {
                    body_force - sum
                } else {
                    -sum
                }
            }
        };
    });
}
