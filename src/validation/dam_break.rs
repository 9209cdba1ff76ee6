//! Dam break: the surge front against Martin & Moyce (1952), Table 2 (n^2 = 2).

use crate::dim::{Dim, Vector};
use crate::error::Result;
use crate::particles::Kind;
use crate::sim::Simulation;

/// Martin & Moyce (1952) Table 2: (T = t sqrt(2 g / a), Z = z / a) for a column of width a and
/// height 2a; copied from tests/data/mm1952_surge_front_n2_2_a2.25in_table2.csv.
pub const MARTIN_MOYCE_TABLE2: &[(f64, f64)] = &[
    (0.00, 1.00),
    (0.41, 1.11),
    (0.84, 1.22),
    (1.19, 1.44),
    (1.43, 1.67),
    (1.63, 1.89),
    (1.83, 2.11),
    (1.98, 2.33),
    (2.20, 2.56),
    (2.32, 2.78),
    (2.51, 3.00),
    (2.65, 3.22),
    (2.83, 3.44),
    (2.98, 3.67),
    (3.11, 3.89),
    (3.33, 4.11),
];

/// Front position: the largest coordinate along `axis` of fluid points lying on or near the
/// bed, measured from `wall`. Points that flew off the bed (splash) are ignored.
pub fn front_position<D: Dim>(
    sim: &Simulation<D>,
    axis: usize,
    up_axis: usize,
    bed: f64,
    wall: f64,
) -> f64 {
    let dx = sim.config.fluid.spacing;
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid && p.pos[i].comp(up_axis) - bed < 3.0 * dx)
        .map(|i| p.pos[i].comp(axis) - wall)
        .fold(0.0, f64::max)
}

/// One comparison point: the simulated Z at the experiment's T.
#[derive(Clone, Debug)]
pub struct FrontSample {
    pub t_nondim: f64,
    pub z_experiment: f64,
    pub z_sph: f64,
}

/// Runs a dam-break scene with a column of width `a` against the wall at `wall` and records
/// the front at each Martin & Moyce time (linear interpolation between steps).
pub fn surge_front<D: Dim>(
    sim: &mut Simulation<D>,
    a: f64,
    g: f64,
    axis: usize,
    up_axis: usize,
    bed: f64,
    wall: f64,
) -> Result<Vec<FrontSample>> {
    let scale = (2.0 * g / a).sqrt();
    let mut out = Vec::new();
    let mut prev = (0.0, front_position(sim, axis, up_axis, bed, wall) / a);
    for &(t_nd, z_exp) in MARTIN_MOYCE_TABLE2.iter().skip(1) {
        let t_target = t_nd / scale;
        while sim.time < t_target {
            prev = (
                sim.time * scale,
                front_position(sim, axis, up_axis, bed, wall) / a,
            );
            sim.step()?;
        }
        let now = (
            sim.time * scale,
            front_position(sim, axis, up_axis, bed, wall) / a,
        );
        let w = (t_nd - prev.0) / (now.0 - prev.0).max(f64::MIN_POSITIVE);
        out.push(FrontSample {
            t_nondim: t_nd,
            z_experiment: z_exp,
            z_sph: prev.1 + w * (now.1 - prev.1),
        });
    }
    Ok(out)
}
