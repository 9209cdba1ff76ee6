//! A simulation's initial state from a validated scene, on the lattice of the fluid spacing: the
//! fluid blocks (carved where the board stands), the walls, the inflow buffers and the board, in
//! that order. The scene is data; building the inflows and the board from it belongs with the
//! simulation that runs them.

use crate::boundary::Inflow;
use crate::coupling::Board;
use crate::dim::{Dim, Vector};
use crate::error::Result;
use crate::particles::{Kind, Particles};
use crate::rigid::BodyDim;
use crate::scene::{lattice_points, BodyCarve, Components, InitialDensity, SceneConfig};
use std::collections::HashSet;

/// What a scene starts with: its points, the inflows that feed it and its board.
pub struct InitialPoints<D: BodyDim> {
    pub particles: Particles<D>,
    pub inflows: Vec<Inflow<D>>,
    pub board: Option<Board<D>>,
}

/// The initial points of `config`, which must be validated and `D::N`-dimensional.
pub fn initial_points<D: BodyDim>(config: &SceneConfig) -> Result<InitialPoints<D>> {
    let lattice = Lattice {
        dx: config.fluid.spacing,
        rho0: config.fluid.rho0,
        mass: config.particle_mass(),
    };
    let mut particles = Particles::<D>::default();
    lattice.push_fluid(config, &mut particles);
    lattice.push_walls(config, &mut particles);
    let inflows = lattice.push_inflows(config, &mut particles)?;
    let board = Board::from_scene(config, &mut particles)?;
    Ok(InitialPoints {
        particles,
        inflows,
        board,
    })
}

/// A block's or a wall's velocity; zero if the scene gives none.
fn velocity_or_zero<D: Dim>(velocity: Option<&Components>) -> D::V {
    velocity.map_or(D::V::ZERO, |v| D::V::from_slice(v))
}

/// The spacing of the initial points, and the density and mass each one starts with.
#[derive(Clone, Copy)]
struct Lattice {
    dx: f64,
    rho0: f64,
    mass: f64,
}

impl Lattice {
    /// The blocks' points in their regions, less those where the board stands.
    fn push_fluid<D: Dim>(&self, config: &SceneConfig, particles: &mut Particles<D>) {
        let Lattice { dx, mass, .. } = *self;
        let carve = BodyCarve::of(config);
        for block in &config.fluid_blocks {
            let uniform = velocity_or_zero::<D>(block.velocity.as_ref());
            let density = InitialDensity::of(config, block);
            for p in block.points(dx) {
                if carve.as_ref().is_some_and(|c| c.covers(&p)) {
                    continue;
                }
                let vel = match block.velocity_gradient {
                    None => uniform,
                    Some(_) => D::V::from_slice(&block.velocity_at(&p)),
                };
                let rho = density.at(&p);
                particles.push(Kind::Fluid, D::V::from_slice(&p), vel, rho, mass, 0);
            }
        }
    }

    fn push_walls<D: Dim>(&self, config: &SceneConfig, particles: &mut Particles<D>) {
        let Lattice { dx, rho0, mass } = *self;
        // Overlapping wall boxes (corners) must not stack two points on one lattice site.
        let mut seen = HashSet::new();
        for wall in &config.walls {
            let vel = velocity_or_zero::<D>(wall.velocity.as_ref());
            for p in lattice_points(&wall.min, &wall.max, dx) {
                let key: Vec<i64> = p.iter().map(|x| (x / dx * 2.0).round() as i64).collect();
                if seen.insert(key) {
                    particles.push(Kind::Wall, D::V::from_slice(&p), vel, rho0, mass, 0);
                }
            }
        }
    }

    /// Fills each inflow's ghost buffer, which lies outside the domain behind its window.
    fn push_inflows<D: Dim>(
        &self,
        config: &SceneConfig,
        particles: &mut Particles<D>,
    ) -> Result<Vec<Inflow<D>>> {
        let Lattice { dx, rho0, mass } = *self;
        let mut inflows = Vec::new();
        let faces = config.inflow_faces()?;
        for (id, (cfg, face)) in config.inflows.iter().zip(faces).enumerate() {
            let layers = config.inflow_layers(cfg);
            let depth = layers as f64 * dx;
            let plane = cfg.min[face.axis];
            let mut min = cfg.min.to_vec();
            let mut max = cfg.max.to_vec();
            if face.inward_sign() > 0.0 {
                min[face.axis] = plane - depth;
                max[face.axis] = plane;
            } else {
                min[face.axis] = plane;
                max[face.axis] = plane + depth;
            }
            let velocity = D::V::from_slice(&cfg.velocity);
            for p in lattice_points(&min, &max, dx) {
                let pos = D::V::from_slice(&p);
                particles.push(Kind::InflowGhost, pos, velocity, rho0, mass, id as u32);
            }
            inflows.push(Inflow {
                id: id as u32,
                face,
                plane,
                velocity,
                depth,
            });
        }
        Ok(inflows)
    }
}
