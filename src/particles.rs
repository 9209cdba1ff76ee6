//! Structure-of-arrays storage for every SPH point, whatever its kind.

use crate::dim::Dim;
use serde::{Deserialize, Serialize};

/// What a point is and how it is moved (the paper's Section 4 boundary kinds).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// Integrated by the leapfrog (3.13)-(3.16); density by (3.9).
    Fluid = 0,
    /// Fixed boundary point: never moves, density held at rho0 (zero pressure).
    Wall = 1,
    /// Dirichlet inflow ghost: velocity fixed to the inflow velocity, density rho0.
    InflowGhost = 2,
    /// Free-boundary ghost: a fluid point that left the domain; velocity frozen, density rho0.
    OutflowGhost = 3,
    /// Rigid-body point: moved by its body (3.25)-(3.26), density rho0; sees fluid only (3.22).
    Rigid = 4,
}

impl Kind {
    pub const ALL: [Kind; 5] = [
        Kind::Fluid,
        Kind::Wall,
        Kind::InflowGhost,
        Kind::OutflowGhost,
        Kind::Rigid,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Fluid => "fluid",
            Kind::Wall => "wall",
            Kind::InflowGhost => "inflow_ghost",
            Kind::OutflowGhost => "outflow_ghost",
            Kind::Rigid => "rigid",
        }
    }

    /// Points whose interactions are summed: fluid (everything), rigid (fluid only) and, with
    /// dynamic boundaries, walls (fluid only, for their density).
    #[inline(always)]
    pub fn needs_neighbours(self, dynamic_walls: bool) -> bool {
        match self {
            Kind::Fluid | Kind::Rigid => true,
            Kind::Wall => dynamic_walls,
            _ => false,
        }
    }

    /// Whether a point of kind `self` sums the interaction with a neighbour of kind `other`.
    /// Fluid sees every kind; rigid points (and dynamic walls) see only fluid, as (3.22) sums
    /// over fluid only.
    #[inline(always)]
    pub fn sees(self, other: Kind) -> bool {
        match self {
            Kind::Fluid => true,
            Kind::Rigid | Kind::Wall => other == Kind::Fluid,
            _ => false,
        }
    }

    /// Whether the density of this kind evolves by (3.9).
    #[inline(always)]
    pub fn has_density_rate(self, dynamic_boundaries: bool) -> bool {
        match self {
            Kind::Fluid => true,
            Kind::Wall | Kind::Rigid => dynamic_boundaries,
            _ => false,
        }
    }
}

/// One array per attribute. Index `i` is the same point in every array.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Particles<D: Dim> {
    pub pos: Vec<D::V>,
    /// u(t), the full-step velocity (3.15); for ghosts, their fixed velocity.
    pub vel: Vec<D::V>,
    /// u(t - tau/2), the leapfrog half-step velocity (3.13).
    pub vel_half: Vec<D::V>,
    pub rho: Vec<f64>,
    pub mass: Vec<f64>,
    pub kind: Vec<Kind>,
    /// Kind-specific index: the body point for rigid points, the inflow for inflow ghosts.
    pub tag: Vec<u32>,
}

impl<D: Dim> Particles<D> {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub fn push(&mut self, kind: Kind, pos: D::V, vel: D::V, rho: f64, mass: f64, tag: u32) {
        self.pos.push(pos);
        self.vel.push(vel);
        self.vel_half.push(vel);
        self.rho.push(rho);
        self.mass.push(mass);
        self.kind.push(kind);
        self.tag.push(tag);
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Reorders every array so that new index `k` holds old point `order[k]`.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch<D>) {
        // A gather: each slot reads one source, so the parallel copy is deterministic. The
        // sources are checked once here rather than at every read.
        let n = self.len();
        assert!(order.len() == n && order.iter().all(|&o| (o as usize) < n));
        fn apply<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
            let src = &v[..];
            assert_eq!(src.len(), order.len());
            // SAFETY: every entry of `order` is below `n`, the length of `src` and of `order`.
            let read = |k: usize| unsafe { *src.get_unchecked(*order.get_unchecked(k) as usize) };
            crate::exec::fill_with(tmp, order.len(), read);
            std::mem::swap(v, tmp);
        }
        apply(&mut self.pos, order, &mut scratch.vecs);
        apply(&mut self.vel, order, &mut scratch.vecs);
        apply(&mut self.vel_half, order, &mut scratch.vecs);
        apply(&mut self.rho, order, &mut scratch.scalars);
        apply(&mut self.mass, order, &mut scratch.scalars);
        apply(&mut self.kind, order, &mut scratch.kinds);
        apply(&mut self.tag, order, &mut scratch.tags);
    }

    /// Drops every point for which `remove[i]` is true, keeping the order of the rest.
    pub fn retain_mask(&mut self, remove: &[bool]) {
        // Points before the first removed one stay where they are. From there every point is
        // written and the end advances only past a kept one: no branch on `remove`.
        let Some(first) = remove.iter().position(|&r| r) else {
            return;
        };
        fn keep<T: Copy>(v: &mut Vec<T>, remove: &[bool], first: usize) {
            let mut k = first;
            for i in first..v.len() {
                v[k] = v[i];
                k += usize::from(!remove[i]);
            }
            v.truncate(k);
        }
        keep(&mut self.pos, remove, first);
        keep(&mut self.vel, remove, first);
        keep(&mut self.vel_half, remove, first);
        keep(&mut self.rho, remove, first);
        keep(&mut self.mass, remove, first);
        keep(&mut self.kind, remove, first);
        keep(&mut self.tag, remove, first);
    }
}

/// Reused buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct PermuteScratch<D: Dim> {
    vecs: Vec<D::V>,
    scalars: Vec<f64>,
    kinds: Vec<Kind>,
    tags: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use glam::DVec2;

    #[test]
    fn retain_mask_keeps_the_unremoved_points_of_every_array_in_order() {
        let n = 40;
        let mut p = Particles::<D2>::default();
        for i in 0..n {
            let kind = Kind::ALL[i % Kind::ALL.len()];
            let x = i as f64;
            p.push(
                kind,
                DVec2::splat(x),
                DVec2::splat(-x),
                1000.0 + x,
                0.1 * x,
                i as u32,
            );
        }
        // No point removed, the first, the last, a run in the middle, every other one, all.
        let masks: [&dyn Fn(usize) -> bool; 6] = [
            &|_| false,
            &|i| i == 0,
            &|i| i == n - 1,
            &|i| (10..17).contains(&i),
            &|i| i % 2 == 1,
            &|_| true,
        ];
        for mask in masks {
            let remove: Vec<bool> = (0..n).map(mask).collect();
            let kept: Vec<u32> = (0..n as u32).filter(|&i| !remove[i as usize]).collect();
            let mut q = p.clone();
            q.retain_mask(&remove);
            assert_eq!(q.tag, kept);
            for (k, &i) in kept.iter().enumerate() {
                let x = i as f64;
                assert_eq!(q.pos[k], DVec2::splat(x));
                assert_eq!(
                    (q.vel[k], q.vel_half[k]),
                    (DVec2::splat(-x), DVec2::splat(-x))
                );
                assert_eq!((q.rho[k], q.mass[k]), (1000.0 + x, 0.1 * x));
                assert_eq!(q.kind[k], Kind::ALL[i as usize % Kind::ALL.len()]);
            }
            assert_eq!(q.len(), kept.len());
        }
    }
}
