//! Density rate by the anti-symmetrised continuity equation (3.9).

use crate::dim::Dim;
use crate::exec::fill_with;
use crate::fluid::pair_sums::{LanePairs, PairTerm, Sum, SumLanes, SumWindows};
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use crate::simd::{dot, minus, Lanes};
use std::cell::RefCell;
use std::ops::AddAssign;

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
    with_continuity(vel, rho, mass, |term| {
        lists.pair_sums(term, windows, out, |i, sum| {
            finished_rate(kind[i], dynamic_boundaries, rho[i], sum)
        });
    });
}

/// (3.9)'s rate of a point of kind `kind` and density `rho` from its sum.
#[inline(always)]
fn finished_rate(kind: Kind, dynamic_boundaries: bool, rho: f64, sum: f64) -> f64 {
    if kind.has_density_rate(dynamic_boundaries) {
        rho * sum
    } else {
        0.0
    }
}

/// Runs `f` with (3.9)'s term over `vel`, its m_j / rho_j computed once per point rather than
/// once per pair. The buffer is taken out of the thread-local for the loop: a job this thread
/// steals meanwhile (another simulation's step) then finds none and makes its own.
fn with_continuity<V>(vel: &[V], rho: &[f64], mass: &[f64], f: impl FnOnce(&Continuity<'_, V>)) {
    let mut volume = VOLUMES.with(|v| std::mem::take(&mut *v.borrow_mut()));
    fill_with(&mut volume, mass.len(), |i| mass[i] / rho[i]);
    f(&Continuity {
        vel,
        volume: &volume,
    });
    VOLUMES.with(|v| *v.borrow_mut() = volume);
}

/// The sums of (3.9) and of a second density-rate term taken in the same pass over the pairs.
#[derive(Clone, Copy, Debug, Default)]
pub struct DensitySums {
    continuity: f64,
    extra: f64,
}

impl AddAssign for DensitySums {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.continuity += o.continuity;
        self.extra += o.extra;
    }
}

/// [`DensitySums`] of a group of pairs, lane by lane.
#[derive(Clone, Copy)]
pub struct DensitySumsLanes<L> {
    continuity: L,
    extra: L,
}

impl Sum for DensitySums {
    type Lanes<L: Lanes> = DensitySumsLanes<L>;

    #[inline(always)]
    fn masked<L: Lanes>(x: &DensitySumsLanes<L>, used: L::Mask) -> DensitySumsLanes<L> {
        DensitySumsLanes {
            continuity: x.continuity.and(used),
            extra: x.extra.and(used),
        }
    }

    #[inline(always)]
    fn lane<L: Lanes>(x: &DensitySumsLanes<L>, l: usize) -> Self {
        DensitySums {
            continuity: x.continuity.lane(l),
            extra: x.extra.lane(l),
        }
    }
    // add_lanes: the default, lane by lane, each sum's additions in the order of its own pass
    // ([`Lanes::add_scalar`]'s), so each is bitwise the sum of a pass of its own.
}

/// (3.9)'s term and `extra`'s of the same pairs.
struct WithExtra<'a, D: Dim, X> {
    continuity: &'a Continuity<'a, D::V>,
    extra: &'a X,
}

impl<D: Dim, X: PairTerm<D, Sum = f64>> PairTerm<D> for WithExtra<'_, D, X> {
    type Sum = DensitySums;
    type Point = ((D::V, f64), X::Point);

    fn points(&self) -> usize {
        PairTerm::<D>::points(self.continuity).min(self.extra.points())
    }

    #[inline(always)]
    unsafe fn point(&self, i: usize) -> Self::Point {
        (
            PairTerm::<D>::point(self.continuity, i),
            self.extra.point(i),
        )
    }

    #[inline(always)]
    unsafe fn pairs<L: Lanes>(
        &self,
        (c, x): &Self::Point,
        pairs: &LanePairs<L>,
    ) -> (SumLanes<Self, D, L>, SumLanes<Self, D, L>) {
        let (ci, cj) = PairTerm::<D>::pairs::<L>(self.continuity, c, pairs);
        let (xi, xj) = self.extra.pairs::<L>(x, pairs);
        (
            DensitySumsLanes {
                continuity: ci,
                extra: xi,
            },
            DensitySumsLanes {
                continuity: cj,
                extra: xj,
            },
        )
    }
}

/// [`density_rates`] with a second density-rate term (delta-SPH's diffusion) summed in the same
/// pass over the pairs: `out[i]` = (3.9)'s rate, plus `extra_rate(i, its sum)` where that is
/// `Some`. The pairs' positions and factors are read once for both; each sum is bitwise the one
/// of a pass of its own, so the rates are those of the two passes one after the other.
#[allow(clippy::too_many_arguments)]
pub fn density_rates_with<D: Dim, X: PairTerm<D, Sum = f64>>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    vel: &[D::V],
    rho: &[f64],
    mass: &[f64],
    dynamic_boundaries: bool,
    extra: &X,
    extra_rate: impl Fn(usize, f64) -> Option<f64>,
    windows: &mut SumWindows<DensitySums>,
    sums: &mut Vec<DensitySums>,
    out: &mut [f64],
) {
    sums.resize(out.len(), DensitySums::default());
    with_continuity(vel, rho, mass, |continuity| {
        let term = WithExtra { continuity, extra };
        lists.pair_sums(&term, windows, sums, |_, s| s);
    });
    for (i, (slot, s)) in out.iter_mut().zip(sums.iter()).enumerate() {
        // As `density_rates` finishes, then the extra added: the two passes' operations.
        *slot = finished_rate(kind[i], dynamic_boundaries, rho[i], s.continuity);
        if let Some(add) = extra_rate(i, s.extra) {
            *slot += add;
        }
    }
}
