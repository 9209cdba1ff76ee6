//! Hydrostatic tank: the time-averaged pressure of each fluid layer, and the pressure on the
//! wall, against the weight of the water above.
//!
//! Layers are counted from the wall: layer k holds the fluid points whose centre lies k to
//! k + 1 spacings above the bed, wherever the points have moved (next to the paper's walls the
//! lattice does not survive: the first points sink onto the wall's face). Each point's expected
//! pressure is the weight of the water above it: g (sum of the masses above it plus half its
//! own) / (the tank's cross-section), the tank periodic across. That holds for the compressed,
//! rearranged column too (its surface settles, its weight does not change); on the lattice at
//! rest it is rho0 g (H - y).
//!
//! The wall's pressure: the paper's wall points hold rho0 and so zero pressure; what the wall
//! sees of the fluid is the pressure a probe interpolates on the wall's face
//! ([`crate::output::Probes`]), against rho0 g H.

use crate::dim::{Dim, Vector};
use crate::error::Result;
use crate::output::Probes;
use crate::particles::Kind;
use crate::rigid::BodyDim;
use crate::sim::Simulation;

/// One fluid layer of the averaged profile.
#[derive(Clone, Debug)]
pub struct PressureBin {
    /// The layer, counted from the wall (0: the layer on the wall).
    pub layer: usize,
    /// The layer's nominal depth below the initial free surface, H - (k + 1/2) dx.
    pub depth: f64,
    pub mean_pressure: f64,
    /// The mean over the same samples of the weight of the water above each point.
    pub expected: f64,
    pub samples: u64,
}

impl PressureBin {
    pub fn relative_error(&self) -> f64 {
        (self.mean_pressure - self.expected).abs() / self.expected.abs().max(f64::MIN_POSITIVE)
    }

    /// (p - expected) / expected, with its sign.
    pub fn signed_error(&self) -> f64 {
        (self.mean_pressure - self.expected) / self.expected.abs().max(f64::MIN_POSITIVE)
    }
}

/// The averaged layers and what the wall sees. A point below the bed (on the wall's face or a
/// little into it) counts in layer 0.
#[derive(Clone, Debug)]
pub struct HydrostaticResult {
    pub layers: Vec<PressureBin>,
    /// The time- and probe-averaged interpolated pressure on the wall's face.
    pub wall_probe: f64,
    /// The weight of all the water per unit cross-section, rho0 g H.
    pub wall_expected: f64,
}

impl HydrostaticResult {
    pub fn wall_error(&self) -> f64 {
        (self.wall_probe - self.wall_expected) / self.wall_expected
    }
}

/// Runs `sim` to `end`, averaging over `[average_from, end]` the pressure of the fluid layers
/// above the bed at `bed` along `up_axis` (water `surface - bed` deep at the start, gravity `g`
/// along -up_axis), and the pressure probes at four points per horizontal axis on the bed
/// (at 1/8, 3/8, 5/8 and 7/8 of the domain), sampled every step.
pub fn layer_profile<D: BodyDim>(
    sim: &mut Simulation<D>,
    up_axis: usize,
    bed: f64,
    surface: f64,
    g: f64,
    average_from: f64,
    end: f64,
) -> Result<HydrostaticResult> {
    let dx = sim.config.fluid.spacing;
    let rho0 = sim.config.fluid.rho0;
    let depth = surface - bed;
    let probes = Probes::at(&sim.config, &bed_points::<D>(&sim.config, up_axis, bed));
    let cross_section: f64 = (0..D::N)
        .filter(|&a| a != up_axis)
        .map(|a| sim.config.domain.max[a] - sim.config.domain.min[a])
        .product();
    let nlayers = (depth / dx).round() as usize + 4;
    // (sum p, sum expected, count) per layer.
    let mut sums = vec![(0.0f64, 0.0f64, 0u64); nlayers];
    let (mut wall_sum, mut wall_samples) = (0.0, 0u64);
    // (height, mass, pressure) of each fluid point, top first.
    let mut column: Vec<(f64, f64, f64)> = Vec::new();
    while sim.time < end - 0.5 * sim.dt() {
        sim.step()?;
        if sim.time < average_from {
            continue;
        }
        let p = &sim.particles;
        column.clear();
        column.extend(
            (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid)
                .map(|i| (p.pos[i].comp(up_axis) - bed, p.mass[i], sim.pressure(i))),
        );
        column.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        let mut mass_above = 0.0;
        for &(height, mass, pressure) in &column {
            let weight = g * (mass_above + 0.5 * mass) / cross_section;
            mass_above += mass;
            let s = &mut sums[((height.max(0.0) / dx) as usize).min(nlayers - 1)];
            s.0 += pressure;
            s.1 += weight;
            s.2 += 1;
        }
        let read = probes.sample(sim);
        wall_sum += read.iter().sum::<f64>();
        wall_samples += read.len() as u64;
    }
    let layers = sums
        .into_iter()
        .enumerate()
        .filter(|(_, s)| s.2 > 0)
        .map(|(layer, (p, e, n))| PressureBin {
            layer,
            depth: depth - (layer as f64 + 0.5) * dx,
            mean_pressure: p / n as f64,
            expected: e / n as f64,
            samples: n,
        })
        .collect();
    Ok(HydrostaticResult {
        layers,
        wall_probe: wall_sum / wall_samples.max(1) as f64,
        wall_expected: rho0 * g * depth,
    })
}

/// Points on the bed at 1/8, 3/8, 5/8 and 7/8 of the domain along each horizontal axis.
fn bed_points<D: Dim>(config: &crate::scene::SceneConfig, up_axis: usize, bed: f64) -> Vec<D::V> {
    let fractions = [0.125, 0.375, 0.625, 0.875];
    let horizontal: Vec<usize> = (0..D::N).filter(|&a| a != up_axis).collect();
    let count = fractions.len().pow(horizontal.len() as u32);
    (0..count)
        .map(|mut k| {
            let mut x = D::V::ZERO;
            x.set_comp(up_axis, bed);
            for &a in &horizontal {
                let (lo, hi) = (config.domain.min[a], config.domain.max[a]);
                x.set_comp(a, lo + fractions[k % fractions.len()] * (hi - lo));
                k /= fractions.len();
            }
            x
        })
        .collect()
}
