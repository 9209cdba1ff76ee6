//! The paper's free boundary: a fluid point leaving the domain through an open face becomes a
//! ghost whose velocity no longer changes (density rho0); it becomes fluid again if it re-enters
//! and is removed once it is farther than h outside.

use super::BoundaryCounters;
use crate::dim::{Dim, Vector};
use crate::particles::{Kind, Particles};

#[derive(Clone, Debug)]
pub struct FreeBoundary<D: Dim> {
    pub min: D::V,
    pub max: D::V,
    /// open[axis][0] for the min face, open[axis][1] for the max face.
    pub open: [[bool; 2]; 3],
    pub periodic: [bool; 3],
    /// Kernel parameter h: a point more than h beyond a closed face is a leak.
    pub h: f64,
    /// A ghost farther than this outside is removed (the paper: h).
    pub removal_distance: f64,
}

impl<D: Dim> FreeBoundary<D> {
    pub fn has_open_face(&self) -> bool {
        self.open.iter().any(|f| f[0] || f[1])
    }

    /// Whether `p` lies within `margin` of the domain on every non-periodic axis (NaN: no).
    #[inline(always)]
    pub fn within(&self, p: D::V, margin: f64) -> bool {
        (0..D::N).all(|axis| {
            let x = p.comp(axis);
            self.periodic[axis]
                || (x >= self.min.comp(axis) - margin && x <= self.max.comp(axis) + margin)
        })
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

    pub fn update(
        &self,
        p: &mut Particles<D>,
        rho0: f64,
        counters: &mut BoundaryCounters,
        remove: &mut Vec<bool>,
    ) {
        remove.clear();
        remove.resize(p.len(), false);
        let mut any_removed = false;
        for i in 0..p.len() {
            match p.kind[i] {
                Kind::Fluid => {
                    let (dist, open) = self.outside(p.pos[i]);
                    if dist > self.removal_distance && open {
                        // Already beyond the removal distance (0 = remove at once).
                        remove[i] = true;
                        any_removed = true;
                        counters.fluid_to_ghost += 1;
                        counters.removed += 1;
                    } else if dist > 0.0 && open {
                        p.kind[i] = Kind::OutflowGhost;
                        p.rho[i] = rho0;
                        // Frozen at u(t): the ghost's one velocity from now on.
                        p.vel_half[i] = p.vel[i];
                        counters.fluid_to_ghost += 1;
                    }
                }
                Kind::OutflowGhost => {
                    let (dist, _) = self.outside(p.pos[i]);
                    if dist == 0.0 {
                        p.kind[i] = Kind::Fluid;
                        p.vel_half[i] = p.vel[i];
                        counters.ghost_to_fluid += 1;
                    } else if dist > self.removal_distance {
                        remove[i] = true;
                        any_removed = true;
                        counters.removed += 1;
                    }
                }
                _ => {}
            }
        }
        if any_removed {
            p.retain_mask(remove);
        }
    }
}
