//! Acceleration by the anti-symmetrised momentum equation (3.11), with the optional artificial
//! viscosity (not the paper's) summed in the same pass over the pairs.

use crate::dim::{Dim, Vector};
use crate::fluid::artificial_viscosity::{ViscousState, ViscousTerm};
use crate::neighbours::{LaneTerm, NeighbourLists, PairTerm, SumWindows};
use crate::particles::Kind;

/// The pair term of (3.11): with s_ij = p_i / rho_i^2 + p_j / rho_j^2 (the same from both
/// sides) and grad psi_ji = -grad psi_ij, i receives m_j s_ij grad psi_ij and j receives
/// -m_i s_ij grad psi_ij. The viscous Pi_ij is symmetric too; it is added for fluid receivers
/// only. The sums are of what is subtracted from b.
struct Momentum<'a, V: Vector, const VISCOUS: bool> {
    kind: &'a [Kind],
    mass: &'a [f64],
    p_over_rho2: &'a [f64],
    /// The viscosity's arrays and constants (empty, and unread, unless `VISCOUS`).
    viscosity: ViscousTerm<'a, V>,
}

impl<V: Vector, const VISCOUS: bool> PairTerm<V> for Momentum<'_, V, VISCOUS> {
    type Sum = V;
    /// i, p_i / rho_i^2, m_i, whether i is fluid.
    type Point = (usize, f64, f64, bool);

    #[inline(always)]
    fn point(&self, i: usize) -> Self::Point {
        (
            i,
            self.p_over_rho2[i],
            self.mass[i],
            self.kind[i] == Kind::Fluid,
        )
    }

    #[inline(always)]
    fn pair(&self, &(i, pi, mi, fluid_i): &Self::Point, j: usize, r: V, grad: V) -> (V, V) {
        let s = pi + self.p_over_rho2[j];
        let mj = self.mass[j];
        if VISCOUS {
            let viscous = self.viscosity.pair_pi(i, j, r);
            let fluid_j = self.kind[j] == Kind::Fluid;
            let si = if fluid_i { s + viscous } else { s };
            let sj = if fluid_j { s + viscous } else { s };
            (grad * (mj * si), -(grad * (mi * sj)))
        } else {
            (grad * (mj * s), -(grad * (mi * s)))
        }
    }
}

/// All ones where point `j` is fluid, else zero: a lane mask.
///
/// # Safety
/// `j` indexes `kind`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn fluid_mask(kind: &[Kind], j: u32) -> i64 {
    -i64::from(*kind.get_unchecked(j as usize) == Kind::Fluid)
}

