//! delta-SPH density diffusion: NOT part of the paper. Molteni & Colagrossi (2009), "A simple
//! procedure to improve the pressure evaluation in hydrodynamic context using the SPH",
//! Comput. Phys. Commun. 180, 861-872, with the hydrostatic correction of Fourtakas, Dominguez,
//! Vacondio & Rogers (2019), "Local uniform stencil (LUST) boundary condition for arbitrary 3-D
//! boundaries in parallel smoothed particle hydrodynamics (SPH) models", Comput. Fluids 190,
//! 346-361. On where a scene sets `numerics.density_diffusion` = delta > 0.
//!
//! drho_i/dt += 2 delta h c0 sum_j (rho_j - rho_i - rho^H_ij) (r_ji . grad_i W_ij)
//!              / (|r_ij|^2 + eta^2) V_j,     V_j = m_j / rho_j, eta^2 = 0.01 h^2,
//!
//! over fluid neighbours j of fluid points i (r_ji = r_j - r_i; r_ji . grad_i W_ij >= 0, so the
//! term moves rho_i toward its neighbours'). Without a correction it also diffuses the
//! hydrostatic density gradient, which pulls a tank's points up from the bottom; rho^H_ij
//! removes that part. Fourtakas et al. take rho^H_ij = rho0 ((1 + rho0 g z_ij / B)^(1/gamma)
//! - 1), B = c0^2 rho0 / gamma; we use its first order in g z_ij / c0^2,
//!
//! rho^H_ij = rho_H(r_j) - rho_H(r_i) = -rho0 (b . r_ij) / c0^2,  rho_H(r) = rho0 (b . r) / c0^2,
//!
//! the density difference of the linearised hydrostatic field p = rho0 b . r: one dot product
//! a pair instead of a power, any direction of b, and an error against Fourtakas' of
//! (1 - 1/gamma) / 2 x gamma |b| |z_ij| / c0^2 relative (0.3 % at the paper's c0 = 20, 2h =
//! 0.04).

use crate::dim::Dim;
#[cfg(test)]
use crate::fluid::pair_sums::SumWindows;
use crate::fluid::pair_sums::{LanePairs, PairTerm};
#[cfg(test)]
use crate::neighbours::NeighbourLists;
use crate::particles::Kind;
use crate::simd::{dot, splat_vector, Lanes};

/// The term's constants, derived once when the simulation is built, and its scratch.
#[derive(Debug)]
pub struct DensityDiffusion {
    /// 2 delta h c0.
    scale: f64,
    /// 0.01 h^2, which keeps the term finite for close pairs.
    eta2: f64,
    /// rho0 / c0^2: rho^H_ij = -rho0 / c0^2 (b . r_ij).
    hydrostatic: f64,
    /// The scratch of [`Self::add_rates`], the pass of its own the tests compare with.
    #[cfg(test)]
    windows: SumWindows<f64>,
    #[cfg(test)]
    sums: Vec<f64>,
}

/// The pair term: with r = r_i - r_j and D_ij = (rho_j - rho_i) - rho^H_ij, i receives
/// D_ij (r_ji . grad_i W) / (r^2 + eta^2) V_j and j receives D_ji (...) V_i, D_ji = -D_ij
/// (rho^H is odd in r) and r_ji . grad_i W = r_ij . grad_j W: one evaluation a pair.
struct Diffusion<'a, V> {
    kind: &'a [Kind],
    rho: &'a [f64],
    mass: &'a [f64],
    /// (rho0 / c0^2) b.
    hydrostatic_b: V,
    eta2: f64,
}

