//! What a fluid block gives its points: which lattice sites of its box are in its region, the
//! initial velocity u0 + G (x - x_ref) and the initial density (rho0, or hydrostatic).

use super::shapes::{region_contains, region_top};
use super::{lattice_count, lattice_points, FluidBlockConfig, SceneConfig};

/// Points on a shape's surface to within this many spacings count as inside it.
const SURFACE_TOLERANCE: f64 = 1e-9;

impl FluidBlockConfig {
    /// The lattice points of the box at spacing `dx` that lie in the block's region.
    pub fn points(&self, dx: f64) -> Vec<Vec<f64>> {
        let mut points = lattice_points(&self.min, &self.max, dx);
        if !self.shapes.is_empty() {
            points.retain(|p| region_contains(&self.shapes, p, SURFACE_TOLERANCE * dx));
        }
        points
    }

    /// The number of [`Self::points`]; without shapes, counted without making them (a scene's
    /// validation counts every block's points, and a reset of an env validates its scene).
    pub fn point_count(&self, dx: f64) -> usize {
        if self.shapes.is_empty() {
            lattice_count(&self.min, &self.max, dx)
        } else {
            self.points(dx).len()
        }
    }

    /// u0 + G (p - x_ref), u0 alone without a gradient.
    pub fn velocity_at(&self, p: &[f64]) -> Vec<f64> {
        let n = p.len();
        let mut u = self
            .velocity
            .as_deref()
            .map_or(vec![0.0; n], <[f64]>::to_vec);
        if let Some(g) = &self.velocity_gradient {
            let origin = self.velocity_origin.as_deref();
            for (i, row) in g.iter().enumerate() {
                for j in 0..n {
                    u[i] += row[j] * (p[j] - origin.map_or(0.0, |o| o[j]));
                }
            }
        }
        u
    }

    /// The largest initial speed in the block: |u0|, or with a gradient the largest speed at a
    /// corner of the box (|u0 + G (x - x_ref)| is convex in x, so no inside point exceeds it).
    pub fn max_initial_speed(&self) -> f64 {
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if self.velocity_gradient.is_none() {
            return self.velocity.as_deref().map_or(0.0, norm);
        }
        let n = self.min.len();
        (0..1usize << n)
            .map(|corner| {
                let p: Vec<f64> = (0..n)
                    .map(|a| match corner >> a & 1 {
                        0 => self.min[a],
                        _ => self.max[a],
                    })
                    .collect();
                norm(&self.velocity_at(&p))
            })
            .fold(0.0, f64::max)
    }

    /// The free surface of a hydrostatic start: the top of the region along `axis`.
    pub fn surface(&self, axis: usize) -> f64 {
        region_top(&self.shapes, axis, self.max[axis])
    }
}

/// The initial density of a block's points: rho0, or for a hydrostatic block (3.12) inverted
/// for p = rho0 g (y_s - y): rho = rho0 (1 + gamma p / (rho0 c^2))^(1 / gamma).
pub struct InitialDensity {
    rho0: f64,
    /// (y axis, y_s, g, gamma, c^2) of a hydrostatic block.
    hydrostatic: Option<(usize, f64, f64, f64, f64)>,
}

impl InitialDensity {
    pub fn of(config: &SceneConfig, block: &FluidBlockConfig) -> Self {
        let f = &config.fluid;
        let y = config.y_axis();
        InitialDensity {
            rho0: f.rho0,
            hydrostatic: block.hydrostatic.then(|| {
                let g = -config.time.gravity[y];
                (y, block.surface(y), g, f.gamma, f.speed_of_sound.powi(2))
            }),
        }
    }

    pub fn at(&self, p: &[f64]) -> f64 {
        let Some((y, surface, g, gamma, c2)) = self.hydrostatic else {
            return self.rho0;
        };
        let pressure = self.rho0 * g * (surface - p[y]).max(0.0);
        // (3.12) solved for rho.
        self.rho0 * (1.0 + gamma * pressure / (self.rho0 * c2)).powf(1.0 / gamma)
    }
}

/// The board's box grown by half a spacing less round-off: a fluid point strictly inside has
/// its lattice cell overlapping the board.
pub struct BodyCarve {
    min: Vec<f64>,
    max: Vec<f64>,
}

impl BodyCarve {
    /// None if the scene has no board or does not carve.
    pub fn of(config: &SceneConfig) -> Option<Self> {
        let b = config.board.as_ref().filter(|b| b.carve_fluid)?;
        let reach = |s: f64| 0.5 * s + 0.5 * config.fluid.spacing * (1.0 - SURFACE_TOLERANCE);
        Some(BodyCarve {
            min: b
                .centre
                .iter()
                .zip(&b.size)
                .map(|(c, s)| c - reach(*s))
                .collect(),
            max: b
                .centre
                .iter()
                .zip(&b.size)
                .map(|(c, s)| c + reach(*s))
                .collect(),
        })
    }

    pub fn covers(&self, p: &[f64]) -> bool {
        (0..p.len()).all(|a| p[a] > self.min[a] && p[a] < self.max[a])
    }
}
