//! What the step computes with, built once from the scene: the SPH scheme (kernel, equation of
//! state, body force and the terms beyond the paper a scene turns on) and the domain's
//! boundaries.

use crate::boundary::adami_walls::AdamiWalls;
use crate::boundary::{FreeBoundary, Inflow, Periodic};
use crate::dim::{Dim, Vector};
use crate::error::Result;
use crate::fluid::artificial_viscosity::ArtificialViscosity;
use crate::fluid::density_diffusion::DensityDiffusion;
use crate::fluid::shifting::Shifting;
use crate::fluid::Tait;
use crate::kernel::Kernel;
use crate::neighbours::GridAxis;
use crate::scene::{BoundaryDensity, SceneConfig};

/// The scheme of the scene: (3.3), (3.12), b(t), and the options beyond the paper.
pub(super) struct Scheme<D: Dim> {
    pub(super) kernel: Kernel<D>,
    pub(super) eos: Tait,
    /// Not the paper's (inviscid) scheme: only if a scene sets `numerics.artificial_viscosity`.
    pub(super) viscosity: Option<ArtificialViscosity>,
    /// Not the paper's: only if a scene sets `numerics.density_diffusion`.
    pub(super) diffusion: Option<DensityDiffusion>,
    /// Not the paper's: only if a scene sets `numerics.boundary_density = "adami"`.
    pub(super) adami: Option<AdamiWalls<D::V>>,
    /// Not the paper's: only if a scene sets `numerics.shifting`.
    pub(super) shifting: Option<Shifting<D>>,
    gravity: D::V,
    /// `time.gravity_ramp`: b rises smoothly over this time (0: full from the start).
    gravity_ramp: f64,
}

impl<D: Dim> Scheme<D> {
    pub(super) fn of_scene(config: &SceneConfig) -> Self {
        let f = &config.fluid;
        let numerics = &config.numerics;
        let kernel = Kernel::new(numerics.kernel, f.h);
        Self {
            shifting: (numerics.shifting > 0.0)
                .then(|| Shifting::new(numerics.shifting, &kernel, f.spacing)),
            kernel,
            eos: Tait::new(f.rho0, f.speed_of_sound, f.gamma),
            viscosity: (numerics.artificial_viscosity > 0.0).then(|| {
                ArtificialViscosity::new(numerics.artificial_viscosity, f.speed_of_sound, f.h)
            }),
            diffusion: (numerics.density_diffusion > 0.0).then(|| {
                DensityDiffusion::new(numerics.density_diffusion, f.h, f.speed_of_sound, f.rho0)
            }),
            adami: (numerics.boundary_density == BoundaryDensity::Adami).then(AdamiWalls::default),
            gravity: vector::<D>(&config.time.gravity),
            gravity_ramp: config.time.gravity_ramp,
        }
    }

    /// Body force b(t): gravity, raised smoothly over `time.gravity_ramp` if set.
    pub(super) fn body_force(&self, t: f64) -> D::V {
        let ramp = self.gravity_ramp;
        if ramp > 0.0 && t < ramp {
            self.gravity * (0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()))
        } else {
            self.gravity
        }
    }
}

/// The domain's boundaries: periodic axes, open faces, inflows, and the grid's layout of each
/// axis.
pub(super) struct Boundaries<D: Dim> {
    pub(super) periodic: Periodic,
    pub(super) free: FreeBoundary<D>,
    pub(super) inflows: Vec<Inflow<D>>,
    pub(super) grid_axes: Vec<GridAxis>,
}

impl<D: Dim> Boundaries<D> {
    pub(super) fn of_scene(config: &SceneConfig, inflows: Vec<Inflow<D>>) -> Result<Self> {
        let f = &config.fluid;
        let d = &config.domain;
        let mut periodic_flags = [false; 3];
        let mut periodic_axes = Vec::new();
        let mut grid_axes = Vec::new();
        for (axis, flag) in periodic_flags.iter_mut().enumerate().take(D::N) {
            if config.is_periodic(axis) {
                *flag = true;
                periodic_axes.push((axis, d.min[axis], d.max[axis] - d.min[axis]));
                grid_axes.push(GridAxis::Periodic {
                    min: d.min[axis],
                    length: d.max[axis] - d.min[axis],
                });
            } else {
                grid_axes.push(GridAxis::Open);
            }
        }
        let mut open = [[false; 2]; 3];
        for face in config.open_faces()? {
            open[face.axis][face.upper as usize] = true;
        }
        let free = FreeBoundary {
            min: vector::<D>(&d.min),
            max: vector::<D>(&d.max),
            open,
            periodic: periodic_flags,
            removal_distance: config.numerics.ghost_removal_distance * f.h,
        };
        Ok(Self {
            periodic: Periodic {
                axes: periodic_axes,
            },
            free,
            inflows,
            grid_axes,
        })
    }
}

fn vector<D: Dim>(v: &[f64]) -> D::V {
    D::V::from_slice(v)
}
