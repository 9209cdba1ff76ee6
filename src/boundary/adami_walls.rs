//! Wall and body points whose pressure is extrapolated from the fluid around them: Adami, Hu &
//! Adams (2012), "A generalized wall boundary condition for smoothed particle hydrodynamics",
//! J. Comput. Phys. 231, 7057-7075, eq. (27). NOT the paper's walls (held at rho0, zero
//! pressure); on where a scene sets `numerics.boundary_density = "adami"`.
//!
//! p_w = (sum_f p_f W_wf + (b - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf,   r_wf = r_w - r_f,
//!
//! over the fluid neighbours f of wall point w, then rho_w from p_w by (3.12) inverted, so that
//! (3.9) and (3.11) read it as any point's. a_w = 0: walls do not move, and a body point's own
//! acceleration is left out (small against b for the floating board). p_w is kept >= 0: a wall
//! pulls no fluid (as the dynamic walls' rho >= rho0), which keeps spray from sticking to it.
//! A point with no fluid in its support keeps rho0.

use crate::dim::{Dim, Vector};
use crate::fluid::pair_sums::{LanePairs, PairTerm, Sum, SumWindows};
use crate::fluid::Tait;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use crate::simd::{and_axes, dot, negated, scaled, vector_lane, Axes, Lanes};
use std::ops::AddAssign;

/// What a wall point sums over its fluid neighbours: sum W, sum p_f W, sum rho_f r_wf W.
#[derive(Clone, Copy, Debug, Default)]
struct Extrapolation<V> {
    weight: f64,
    pressure: f64,
    moment: V,
}

impl<V: Vector> AddAssign for Extrapolation<V> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.weight += o.weight;
        self.pressure += o.pressure;
        self.moment += o.moment;
    }
}

/// [`Extrapolation`] of a group of pairs, lane by lane.
#[derive(Clone, Copy)]
struct ExtrapolationLanes<L> {
    weight: L,
    pressure: L,
    moment: Axes<L>,
}

impl<V: Vector> Sum for Extrapolation<V> {
    type Lanes<L: Lanes> = ExtrapolationLanes<L>;

    #[inline(always)]
    fn masked<L: Lanes>(x: &ExtrapolationLanes<L>, used: L::Mask) -> ExtrapolationLanes<L> {
        ExtrapolationLanes {
            weight: x.weight.and(used),
            pressure: x.pressure.and(used),
            moment: and_axes(&x.moment, used),
        }
    }

    #[inline(always)]
    fn lane<L: Lanes>(x: &ExtrapolationLanes<L>, l: usize) -> Self {
        Extrapolation {
            weight: x.weight.lane(l),
            pressure: x.pressure.lane(l),
            moment: vector_lane::<V, L>(&x.moment, l),
        }
    }
}

/// The kinds whose density is extrapolated: walls and body points.
fn extrapolated(kind: Kind) -> bool {
    matches!(kind, Kind::Wall | Kind::Rigid)
}

/// The scratch of the extrapolation, kept from step to step.
#[derive(Debug, Default)]
pub struct AdamiWalls<V> {
    /// p_f of every point (read for fluid only).
    pressure: Vec<f64>,
    /// The wall and body points before each point (one entry more than the points): the
    /// extrapolated points' ranks, the slots of their sums.
    rank: Vec<u32>,
    /// The sums of the extrapolated points, by rank.
    sums: Vec<Extrapolation<V>>,
    windows: SumWindows<Extrapolation<V>>,
}

/// The pair term: a (wall or body, fluid) pair gives the wall point W, p_f W and rho_f r_wf W;
/// every other pair nothing.
struct WallTerm<'a, D: Dim> {
    kind: &'a [Kind],
    rho: &'a [f64],
    pressure: &'a [f64],
    kernel: &'a Kernel<D>,
}

