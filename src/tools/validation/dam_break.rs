//! Dam break: the surge front (Table 2) and the residual column height (Table 6) against
//! Martin & Moyce (1952), n^2 = 2.
//!
//! Both are measured at the fluid's edge: the outermost point's centre plus half a spacing
//! (a point stands for the lattice cell around it; its centre alone reads the front about
//! dx / 2 short, which flatters a coarse run that leads the data). Points that flew off (splash)
//! are ignored: the front counts only points within three spacings of the bed, the column only
//! points within one spacing of the back wall.

use super::resolution::interpolate;
use crate::dim::Vector;
use crate::error::Result;
use crate::particles::Kind;
use crate::rigid::BodyDim;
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

/// Martin & Moyce (1952) Table 6: (tau = t sqrt(g / a), H = eta / (2 a)), the residual column
/// height at the back wall over its initial height; copied from
/// tests/data/mm1952_column_height_n2_2_a2.25in_table6.csv (see its header for the caution on
/// the time scale).
pub const MARTIN_MOYCE_TABLE6: &[(f64, f64)] = &[
    (0.00, 1.00),
    (0.56, 0.94),
    (0.77, 0.89),
    (0.93, 0.83),
    (1.08, 0.78),
    (1.28, 0.72),
    (1.46, 0.67),
    (1.66, 0.61),
    (1.84, 0.56),
    (2.00, 0.50),
    (2.21, 0.44),
    (2.45, 0.39),
    (2.70, 0.33),
    (3.06, 0.28),
    (3.44, 0.22),
    (4.20, 0.17),
    (5.25, 0.11),
    (7.40, 0.06),
];

/// PySPH's front on the same 2D dam break (its stock WCSPH scheme, matched spacing, kernel and
/// sound speed; `benchmarks/pysph/dam_break_2d.sh`, settings in each file's header), by a / dx:
/// (T = t sqrt(2 g / a), Z = z / a), the front measured as [`Column::front`] measures it.
const PYSPH_FRONTS_2D: [(f64, &str); 3] = [
    (
        12.5,
        include_str!("../../../tests/data/pysph_dam_break_2d_front_a12.5.csv"),
    ),
    (
        25.0,
        include_str!("../../../tests/data/pysph_dam_break_2d_front_a25.csv"),
    ),
    (
        50.0,
        include_str!("../../../tests/data/pysph_dam_break_2d_front_a50.csv"),
    ),
];

/// PySPH's 2D front at `per_a` = a / dx (to 1 %), if it was run there.
pub fn pysph_front_2d(per_a: f64) -> Option<Vec<(f64, f64)>> {
    let (_, text) = PYSPH_FRONTS_2D
        .iter()
        .find(|(n, _)| (n / per_a - 1.0).abs() < 0.01)?;
    Some(super::resolution::read_series(text))
}

/// The RMS relative difference of the front `series` against another code's front `other`,
/// at `other`'s times after the start (T > 0) that the run reached.
pub fn front_difference(series: &[(f64, f64)], other: &[(f64, f64)]) -> f64 {
    let reached = series.last().map_or(0.0, |s| s.0);
    super::resolution::rms_relative(
        other
            .iter()
            .filter(|&&(t, _)| t > 0.0 && t <= reached)
            .map(|&(t, z)| (interpolate(series, t), z)),
    )
}

/// Where the column stands: it collapses along `axis` away from the back wall at `wall`, on
/// the bed at `bed` along `up_axis`, with width `a` and height 2a under gravity `g`.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    pub a: f64,
    pub g: f64,
    pub axis: usize,
    pub up_axis: usize,
    pub bed: f64,
    pub wall: f64,
}

impl Column {
    /// The built-in dam-break scenes: the column against x = 0 on y = 0.
    pub fn of_scene(config: &crate::scene::SceneConfig) -> Self {
        let block = &config.fluid_blocks[0];
        Column {
            a: block.max[0] - block.min[0],
            g: 9.81,
            axis: 0,
            up_axis: 1,
            bed: 0.0,
            wall: 0.0,
        }
    }

