//! Blow-up detection: a diverging run stops with the step, the time and the cause.

use crate::boundary::FreeBoundary;
use crate::dim::{Dim, Vector};
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// The first problem found, as (point index, cause); None if the state is sound.
///
/// The density bound applies to points with at least `min_neighbours` neighbours
/// (`neighbours(i)`): an isolated droplet of spray has a continuity density with no meaning
/// (two droplets colliding at several m/s reach any error), and it is still checked for
/// non-finite values and for outrunning the kernel, which is where a real divergence shows.
#[allow(clippy::too_many_arguments)]
pub fn find_problem<D: Dim>(
    p: &Particles<D>,
    rho0: f64,
    max_density_error: f64,
    min_neighbours: usize,
    neighbours: &(dyn Fn(usize) -> usize + Sync),
    dt: f64,
    h: f64,
    domain: &FreeBoundary<D>,
) -> Option<(usize, String)> {
    (0..p.len())
        .into_par_iter()
        .with_min_len(4096)
        .filter_map(|i| {
            if p.kind[i] != Kind::Fluid {
                return None;
            }
            let (x, u, rho) = (p.pos[i], p.vel_half[i], p.rho[i]);
            if !x.is_finite() || !u.is_finite() || !rho.is_finite() {
                return Some((i, format!("fluid point {i} has a non-finite position, velocity or density")));
            }
            let err = (rho / rho0 - 1.0).abs();
            if err > max_density_error && neighbours(i) >= min_neighbours {
                return Some((
                    i,
                    format!(
                        "fluid point {i} at {x:?} has |rho/rho0 - 1| = {err:.3} > numerics.max_density_error = {max_density_error} ({} neighbours)",
                        neighbours(i)
                    ),
                ));
            }
            let travel = u.length() * dt;
            if travel > h {
                return Some((
                    i,
                    format!("fluid point {i} moved {travel:.3e} in one step, more than h = {h}: it outruns the kernel (speed {:.3})", u.length()),
                ));
            }
            let (dist, open) = domain.outside(x);
            if dist > h && !open {
                return Some((i, format!("fluid point {i} leaked {dist:.3e} through a closed face of the domain (more than h)")));
            }
            None
        })
        .min_by_key(|(i, _)| *i)
}