impl<D: Dim> PairTerm<D> for WallTerm<'_, D> {
    type Sum = Extrapolation<D::V>;
    /// Kind, p and rho of the first point.
    type Point = (Kind, f64, f64);

    fn points(&self) -> usize {
        self.kind.len().min(self.rho.len()).min(self.pressure.len())
    }

    #[inline(always)]
    unsafe fn point(&self, i: usize) -> (Kind, f64, f64) {
        (
            *self.kind.get_unchecked(i),
            *self.pressure.get_unchecked(i),
            *self.rho.get_unchecked(i),
        )
    }

    /// A fluid point's group without a wall or body point, and any group of a point that is
    /// neither fluid nor extrapolated, give nothing: most of the half pairs in a scene of
    /// mostly fluid, whose positions the sum then never gathers.
    #[inline(always)]
    unsafe fn gives_nothing<L: Lanes>(
        &self,
        &(kind_i, _, _): &(Kind, f64, f64),
        j: &L::Index,
    ) -> bool {
        if extrapolated(kind_i) {
            return false;
        }
        kind_i != Kind::Fluid
            || !L::any(L::mask_of(j, |j| extrapolated(*self.kind.get_unchecked(j))))
    }

    #[inline(always)]
    unsafe fn pairs<L: Lanes>(
        &self,
        &(kind_i, p_i, rho_i): &(Kind, f64, f64),
        pairs: &LanePairs<L>,
    ) -> (ExtrapolationLanes<L>, ExtrapolationLanes<L>) {
        let zero = L::splat(0.0);
        let none = ExtrapolationLanes {
            weight: zero,
            pressure: zero,
            moment: [zero; 3],
        };
        let kind = self.kind;
        // Which pairs give a wall point: (wall, fluid) ones give the first point, (fluid,
        // wall) ones the second; a group without any gives nothing.
        let to_first = extrapolated(kind_i);
        let wall_pair = if to_first {
            L::mask_of(&pairs.j, |j| *kind.get_unchecked(j) == Kind::Fluid)
        } else if kind_i == Kind::Fluid {
            L::mask_of(&pairs.j, |j| extrapolated(*kind.get_unchecked(j)))
        } else {
            return (none, none);
        };
        if !L::any(wall_pair) {
            return (none, none);
        }
        // fluid point f seen from wall point w, r_wf = r_w - r_f: |r_wf| = |r_ji| bit for bit
        let w = dot::<D, L>(&pairs.r_ji, &pairs.r_ji)
            .sqrt()
            .map(|d| self.kernel.value(d));
        if to_first {
            let (p_f, rho_f) = (
                L::gather(self.pressure, &pairs.j),
                L::gather(self.rho, &pairs.j),
            );
            // r_wf = r_ij: r_ij (rho_f W) = -(r_ji (rho_f W)), an exact negation.
            let moment = negated::<D, L>(&scaled::<D, L>(&pairs.r_ji, rho_f * w));
            let from = ExtrapolationLanes {
                weight: w,
                pressure: p_f * w,
                moment,
            };
            (
                <Extrapolation<D::V> as Sum>::masked::<L>(&from, wall_pair),
                none,
            )
        } else {
            // r_wf = r_ji.
            let from = ExtrapolationLanes {
                weight: w,
                pressure: L::splat(p_i) * w,
                moment: scaled::<D, L>(&pairs.r_ji, L::splat(rho_i) * w),
            };
            (
                none,
                <Extrapolation<D::V> as Sum>::masked::<L>(&from, wall_pair),
            )
        }
    }
}

impl<V: Vector> AdamiWalls<V> {
    /// Sets the density of every wall and rigid point from its fluid neighbours.
    /// `body_force` is b of (3.11) at the step's time.
    pub fn extrapolate_densities<D: Dim<V = V>>(
        &mut self,
        lists: &NeighbourLists<D>,
        kernel: &Kernel<D>,
        eos: &Tait,
        kind: &[Kind],
        body_force: V,
        rho: &mut [f64],
    ) {
        self.pressure.clear();
        self.pressure.extend(rho.iter().zip(kind).map(|(&r, &k)| {
            if k == Kind::Fluid {
                eos.pressure(r)
            } else {
                0.0
            }
        }));
        self.rank.clear();
        self.rank.push(0);
        let mut ranked = 0u32;
        self.rank.extend(kind.iter().map(|&k| {
            ranked += u32::from(extrapolated(k));
            ranked
        }));
        self.sums.resize(ranked as usize, Extrapolation::default());
        let term = WallTerm {
            kind,
            rho,
            pressure: &self.pressure,
            kernel,
        };
        // Only the walls' and bodies' sums are read: the fluid's are not formed.
        lists.pair_sums_ranked(&term, &self.rank, &mut self.windows, &mut self.sums);
        // The extrapolated points in point order are the sums in rank order.
        let walls = rho.iter_mut().zip(kind).filter(|&(_, &k)| extrapolated(k));
        for ((slot, _), s) in walls.zip(&self.sums) {
            *slot = if s.weight > 0.0 {
                let p = (s.pressure + body_force.dot(s.moment)) / s.weight;
                eos.density(p.max(0.0))
            } else {
                eos.rho0
            };
        }
    }
}
