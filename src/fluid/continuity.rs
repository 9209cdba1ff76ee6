//! Density rate by the anti-symmetrised continuity equation (3.9).

use crate::dim::{Dim, Vector};
use crate::neighbours::{fill_with, LaneTerm, NeighbourLists, PairTerm, SumWindows};
use crate::particles::Kind;
use std::cell::RefCell;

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

impl<V: Vector> PairTerm<V> for Continuity<'_, V> {
    type Sum = f64;
    type Point = (V, f64);

    #[inline(always)]
    fn point(&self, i: usize) -> (V, f64) {
        (self.vel[i], self.volume[i])
    }

    #[inline(always)]
    fn pair(&self, &(ui, vi): &(V, f64), j: usize, _r: V, grad: V) -> (f64, f64) {
        let d = (ui - self.vel[j]).dot(grad);
        (self.volume[j] * d, vi * d)
    }
}

/// [`Continuity::pair`] for four pairs: lane by lane the same operations.
#[cfg(target_arch = "x86_64")]
impl<D: Dim> LaneTerm<D> for Continuity<'_, D::V> {
    type LanePoint = (D::V, f64);

    #[inline(always)]
    unsafe fn lane_point(&self, i: usize) -> (D::V, f64) {
        (*self.vel.get_unchecked(i), *self.volume.get_unchecked(i))
    }

    #[inline(always)]
    unsafe fn four_pairs(
        &self,
        &(ui, vi): &(D::V, f64),
        pairs: &crate::neighbours::FourPairs,
    ) -> (crate::neighbours::LaneSums, crate::neighbours::LaneSums) {
        use crate::neighbours::{dot, gather, negated_difference};
        use std::arch::x86_64::*;
        // (u_j - u_i) . grad psi_ji = (u_i - u_j) . grad psi_ij: each product's two factors
        // negated.
        let du_ji = negated_difference::<D>(ui, self.vel, &pairs.j);
        let d = dot::<D>(&du_ji, &pairs.grad_ji);
        let to_i = _mm256_mul_pd(gather(self.volume, &pairs.j), d);
        let to_j = _mm256_mul_pd(_mm256_set1_pd(vi), d);
        let zero = _mm256_setzero_pd();
        ([to_i, zero, zero], [to_j, zero, zero])
    }

    fn points(&self) -> usize {
        self.vel.len().min(self.volume.len())
    }

    #[inline(always)]
    unsafe fn add_lanes(
        own: &mut f64,
        window: &mut [f64],
        lo: usize,
        j: &[u32; 4],
        to_i: &crate::neighbours::LaneSums,
        to_j: &crate::neighbours::LaneSums,
    ) {
        crate::neighbours::add_scalar_lanes(own, window, lo, j, to_i, to_j);
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl<D: Dim> LaneTerm<D> for Continuity<'_, D::V> {}

/// d rho_i / dt = rho_i sum_j (m_j / rho_j) (u_i - u_j) . grad psi_h(r_i - r_j)   (3.9)
/// for fluid points, and with `dynamic_boundaries` for walls and body points too (their sums
/// run over fluid neighbours); zero for every other kind (density held at rho0).
///
/// With `single` (`numerics.precision = "f32"`) each pair's term is taken in single precision
/// ([`ContinuityColumns32`], x86-64 with AVX2 only; elsewhere it is ignored, and the scene
/// check refuses f32 first).
#[allow(clippy::too_many_arguments)]
pub fn density_rates<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    vel: &[D::V],
    rho: &[f64],
    mass: &[f64],
    dynamic_boundaries: bool,
    single: Option<&mut ContinuityColumns32>,
    windows: &mut SumWindows<f64>,
    out: &mut [f64],
) {
    let finish = |i: usize, sum: f64| {
        if kind[i].has_density_rate(dynamic_boundaries) {
            rho[i] * sum
        } else {
            0.0
        }
    };
    #[cfg(target_arch = "x86_64")]
    if let Some(cols) = single {
        use crate::neighbours::round_into;
        round_into(&mut cols.volume, (0..mass.len()).map(|i| mass[i] / rho[i]));
        let term = Continuity32 { cols, vel };
        return lists.pair_sums_f32(&term, windows, out, finish);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = single;
    // m_j / rho_j once per point rather than once per pair.
    // The buffer is taken out of the thread-local for the loop: a job this thread steals
    // meanwhile (another simulation's step) then finds none and makes its own.
    let mut volume = VOLUMES.with(|v| std::mem::take(&mut *v.borrow_mut()));
    fill_with(&mut volume, mass.len(), |i| mass[i] / rho[i]);
    let term = Continuity {
        vel,
        volume: &volume,
    };
    lists.pair_sums_lanes(&term, windows, out, finish);
    VOLUMES.with(|v| *v.borrow_mut() = volume);
}

/// f32 copies of what [`Continuity32`] reads (`numerics.precision = "f32"`).
#[derive(Debug, Default)]
pub struct ContinuityColumns32 {
    volume: Vec<f32>,
}

/// [`Continuity::pair`] in single precision, eight pairs at a time.
#[cfg(target_arch = "x86_64")]
struct Continuity32<'a, V> {
    cols: &'a ContinuityColumns32,
    /// The velocities in f64: u_i - u_j is taken in f64, then rounded.
    vel: &'a [V],
}

#[cfg(target_arch = "x86_64")]
impl<D: Dim> crate::neighbours::LaneTerm32<D> for Continuity32<'_, D::V> {
    type Sum = f64;
    type Point = (D::V, f32);

    #[inline(always)]
    fn point(&self, i: usize) -> Self::Point {
        (self.vel[i], self.cols.volume[i])
    }

    #[inline(always)]
    unsafe fn eight_pairs(
        &self,
        &(ui, vi): &Self::Point,
        pairs: &crate::neighbours::EightPairs,
    ) -> (crate::neighbours::LaneSums32, crate::neighbours::LaneSums32) {
        use crate::neighbours::{difference_rounded, dot32, gather32};
        use std::arch::x86_64::*;
        let du = difference_rounded::<D>(ui, self.vel, &pairs.j, None);
        let d = dot32::<D>(&du, &pairs.grad);
        let to_i = _mm256_mul_ps(gather32(&self.cols.volume, &pairs.j), d);
        let to_j = _mm256_mul_ps(_mm256_set1_ps(vi), d);
        let zero = _mm256_setzero_ps();
        ([to_i, zero, zero], [to_j, zero, zero])
    }

    fn points(&self) -> usize {
        self.cols.volume.len().min(self.vel.len())
    }

    #[inline(always)]
    fn lane_sum(c: &[[f32; 8]; 3], l: usize) -> f64 {
        f64::from(c[0][l])
    }
}
