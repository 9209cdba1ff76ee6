//! The paper's free boundary: a fluid point leaving the domain through an open face becomes a
//! ghost whose velocity no longer changes (density rho0); it becomes fluid again if it re-enters
//! and is removed once it is farther than h outside.

use super::BoundaryCounters;
use crate::dim::{Dim, Vector};
use crate::exec::{runs_inline, PER_POINT_TASK};
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct FreeBoundary<D: Dim> {
    pub min: D::V,
    pub max: D::V,
    /// open[axis][0] for the min face, open[axis][1] for the max face.
    pub open: [[bool; 2]; 3],
    pub periodic: [bool; 3],
    /// A ghost farther than this outside is removed (the paper: h).
    pub removal_distance: f64,
}

impl<D: Dim> FreeBoundary<D> {
    pub fn has_open_face(&self) -> bool {
        self.open.iter().any(|f| f[0] || f[1])
    }

    /// The domain's box widened by `margin` on every non-periodic axis, unbounded on the
    /// periodic ones: what [`Bounds::contains`] tests a point against.
    pub fn widened(&self, margin: f64) -> Bounds {
        let (mut lo, mut hi) = ([f64::NEG_INFINITY; 3], [f64::INFINITY; 3]);
        for axis in (0..D::N).filter(|&axis| !self.periodic[axis]) {
            lo[axis] = self.min.comp(axis) - margin;
            hi[axis] = self.max.comp(axis) + margin;
        }
        Bounds { lo, hi }
    }

    /// How far `p` lies outside the domain (0 inside), and whether it is outside through an
    /// open face.
    #[inline]
    pub fn outside(&self, p: D::V) -> (f64, bool) {
        let mut dist: f64 = 0.0;
        let mut through_open = false;
        for axis in 0..D::N {
            if self.periodic[axis] {
                continue;
            }
            let x = p.comp(axis);
            let below = self.min.comp(axis) - x;
            let above = x - self.max.comp(axis);
            if below > 0.0 {
                dist = dist.max(below);
                through_open |= self.open[axis][0];
            }
            if above > 0.0 {
                dist = dist.max(above);
                through_open |= self.open[axis][1];
            }
        }
        (dist, through_open)
    }

    /// Turns fluid points that left through an open face into ghosts, ghosts that came back
    /// into fluid, and removes ghosts beyond the removal distance. Each point's change depends
    /// on that point alone and the counters are integers, so the chunks of a large scene run in
    /// parallel with the serial loop's results.
    pub fn update(
        &self,
        p: &mut Particles<D>,
        rho0: f64,
        counters: &mut BoundaryCounters,
        remove: &mut Vec<bool>,
    ) {
        remove.clear();
        remove.resize(p.len(), false);
        let (pos, vel) = (&p.pos[..], &p.vel[..]);
        let chunk = |(c, (((kind, rho), vel_half), remove)): (usize, RunColumns<'_, D::V>)| {
            let base = c * PER_POINT_TASK;
            let (pos, vel) = (&pos[base..base + kind.len()], &vel[base..base + kind.len()]);
            self.update_chunk(kind, rho, vel_half, remove, pos, vel, rho0)
        };
        let changes = if runs_inline(p.kind.len()) {
            chunk((
                0,
                (
                    ((&mut p.kind[..], &mut p.rho[..]), &mut p.vel_half[..]),
                    &mut remove[..],
                ),
            ))
        } else {
            p.kind
                .par_chunks_mut(PER_POINT_TASK)
                .zip(p.rho.par_chunks_mut(PER_POINT_TASK))
                .zip(p.vel_half.par_chunks_mut(PER_POINT_TASK))
                .zip(remove.par_chunks_mut(PER_POINT_TASK))
                .enumerate()
                .map(chunk)
                .reduce(Changes::default, Changes::add)
        };
        counters.fluid_to_ghost += changes.fluid_to_ghost;
        counters.ghost_to_fluid += changes.ghost_to_fluid;
        counters.removed += changes.removed;
        if changes.removed > 0 {
            p.retain_mask(remove);
        }
    }

    /// [`Self::update`] on one run of points: their kinds, densities, half-step velocities and
    /// removal marks, read with their positions and velocities.
    #[allow(clippy::too_many_arguments)]
    fn update_chunk(
        &self,
        kind: &mut [Kind],
        rho: &mut [f64],
        vel_half: &mut [D::V],
        remove: &mut [bool],
        pos: &[D::V],
        vel: &[D::V],
        rho0: f64,
    ) -> Changes {
        let mut changes = Changes::default();
        // A fluid point inside the domain's box (nearly all) has nothing to change, known from
        // comparisons without a branch per axis.
        let domain = self.widened(0.0);
        for i in 0..kind.len() {
            match kind[i] {
                // `outside` gives distance 0 here: neither change applies.
                Kind::Fluid if domain.contains::<D>(pos[i]) => {}
                Kind::Fluid => {
                    let (dist, open) = self.outside(pos[i]);
                    if dist > self.removal_distance && open {
                        // Already beyond the removal distance (0 = remove at once).
                        remove[i] = true;
                        changes.fluid_to_ghost += 1;
                        changes.removed += 1;
                    } else if dist > 0.0 && open {
                        kind[i] = Kind::OutflowGhost;
                        rho[i] = rho0;
                        // Frozen at u(t): the ghost's one velocity from now on.
                        vel_half[i] = vel[i];
                        changes.fluid_to_ghost += 1;
                    }
                }
                Kind::OutflowGhost => {
                    let (dist, _) = self.outside(pos[i]);
                    if dist == 0.0 {
                        kind[i] = Kind::Fluid;
                        vel_half[i] = vel[i];
                        changes.ghost_to_fluid += 1;
                    } else if dist > self.removal_distance {
                        remove[i] = true;
                        changes.removed += 1;
                    }
                }
                _ => {}
            }
        }
        changes
    }
}