    /// The front's distance from the back wall: the farthest fluid point on the bed (within
    /// three spacings of it) plus half a spacing.
    pub fn front<D: BodyDim>(&self, sim: &Simulation<D>) -> f64 {
        let dx = sim.config.fluid.spacing;
        self.fluid_extent(sim, self.axis, |pos| {
            pos.comp(self.up_axis) - self.bed < 3.0 * dx
        }) - self.wall
            + 0.5 * dx
    }

    /// The column's height at the back wall: the highest fluid point within one spacing of the
    /// wall plus half a spacing.
    pub fn height_at_wall<D: BodyDim>(&self, sim: &Simulation<D>) -> f64 {
        let dx = sim.config.fluid.spacing;
        self.fluid_extent(sim, self.up_axis, |pos| {
            pos.comp(self.axis) - self.wall < dx
        }) - self.bed
            + 0.5 * dx
    }

    /// The largest coordinate along `along` of the fluid points that pass `keep`.
    fn fluid_extent<D: BodyDim>(
        &self,
        sim: &Simulation<D>,
        along: usize,
        keep: impl Fn(D::V) -> bool,
    ) -> f64 {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid && keep(p.pos[i]))
            .map(|i| p.pos[i].comp(along))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// One comparison point: the simulated value at the experiment's time.
#[derive(Clone, Debug)]
pub struct Sample {
    pub t_nondim: f64,
    pub experiment: f64,
    pub sph: f64,
}

impl Sample {
    pub fn relative_error(&self) -> f64 {
        (self.sph - self.experiment) / self.experiment
    }
}

/// The front Z = z / a at the times of Table 2 and the column height H = eta / (2a) at the
/// times of Table 6 that the run reaches.
#[derive(Clone, Debug)]
pub struct DamBreakResult {
    pub front: Vec<Sample>,
    pub height: Vec<Sample>,
    /// The front every step, as (T = t sqrt(2 g / a), Z = z / a).
    pub front_series: Vec<(f64, f64)>,
}

/// How the front differs from Table 2 beyond its RMS: a run that only starts late (a gate
/// that takes time to clear, as in the experiment) matches the data once shifted in time,
/// while one that runs faster has a larger late speed dZ/dT whatever the shift.
#[derive(Clone, Copy, Debug)]
pub struct FrontDiagnosis {
    /// dZ/dT fitted by least squares over Table 2's rows with T >= [`LATE_FROM`].
    pub late_speed_experiment: f64,
    /// The same fit to the run's front over the same span of T.
    pub late_speed_sph: f64,
    /// The delay s (in T, 0..=1) that brings the run closest to the data: Z_sph(T - s)
    /// against Z(T), with the run's front at rest before its start.
    pub best_shift: f64,
    /// The front's RMS relative error at that delay.
    pub rms_at_best_shift: f64,
}

/// Where the front's late speed is fitted: the surge past the column's collapse.
pub const LATE_FROM: f64 = 2.0;

/// Least-squares slope of the points `(x, y)`.
fn slope(points: impl Iterator<Item = (f64, f64)> + Clone) -> f64 {
    let n = points.clone().count() as f64;
    let (mx, my) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.fold((0.0, 0.0), |(sxy, sxx), (x, y)| {
        (sxy + (x - mx) * (y - my), sxx + (x - mx) * (x - mx))
    });
    sxy / sxx
}

impl DamBreakResult {
    /// The front's late speeds and its best time shift against Table 2.
    pub fn diagnose_front(&self) -> FrontDiagnosis {
        let series = &self.front_series;
        let reached = series.last().map_or(0.0, |s| s.0);
        let table = || {
            MARTIN_MOYCE_TABLE2
                .iter()
                .skip(1)
                .copied()
                .filter(move |&(t, _)| t <= reached)
        };
        let late_speed_experiment = slope(table().filter(|&(t, _)| t >= LATE_FROM));
        let end = table().next_back().map_or(0.0, |r| r.0);
        let late_speed_sph = slope(
            series
                .iter()
                .copied()
                .filter(|&(t, _)| t >= LATE_FROM && t <= end),
        );
        let z0 = series.first().map_or(1.0, |s| s.1);
        let rms_at = |shift: f64| {
            super::resolution::rms_relative(table().map(|(t, z)| {
                let sph = if t - shift <= 0.0 {
                    z0
                } else {
                    interpolate(series, t - shift)
                };
                (sph, z)
            }))
        };
        // A scan in steps of 0.001 in T: the error is not smooth in the shift (the
        // data are read to 1/9), and 1,001 evaluations cost nothing beside the run.
        let (best_shift, rms_at_best_shift) = (0..=1000)
            .map(|k| {
                let shift = k as f64 * 1e-3;
                (shift, rms_at(shift))
            })
            .fold(
                (0.0, f64::INFINITY),
                |best, c| if c.1 < best.1 { c } else { best },
            );
        FrontDiagnosis {
            late_speed_experiment,
            late_speed_sph,
            best_shift,
            rms_at_best_shift,
        }
    }
}

/// Runs `sim` to its end time, recording the front and the column height every step, and
/// interpolates them (linearly between steps) at the experiment's times.
pub fn run<D: BodyDim>(sim: &mut Simulation<D>, column: Column) -> Result<DamBreakResult> {
    let end = sim.config.time.end;
    let mut front = vec![(sim.time, column.front(sim) / column.a)];
    let mut height = vec![(sim.time, column.height_at_wall(sim) / (2.0 * column.a))];
    while sim.time < end - 0.5 * sim.dt() {
        sim.step()?;
        front.push((sim.time, column.front(sim) / column.a));
        height.push((sim.time, column.height_at_wall(sim) / (2.0 * column.a)));
    }
    let at = |table: &[(f64, f64)], time_scale: f64, series: &[(f64, f64)]| {
        table
            .iter()
            .skip(1)
            .filter(|&&(t, _)| t / time_scale <= sim.time)
            .map(|&(t_nondim, experiment)| Sample {
                t_nondim,
                experiment,
                sph: interpolate(series, t_nondim / time_scale),
            })
            .collect()
    };
    let front_scale = (2.0 * column.g / column.a).sqrt();
    Ok(DamBreakResult {
        front: at(MARTIN_MOYCE_TABLE2, front_scale, &front),
        height: at(MARTIN_MOYCE_TABLE6, (column.g / column.a).sqrt(), &height),
        front_series: front.iter().map(|&(t, z)| (t * front_scale, z)).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pysph_fronts_read_and_travel() {
        for per_a in [12.5, 25.0, 50.0] {
            let front = pysph_front_2d(per_a).expect("committed");
            assert!(front.len() > 700, "a/{per_a}: {} rows", front.len());
            let last = front.last().unwrap();
            // Run to t = 0.25 s (T = 3.5), the front past Z = 4.
            assert!(last.0 > 3.45 && last.1 > 4.0, "a/{per_a}: {last:?}");
        }
        assert!(pysph_front_2d(40.0).is_none());
        let front = pysph_front_2d(25.0).unwrap();
        assert_eq!(front_difference(&front, &front), 0.0);
        let ahead: Vec<(f64, f64)> = front.iter().map(|&(t, z)| (t, 1.02 * z)).collect();
        assert!((front_difference(&ahead, &front) - 0.02).abs() < 1e-9);
    }

    fn with_front(front_series: Vec<(f64, f64)>) -> DamBreakResult {
        DamBreakResult {
            front: vec![],
            height: vec![],
            front_series,
        }
    }

    #[test]
    fn a_run_that_only_starts_early_matches_the_data_once_delayed() {
        let lead = 0.3;
        let mut series = vec![(0.0, interpolate(MARTIN_MOYCE_TABLE2, lead))];
        series.extend(
            MARTIN_MOYCE_TABLE2
                .iter()
                .filter(|r| r.0 > lead)
                .map(|&(t, z)| (t - lead, z)),
        );
        let d = with_front(series).diagnose_front();
        assert!((d.best_shift - lead).abs() < 2e-3, "{d:?}");
        assert!(d.rms_at_best_shift < 1e-3, "{d:?}");
    }

    #[test]
    fn a_faster_run_keeps_its_larger_late_speed() {
        let series = MARTIN_MOYCE_TABLE2
            .iter()
            .map(|&(t, z)| (t, 1.0 + 1.2 * (z - 1.0)))
            .collect();
        let d = with_front(series).diagnose_front();
        let ratio = d.late_speed_sph / d.late_speed_experiment;
        assert!((ratio - 1.2).abs() < 1e-9, "{d:?}");
        assert!(d.rms_at_best_shift > 0.02, "{d:?}");
    }
}
