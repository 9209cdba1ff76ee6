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
use crate::fluid::Tait;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourLists, PairTerm, SumWindows};
use crate::particles::Kind;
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

/// The kinds whose density is extrapolated: walls and body points.
fn extrapolated(kind: Kind) -> bool {
    matches!(kind, Kind::Wall | Kind::Rigid)
}

/// The scratch of the extrapolation, kept from step to step.
#[derive(Debug, Default)]
pub struct AdamiWalls<V> {
    /// p_f of every point (read for fluid only).
    pressure: Vec<f64>,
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

impl<D: Dim> PairTerm<D::V> for WallTerm<'_, D> {
    type Sum = Extrapolation<D::V>;
    /// Kind, p and rho of the first point.
    type Point = (Kind, f64, f64);

    #[inline(always)]
    fn point(&self, i: usize) -> (Kind, f64, f64) {
        (self.kind[i], self.pressure[i], self.rho[i])
    }

    #[inline(always)]
    fn pair(
        &self,
        &(kind_i, p_i, rho_i): &(Kind, f64, f64),
        j: usize,
        r: D::V,
        _grad: D::V,
    ) -> (Self::Sum, Self::Sum) {
        let kind_j = self.kind[j];
        // fluid point f seen from wall point w, r_wf = r_w - r_f
        let from = |p_f: f64, rho_f: f64, r_wf: D::V| {
            let w = self.kernel.value(r_wf.length());
            Extrapolation {
                weight: w,
                pressure: p_f * w,
                moment: r_wf * (rho_f * w),
            }
        };
        let none = Extrapolation::default();
        if extrapolated(kind_i) && kind_j == Kind::Fluid {
            (from(self.pressure[j], self.rho[j], r), none)
        } else if extrapolated(kind_j) && kind_i == Kind::Fluid {
            (none, from(p_i, rho_i, -r))
        } else {
            (none, none)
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
        let n = rho.len();
        self.pressure.clear();
        self.pressure.extend(rho.iter().zip(kind).map(|(&r, &k)| {
            if k == Kind::Fluid {
                eos.pressure(r)
            } else {
                0.0
            }
        }));
        self.sums.resize(n, Extrapolation::default());
        let term = WallTerm {
            kind,
            rho,
            pressure: &self.pressure,
            kernel,
        };
        lists.pair_sums(&term, &mut self.windows, &mut self.sums, |_, s| s);
        for ((slot, s), &k) in rho.iter_mut().zip(&self.sums).zip(kind) {
            if extrapolated(k) {
                *slot = if s.weight > 0.0 {
                    let p = (s.pressure + body_force.dot(s.moment)) / s.weight;
                    eos.density(p.max(0.0))
                } else {
                    eos.rho0
                };
            }
        }
    }
}
