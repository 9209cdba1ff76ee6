//! Hydrostatic tank: the time-averaged pressure against rho0 g (H - y).

use crate::dim::{Dim, Vector};
use crate::error::Result;
use crate::particles::Kind;
use crate::sim::Simulation;

/// One depth bin (one spacing thick) of the averaged profile.
#[derive(Clone, Debug)]
pub struct PressureBin {
    /// Mean depth below the initial free surface of the samples in the bin.
    pub depth: f64,
    pub mean_pressure: f64,
    /// Mean of rho0 g (H - y) over the same samples.
    pub expected: f64,
    pub samples: u64,
}

impl PressureBin {
    pub fn relative_error(&self) -> f64 {
        (self.mean_pressure - self.expected).abs() / self.expected.abs().max(f64::MIN_POSITIVE)
    }
}

/// Runs `sim` to `end`, averaging the pressure of fluid points over `[average_from, end]` in
/// bins one spacing deep along `up_axis`; gravity is `g` along -up_axis and `surface` is the
/// initial free-surface height.
pub fn averaged_profile<D: Dim>(
    sim: &mut Simulation<D>,
    up_axis: usize,
    surface: f64,
    g: f64,
    average_from: f64,
    end: f64,
) -> Result<Vec<PressureBin>> {
    let dx = sim.config.fluid.spacing;
    let rho0 = sim.config.fluid.rho0;
    let nbins = (surface / dx).ceil() as usize + 4;
    // (sum p, sum expected, sum depth, count) per bin.
    let mut sums = vec![(0.0f64, 0.0f64, 0.0f64, 0u64); nbins];
    while sim.time < end - 0.5 * sim.dt() {
        sim.step()?;
        if sim.time < average_from {
            continue;
        }
        let p = &sim.particles;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let depth = surface - p.pos[i].comp(up_axis);
            if depth < 0.0 {
                continue;
            }
            let bin = ((depth / dx) as usize).min(nbins - 1);
            let s = &mut sums[bin];
            s.0 += sim.eos().pressure(p.rho[i]);
            s.1 += rho0 * g * depth;
            s.2 += depth;
            s.3 += 1;
        }
    }
    Ok(sums
        .into_iter()
        .filter(|s| s.3 > 0)
        .map(|(p, e, d, n)| PressureBin {
            depth: d / n as f64,
            mean_pressure: p / n as f64,
            expected: e / n as f64,
            samples: n,
        })
        .collect())
}