/// An axis-aligned box, unbounded along the axes it does not limit ([`FreeBoundary::widened`]).
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Bounds {
    /// Whether `p` lies in the box, faces included (NaN: no): every axis compared and the
    /// results combined without a branch per axis.
    #[inline(always)]
    pub fn contains<D: Dim>(&self, p: D::V) -> bool {
        (0..D::N).fold(true, |inside, axis| {
            let x = p.comp(axis);
            inside & (x >= self.lo[axis]) & (x <= self.hi[axis])
        })
    }
}

/// A run of points' kinds, densities, half-step velocities and removal marks, as the zipped
/// chunks of [`FreeBoundary::update`] give them.
type RunColumns<'a, V> = (
    ((&'a mut [Kind], &'a mut [f64]), &'a mut [V]),
    &'a mut [bool],
);

/// What [`FreeBoundary::update`] changed in a run of points.
#[derive(Clone, Copy, Default)]
struct Changes {
    fluid_to_ghost: u64,
    ghost_to_fluid: u64,
    removed: u64,
}

impl Changes {
    fn add(self, o: Self) -> Self {
        Self {
            fluid_to_ghost: self.fluid_to_ghost + o.fluid_to_ghost,
            ghost_to_fluid: self.ghost_to_fluid + o.ghost_to_fluid,
            removed: self.removed + o.removed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use glam::DVec2;

    /// The update as one loop over every point: the reference the chunked update must match.
    fn reference(fb: &FreeBoundary<D2>, p: &mut Particles<D2>, rho0: f64) -> BoundaryCounters {
        let mut counters = BoundaryCounters::default();
        let mut remove = vec![false; p.len()];
        for i in 0..p.len() {
            let (dist, open) = fb.outside(p.pos[i]);
            match p.kind[i] {
                Kind::Fluid if dist > fb.removal_distance && open => {
                    remove[i] = true;
                    counters.fluid_to_ghost += 1;
                    counters.removed += 1;
                }
                Kind::Fluid if dist > 0.0 && open => {
                    p.kind[i] = Kind::OutflowGhost;
                    p.rho[i] = rho0;
                    p.vel_half[i] = p.vel[i];
                    counters.fluid_to_ghost += 1;
                }
                Kind::OutflowGhost if dist == 0.0 => {
                    p.kind[i] = Kind::Fluid;
                    p.vel_half[i] = p.vel[i];
                    counters.ghost_to_fluid += 1;
                }
                Kind::OutflowGhost if dist > fb.removal_distance => {
                    remove[i] = true;
                    counters.removed += 1;
                }
                _ => {}
            }
        }
        p.retain_mask(&remove);
        counters
    }

    /// Fluid points and ghosts inside, just outside and far outside an open face, and fluid
    /// beyond a closed one, over several chunks: the chunked, parallel update changes and
    /// removes exactly the points the single loop does, with the same counts.
    #[test]
    fn chunked_update_matches_one_loop() {
        let fb = FreeBoundary::<D2> {
            min: DVec2::ZERO,
            max: DVec2::ONE,
            open: [[false, false], [false, true], [false, false]],
            periodic: [false; 3],
            removal_distance: 0.02,
        };
        for n in [1000, 3 * PER_POINT_TASK + 17] {
            let mut p = Particles::<D2>::default();
            for k in 0..n {
                // y sweeps from inside through the open face at 1 to beyond the removal band.
                let y = 0.9 + 0.15 * (k % 97) as f64 / 96.0;
                let kind = if k % 3 == 0 {
                    Kind::OutflowGhost
                } else {
                    Kind::Fluid
                };
                let x = if k % 11 == 0 { 1.01 } else { 0.5 };
                let vel = DVec2::new(k as f64, 1.0);
                p.push(kind, DVec2::new(x, y), vel, 1000.5, 1.0, k as u32);
                p.vel_half[k] = DVec2::new(-1.0, k as f64);
            }
            let mut expected = p.clone();
            let want = reference(&fb, &mut expected, 1000.0);
            let (mut counters, mut remove) = (BoundaryCounters::default(), Vec::new());
            rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap()
                .install(|| fb.update(&mut p, 1000.0, &mut counters, &mut remove));
            assert_eq!(counters, want, "{n} points");
            assert!(want.removed > 0 && want.fluid_to_ghost > 0 && want.ghost_to_fluid > 0);
            assert_eq!(p.tag, expected.tag, "{n} points: the points kept");
            assert_eq!(p.kind, expected.kind);
            assert_eq!(p.rho, expected.rho);
            assert_eq!(p.vel_half, expected.vel_half);
        }
    }
}
