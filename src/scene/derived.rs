//! What a scene implies beyond its keys: point mass, buffer depth, the CFL limit, its faces on
//! its own axes.

use super::faces::scene_axes;
use super::{Axis, DomainFace, Face, FluidBlockConfig, InflowConfig, SceneConfig};
use crate::error::{Result, SimError};

/// The most points a scene may start with: far above any scene here (the paper's 3D scene has
/// 45,550), and below what would exhaust this kind of machine's memory (about 150 bytes a
/// point with its neighbour lists) or run for days.
pub const MAX_POINTS: f64 = 2.0e7;

impl SceneConfig {
    /// Refuses, before any lattice is laid, a scene whose fluid blocks and walls would hold
    /// more than [`MAX_POINTS`] points (a typo in `fluid.spacing` would otherwise exhaust the
    /// memory or hang).
    pub(crate) fn check_point_budget(&self) -> Result<()> {
        let s = self.fluid.spacing;
        let lattice = |min: &[f64], max: &[f64]| -> f64 {
            min.iter()
                .zip(max)
                .map(|(lo, hi)| ((hi - lo).abs() / s).floor() + 1.0)
                .product()
        };
        let points: f64 = self
            .fluid_blocks
            .iter()
            .map(|b| lattice(&b.min, &b.max))
            .chain(self.walls.iter().map(|b| lattice(&b.min, &b.max)))
            .sum();
        if points > MAX_POINTS {
            return Err(SimError::scene(
                "fluid.spacing",
                format!(
                    "{s} puts about {points:.3e} points in the fluid blocks and walls, more than the limit of {MAX_POINTS:.0e}; use a coarser spacing"
                ),
            ));
        }
        Ok(())
    }

    pub fn is_periodic(&self, axis: usize) -> bool {
        self.domain.periodic.get(axis).copied().unwrap_or(false)
    }

    pub fn particle_mass(&self) -> f64 {
        self.fluid
            .mass
            .unwrap_or_else(|| self.fluid.rho0 * self.fluid.spacing.powi(self.dimension as i32))
    }

    /// Lattice layers that cover the kernel support 2h: ceil(2h / spacing).
    pub fn support_layers(&self) -> usize {
        ((2.0 * self.fluid.h / self.fluid.spacing) - 1e-9).ceil() as usize
    }

    pub fn inflow_layers(&self, inflow: &InflowConfig) -> usize {
        inflow.layers.unwrap_or_else(|| self.support_layers())
    }

    /// The largest speed the scene starts with or feeds in.
    pub fn max_initial_speed(&self) -> f64 {
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let blocks = self
            .fluid_blocks
            .iter()
            .map(FluidBlockConfig::max_initial_speed);
        let inflows = self.inflows.iter().map(|i| norm(&i.velocity));
        blocks.chain(inflows).fold(0.0, f64::max)
    }

    /// The index of space's y (up) axis among the scene's axes: 1 in 3D and in an "xy" scene,
    /// 0 in a "yz" one.
    pub fn y_axis(&self) -> usize {
        scene_axes(self.dimension, self.plane)
            .iter()
            .position(|&a| a == Axis::Y)
            .unwrap_or(0)
    }

    /// The time-step limit 0.25 h / (c + |u|max).
    pub fn cfl_dt(&self) -> f64 {
        0.25 * self.fluid.h / (self.fluid.speed_of_sound + self.max_initial_speed())
    }

    /// The faces of this scene's domain: those on its axes.
    pub fn domain_faces(&self) -> impl Iterator<Item = Face> + '_ {
        Face::ALL
            .into_iter()
            .filter(|f| f.on(self.dimension, self.plane).is_some())
    }

    /// `domain.open_faces` on the scene's axes; the error names a face off them.
    pub fn open_faces(&self) -> Result<Vec<DomainFace>> {
        let faces = self.domain.open_faces.iter().enumerate();
        faces
            .map(|(k, &f)| self.on_axes(f, format!("domain.open_faces[{k}]")))
            .collect()
    }

    /// The face of every inflow on the scene's axes; the error names a face off them.
    pub fn inflow_faces(&self) -> Result<Vec<DomainFace>> {
        let faces = self.inflows.iter().enumerate();
        faces
            .map(|(k, i)| self.on_axes(i.face, format!("inflows[{k}].face")))
            .collect()
    }

    fn on_axes(&self, face: Face, key: String) -> Result<DomainFace> {
        face.on(self.dimension, self.plane).ok_or_else(|| {
            SimError::scene(
                key,
                format!(
                    "face `{face}` is not on the axes of this scene; its faces are {}",
                    Face::list(self.domain_faces())
                ),
            )
        })
    }
}