impl<D: Dim> PairTerm<D> for Diffusion<'_, D::V> {
    type Sum = f64;
    type Point = (bool, f64, f64);

    fn points(&self) -> usize {
        self.kind.len().min(self.rho.len()).min(self.mass.len())
    }

    #[inline(always)]
    unsafe fn point(&self, i: usize) -> (bool, f64, f64) {
        let rho = *self.rho.get_unchecked(i);
        (
            *self.kind.get_unchecked(i) == Kind::Fluid,
            rho,
            *self.mass.get_unchecked(i) / rho,
        )
    }

    #[inline(always)]
    unsafe fn pairs<L: Lanes>(
        &self,
        &(fluid_i, rho_i, v_i): &(bool, f64, f64),
        pairs: &LanePairs<L>,
    ) -> (L, L) {
        let zero = L::splat(0.0);
        if !fluid_i {
            return (zero, zero);
        }
        let kind = self.kind;
        let fluid_j = L::mask_of(&pairs.j, |j| *kind.get_unchecked(j) == Kind::Fluid);
        let rho_j = L::gather(self.rho, &pairs.j);
        // b . r_ij = -(b . r_ji) bit for bit (each product's factor negated), so adding the
        // one is subtracting the other.
        let b = splat_vector::<D, L>(self.hydrostatic_b);
        let dynamic = (rho_j - L::splat(rho_i)) - dot::<D, L>(&b, &pairs.r_ji);
        // r_ij . grad psi_ij = r_ji . grad psi_ji and |r_ij|^2 = |r_ji|^2 bit for bit.
        let r2 = dot::<D, L>(&pairs.r_ji, &pairs.r_ji);
        let weight =
            dynamic * -dot::<D, L>(&pairs.r_ji, &pairs.grad_ji) / (r2 + L::splat(self.eta2));
        let to_i = weight * (L::gather(self.mass, &pairs.j) / rho_j);
        (to_i.and(fluid_j), (-weight * L::splat(v_i)).and(fluid_j))
    }
}

impl DensityDiffusion {
    pub fn new(delta: f64, h: f64, speed_of_sound: f64, rho0: f64) -> Self {
        Self {
            scale: 2.0 * delta * h * speed_of_sound,
            eta2: 0.01 * h * h,
            hydrostatic: rho0 / (speed_of_sound * speed_of_sound),
            #[cfg(test)]
            windows: SumWindows::default(),
            #[cfg(test)]
            sums: Vec::new(),
        }
    }

    /// 2 delta h c0 (for the tests that rebuild the sum).
    #[cfg(test)]
    pub(crate) fn scale_for_tests(&self) -> f64 {
        self.scale
    }

    /// The pair term, for a pass that sums it with (3.9) ([`crate::fluid::continuity::density_rates_with`]),
    /// and what a point's sum adds to its rate ([`Self::rate`]).
    pub fn term<'a, D: Dim>(
        &self,
        kind: &'a [Kind],
        rho: &'a [f64],
        mass: &'a [f64],
        body_force: D::V,
    ) -> impl PairTerm<D, Sum = f64> + 'a {
        Diffusion {
            kind,
            rho,
            mass,
            hydrostatic_b: body_force * self.hydrostatic,
            eta2: self.eta2,
        }
    }

    /// What the sum `sum` of [`Self::term`] adds to point i's rate: 2 delta h c0 sum for fluid,
    /// nothing for other kinds (as [`Self::add_rates`]).
    #[inline(always)]
    pub fn rate(&self, kind: Kind, sum: f64) -> Option<f64> {
        let add = self.scale * sum;
        (kind == Kind::Fluid).then_some(add)
    }

    /// Adds the diffusion to `drho` of every fluid point; other kinds are left as they are.
    /// `body_force` is b of (3.11) at the step's time (the hydrostatic correction's g). A pass
    /// of its own: the step sums it with (3.9) ([`Self::term`]); the tests compare the two.
    #[cfg(test)]
    pub fn add_rates<D: Dim>(
        &mut self,
        lists: &NeighbourLists<D>,
        kind: &[Kind],
        rho: &[f64],
        mass: &[f64],
        body_force: D::V,
        drho: &mut [f64],
    ) {
        let term = Diffusion {
            kind,
            rho,
            mass,
            hydrostatic_b: body_force * self.hydrostatic,
            eta2: self.eta2,
        };
        self.sums.resize(drho.len(), 0.0);
        let scale = self.scale;
        lists.pair_sums(&term, &mut self.windows, &mut self.sums, |_, sum| {
            scale * sum
        });
        for ((slot, &add), &k) in drho.iter_mut().zip(&self.sums).zip(kind) {
            if k == Kind::Fluid {
                *slot += add;
            }
        }
    }
}
