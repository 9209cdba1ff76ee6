//! The leapfrog integrator (3.13)-(3.16) for fluid points, and constant-velocity advection of
//! ghosts. Walls are never touched and rigid points are moved by their body.
//!
//! The paper leaves the density's time integration open. Two choices exist here
//! ([`DensityUpdate`]); the default evaluates (3.9) with the half-step velocities u(t + tau/2),
//! which makes the (rho, u) pair a staggered, energy-neutral leapfrog. Evaluating it with the
//! extrapolated full-step u(t) of (3.15) amplifies every acoustic mode by 1 + O((c k tau)^2) per
//! step and blows up without artificial dissipation (docs/paper-mapping.md has the analysis).

use crate::dim::Dim;
use crate::exec::{min_len, runs_inline};
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// The scene's choice of the velocity (3.9) sees, which the step reads.
pub use crate::scene::DensityUpdate;

/// Chunk length of the parallel loops: large enough to amortise scheduling.
const CHUNK: usize = 4096;

/// (3.16): u(-tau/2) = u(0) - du/dt(0) tau/2, done once before the first step.
pub fn half_step_start<D: Dim>(p: &mut Particles<D>, acc: &[D::V], dt: f64) {
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            p.vel_half[i] = p.vel[i] - acc[i] * (0.5 * dt);
        }
    }
}

/// u(t+tau/2) = u(t-tau/2) + du/dt(t) tau   (3.13), fluid points only.
pub fn kick<D: Dim>(p: &mut Particles<D>, acc: &[D::V], dt: f64) {
    let run = |vel_half: &mut [D::V], kind: &[Kind], acc: &[D::V]| {
        // Zipped: no bounds checks.
        for ((u, &kind), &a) in vel_half.iter_mut().zip(kind).zip(acc) {
            if kind == Kind::Fluid {
                *u += a * dt;
            }
        }
    };
    // A 2D scene's thousand points in one plain loop: no rayon call per step.
    if runs_inline(p.len()) {
        return run(&mut p.vel_half, &p.kind, acc);
    }
    p.vel_half
        .par_chunks_mut(CHUNK)
        .zip(p.kind.par_chunks(CHUNK))
        .zip(acc.par_chunks(CHUNK))
        .with_min_len(min_len(1))
        .for_each(|((vel_half, kind), acc)| run(vel_half, kind, acc));
}

/// Moves every point from t to t + tau after the kick.
///
/// Fluid: r(t+tau) = r(t) + u(t+tau/2) tau (3.14), u(t+tau) = u(t+tau/2) + du/dt(t) tau/2
/// (3.15), rho(t+tau) = rho(t) + tau drho/dt. Ghosts: r += u tau with u fixed.
/// With `dynamic_boundaries` walls and body points integrate their density too, kept >= rho0
/// (a boundary pulls no fluid): the dynamic boundary condition of Crespo et al. (2007).
pub fn drift<D: Dim>(
    p: &mut Particles<D>,
    acc: &[D::V],
    drho: &[f64],
    dt: f64,
    dynamic_boundaries: Option<f64>,
) {
    let half = 0.5 * dt;
    let run = |(pos, vel, vel_half, rho, kind, acc, drho): DriftColumns<'_, D::V>| {
        // Every column cut to the run's length, so that the loop carries no bounds checks.
        let n = pos.len();
        let (vel, vel_half, rho) = (&mut vel[..n], &vel_half[..n], &mut rho[..n]);
        let (kind, acc, drho) = (&kind[..n], &acc[..n], &drho[..n]);
        for k in 0..n {
            match kind[k] {
                Kind::Fluid => {
                    let uh = vel_half[k];
                    pos[k] += uh * dt; // (3.14)
                    vel[k] = uh + acc[k] * half; // (3.15)
                    rho[k] += drho[k] * dt; // (3.9), integrated over the step
                }
                Kind::InflowGhost | Kind::OutflowGhost => {
                    pos[k] += vel[k] * dt;
                }
                Kind::Wall | Kind::Rigid => {
                    if let Some(rho0) = dynamic_boundaries {
                        rho[k] = (rho[k] + drho[k] * dt).max(rho0);
                    }
                }
            }
        }
    };
    // A 2D scene's thousand points in one plain loop: no rayon call per step.
    if runs_inline(p.len()) {
        let n = p.len();
        return run((
            &mut p.pos,
            &mut p.vel,
            &p.vel_half,
            &mut p.rho,
            &p.kind,
            &acc[..n],
            &drho[..n],
        ));
    }
    (
        p.pos.par_chunks_mut(CHUNK),
        p.vel.par_chunks_mut(CHUNK),
        p.vel_half.par_chunks(CHUNK),
        p.rho.par_chunks_mut(CHUNK),
        p.kind.par_chunks(CHUNK),
        acc.par_chunks(CHUNK),
        drho.par_chunks(CHUNK),
    )
        .into_par_iter()
        .with_min_len(min_len(1))
        .for_each(run);
}

/// The columns [`drift`] reads and writes, over one run of points.
type DriftColumns<'a, V> = (
    &'a mut [V],
    &'a mut [V],
    &'a [V],
    &'a mut [f64],
    &'a [Kind],
    &'a [V],
    &'a [f64],
);