/// [`Momentum::pair`] for four pairs: lane by lane the same operations.
#[cfg(target_arch = "x86_64")]
impl<D: Dim, const VISCOUS: bool> LaneTerm<D> for Momentum<'_, D::V, VISCOUS> {
    /// p_i / rho_i^2, m_i, whether i is fluid, and for the viscosity u_i and rho_i: read once
    /// per first point rather than once per group of four.
    type LanePoint = (f64, f64, bool, D::V, f64);

    #[inline(always)]
    unsafe fn lane_point(&self, i: usize) -> Self::LanePoint {
        let (vel, rho) = if VISCOUS {
            self.viscosity.point_unchecked(i)
        } else {
            (D::V::ZERO, 0.0)
        };
        (
            *self.p_over_rho2.get_unchecked(i),
            *self.mass.get_unchecked(i),
            *self.kind.get_unchecked(i) == Kind::Fluid,
            vel,
            rho,
        )
    }

    #[inline(always)]
    unsafe fn four_pairs(
        &self,
        &(pi, mi, fluid_i, vel_i, rho_i): &Self::LanePoint,
        pairs: &crate::neighbours::FourPairs,
    ) -> (crate::neighbours::LaneSums, crate::neighbours::LaneSums) {
        use crate::neighbours::{gather, select};
        use std::arch::x86_64::*;
        let s = _mm256_add_pd(_mm256_set1_pd(pi), gather(self.p_over_rho2, &pairs.j));
        let mj = gather(self.mass, &pairs.j);
        let (si, sj) = if VISCOUS {
            let viscous = self.viscosity.four_pi::<D>(vel_i, rho_i, pairs);
            let with = _mm256_add_pd(s, viscous);
            let (kind, j) = (self.kind, &pairs.j);
            let fluid_j = [
                fluid_mask(kind, j[0]),
                fluid_mask(kind, j[1]),
                fluid_mask(kind, j[2]),
                fluid_mask(kind, j[3]),
            ];
            let fluid_j = _mm256_castsi256_pd(_mm256_loadu_si256(fluid_j.as_ptr().cast()));
            (if fluid_i { with } else { s }, select(fluid_j, with, s))
        } else {
            (s, s)
        };
        let (ki, kj) = (_mm256_mul_pd(mj, si), _mm256_mul_pd(_mm256_set1_pd(mi), sj));
        let sign = _mm256_set1_pd(-0.0);
        let (mut to_i, mut to_j) = ([_mm256_setzero_pd(); 3], [_mm256_setzero_pd(); 3]);
        for axis in 0..D::N {
            // grad psi_ij k_i = -(grad psi_ji k_i): the sign bit flipped, an exact negation.
            to_i[axis] = _mm256_xor_pd(_mm256_mul_pd(pairs.grad_ji[axis], ki), sign);
            // -(grad psi_ij k_j) = grad psi_ji k_j.
            to_j[axis] = _mm256_mul_pd(pairs.grad_ji[axis], kj);
        }
        (to_i, to_j)
    }

    fn points(&self) -> usize {
        let own = self
            .kind
            .len()
            .min(self.mass.len())
            .min(self.p_over_rho2.len());
        if VISCOUS {
            own.min(self.viscosity.points())
        } else {
            own
        }
    }

    #[inline(always)]
    unsafe fn add_lanes(
        own: &mut D::V,
        window: &mut [D::V],
        lo: usize,
        j: &[u32; 4],
        to_i: &crate::neighbours::LaneSums,
        to_j: &crate::neighbours::LaneSums,
    ) {
        crate::neighbours::add_vector_lanes::<D>(own, window, lo, j, to_i, to_j);
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl<D: Dim, const VISCOUS: bool> LaneTerm<D> for Momentum<'_, D::V, VISCOUS> {}

/// du_i/dt = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad psi_h(r_i - r_j) + b   (3.11)
///
/// `p_over_rho2[j]` is p_j / rho_j^2. For fluid points `body_force` is added, and with
/// `viscosity` the viscous term is subtracted with the pressure term of each pair. For rigid
/// points the pairs are with fluid only and p_i = 0, so the result is the pressure part of
/// (3.22) divided by m_i c_V; the body adds gravity itself. Other kinds get zero.
///
/// With `single` (`numerics.precision = "f32"`) each pair's term is taken in single precision
/// ([`MomentumColumns32`], x86-64 with AVX2 only; elsewhere it is ignored, and the scene check
/// refuses f32 first).
#[allow(clippy::too_many_arguments)]
pub fn accelerations<D: Dim>(
    lists: &NeighbourLists<D>,
    kind: &[Kind],
    mass: &[f64],
    p_over_rho2: &[f64],
    body_force: D::V,
    viscosity: Option<&ViscousState<'_, D::V>>,
    single: Option<&mut MomentumColumns32>,
    windows: &mut SumWindows<D::V>,
    out: &mut [D::V],
) {
    let finish = |i: usize, sum: D::V| match kind[i] {
        Kind::Fluid => body_force - sum,
        Kind::Rigid => -sum,
        _ => D::V::ZERO,
    };
    #[cfg(target_arch = "x86_64")]
    if let Some(cols) = single {
        return accelerations_f32(
            lists,
            cols,
            kind,
            mass,
            p_over_rho2,
            viscosity,
            windows,
            out,
            finish,
        );
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = single;
    if let Some(visc) = viscosity {
        let term = Momentum::<D::V, true> {
            kind,
            mass,
            p_over_rho2,
            viscosity: visc.term(),
        };
        lists.pair_sums_lanes(&term, windows, out, finish);
    } else {
        let term = Momentum::<D::V, false> {
            kind,
            mass,
            p_over_rho2,
            viscosity: ViscousTerm::default(),
        };
        lists.pair_sums_lanes(&term, windows, out, finish);
    }
}

/// f32 copies of what [`Momentum32`] reads (`numerics.precision = "f32"`), kept from step to
/// step.
#[derive(Debug, Default)]
pub struct MomentumColumns32 {
    mass: Vec<f32>,
    p_over_rho2: Vec<f32>,
    /// Viscous only: all bits set for a fluid point, zero otherwise (a lane mask once
    /// gathered), and rho.
    fluid: Vec<f32>,
    rho: Vec<f32>,
}

/// [`Momentum::pair`] in single precision, eight pairs at a time.
#[cfg(target_arch = "x86_64")]
struct Momentum32<'a, V, const VISCOUS: bool> {
    cols: &'a MomentumColumns32,
    /// u(t) in f64: the viscosity's u_i - u_j is taken in f64, then rounded.
    vel: &'a [V],
    /// alpha c h and 0.01 h^2 of the viscosity.
    alpha_c_h: f32,
    eps: f32,
}

#[cfg(target_arch = "x86_64")]
impl<D: Dim, const VISCOUS: bool> crate::neighbours::LaneTerm32<D>
    for Momentum32<'_, D::V, VISCOUS>
{
    type Sum = D::V;
    /// p_i / rho_i^2, m_i, whether i is fluid, u_i, rho_i.
    type Point = (f32, f32, bool, D::V, f32);

    #[inline(always)]
    fn point(&self, i: usize) -> Self::Point {
        let c = self.cols;
        let (fluid, vel, rho) = if VISCOUS {
            (c.fluid[i].to_bits() != 0, self.vel[i], c.rho[i])
        } else {
            (false, D::V::ZERO, 0.0)
        };
        (c.p_over_rho2[i], c.mass[i], fluid, vel, rho)
    }

    #[inline(always)]
    unsafe fn eight_pairs(
        &self,
        &(pi, mi, fluid_i, vel_i, rho_i): &Self::Point,
        pairs: &crate::neighbours::EightPairs,
    ) -> (crate::neighbours::LaneSums32, crate::neighbours::LaneSums32) {
        use crate::neighbours::{difference_rounded, dot32, gather32};
        use std::arch::x86_64::*;
        let c = self.cols;
        let s = _mm256_add_ps(_mm256_set1_ps(pi), gather32(&c.p_over_rho2, &pairs.j));
        let mj = gather32(&c.mass, &pairs.j);
        let (si, sj) = if VISCOUS {
            // Pi_ij of artificial_viscosity.rs, masked to the approaching pairs
            let du = difference_rounded::<D>(vel_i, self.vel, &pairs.j, None);
            let ur = dot32::<D>(&du, &pairs.r);
            let r2 = dot32::<D>(&pairs.r, &pairs.r);
            let rho_sum = _mm256_add_ps(_mm256_set1_ps(rho_i), gather32(&c.rho, &pairs.j));
            let denominator = _mm256_mul_ps(
                _mm256_mul_ps(
                    _mm256_add_ps(r2, _mm256_set1_ps(self.eps)),
                    _mm256_set1_ps(0.5),
                ),
                rho_sum,
            );
            let viscous = _mm256_div_ps(
                _mm256_mul_ps(_mm256_set1_ps(-self.alpha_c_h), ur),
                denominator,
            );
            let approaching = _mm256_cmp_ps::<_CMP_LT_OQ>(ur, _mm256_setzero_ps());
            let with = _mm256_add_ps(s, _mm256_and_ps(viscous, approaching));
            let fluid_j = gather32(&c.fluid, &pairs.j);
            (
                if fluid_i { with } else { s },
                _mm256_blendv_ps(s, with, fluid_j),
            )
        } else {
            (s, s)
        };
        let (ki, kj) = (_mm256_mul_ps(mj, si), _mm256_mul_ps(_mm256_set1_ps(mi), sj));
        let sign = _mm256_set1_ps(-0.0);
        let (mut to_i, mut to_j) = ([_mm256_setzero_ps(); 3], [_mm256_setzero_ps(); 3]);
        for axis in 0..D::N {
            to_i[axis] = _mm256_mul_ps(pairs.grad[axis], ki);
            to_j[axis] = _mm256_xor_ps(_mm256_mul_ps(pairs.grad[axis], kj), sign);
        }
        (to_i, to_j)
    }

    fn points(&self) -> usize {
        let c = self.cols;
        let own = c.mass.len().min(c.p_over_rho2.len());
        if VISCOUS {
            own.min(c.fluid.len()).min(c.rho.len()).min(self.vel.len())
        } else {
            own
        }
    }

    #[inline(always)]
    fn lane_sum(c: &[[f32; 8]; 3], l: usize) -> D::V {
        let mut v = D::V::ZERO;
        for axis in 0..D::N {
            v.set_comp(axis, f64::from(c[axis][l]));
        }
        v
    }
}

/// [`accelerations`] with each pair's term in single precision.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn accelerations_f32<D: Dim>(
    lists: &NeighbourLists<D>,
    cols: &mut MomentumColumns32,
    kind: &[Kind],
    mass: &[f64],
    p_over_rho2: &[f64],
    viscosity: Option<&ViscousState<'_, D::V>>,
    windows: &mut SumWindows<D::V>,
    out: &mut [D::V],
    finish: impl Fn(usize, D::V) -> D::V + Sync + Send,
) {
    use crate::neighbours::round_into;
    round_into(&mut cols.mass, mass.iter().copied());
    round_into(&mut cols.p_over_rho2, p_over_rho2.iter().copied());
    if let Some(visc) = viscosity {
        let (vel, rho, alpha_c_h, eps) = visc.parts();
        cols.fluid.clear();
        cols.fluid.extend(
            kind.iter()
                .map(|&k| f32::from_bits(if k == Kind::Fluid { u32::MAX } else { 0 })),
        );
        round_into(&mut cols.rho, rho.iter().copied());
        let term = Momentum32::<D::V, true> {
            cols,
            vel,
            alpha_c_h: alpha_c_h as f32,
            eps: eps as f32,
        };
        lists.pair_sums_f32(&term, windows, out, finish);
    } else {
        let term = Momentum32::<D::V, false> {
            cols,
            vel: &[],
            alpha_c_h: 0.0,
            eps: 0.0,
        };
        lists.pair_sums_f32(&term, windows, out, finish);
    }
}
