//! A floating box (2D, the y-z slice) against linear hydrostatics: its draft (Archimedes), the
//! metacentric height GM = KB + BM - KG, and the natural periods of small heave and roll.
//!
//! For a box B wide (along z) and D high at density ratio s = rho_b / rho0: draft d = s D,
//! KB = d / 2, BM = I_waterplane / V = B^2 / (12 d), KG = D / 2. Small heave: stiffness rho0 g B,
//! mass rho_b B D = rho0 B d, so T_heave = 2 pi sqrt(d / g). Small roll: stiffness m g GM,
//! inertia m (B^2 + D^2) / 12 about G, so T_roll = 2 pi sqrt((B^2 + D^2) / (12 g GM)).
//! Both periods leave out the added mass (heave) and added inertia (roll) of the water that
//! moves with the box: the measured periods are longer (in 2D the heave added mass of a
//! box is of the order of its displaced mass, and grows as the frequency falls).

use crate::dim::D2;
use crate::error::Result;
use crate::particles::Kind;
use crate::sim::Simulation;

/// Linear hydrostatics of a box B wide, D high at density ratio s.
#[derive(Clone, Copy, Debug)]
pub struct LinearHydrostatics {
    pub draft: f64,
    pub kb: f64,
    pub bm: f64,
    pub kg: f64,
    /// GM = KB + BM - KG: > 0 stable in roll.
    pub gm: f64,
    pub heave_period: f64,
    /// NaN when GM <= 0 (no restoring moment: the box heels over).
    pub roll_period: f64,
}

impl LinearHydrostatics {
    pub fn of(width: f64, height: f64, ratio: f64, g: f64) -> Self {
        let draft = ratio * height;
        let (kb, bm, kg) = (0.5 * draft, width * width / (12.0 * draft), 0.5 * height);
        let gm = kb + bm - kg;
        let tau = std::f64::consts::TAU;
        LinearHydrostatics {
            draft,
            kb,
            bm,
            kg,
            gm,
            heave_period: tau * (draft / g).sqrt(),
            roll_period: match gm > 0.0 {
                true => tau * ((width * width + height * height) / (12.0 * g * gm)).sqrt(),
                false => f64::NAN,
            },
        }
    }
}

/// The far-field water surface of a 2D y-z scene with a body at `body_z` and half-length
/// `half_length`: the mean over columns one spacing wide, wholly farther than 3 spacings from the
/// body's ends, of the highest fluid point plus half a spacing (the fluid's edge), without the
/// columns that lost their surface points ([`surface_of_columns`]).
///
/// A column is taken whole or not at all: one cut by the 3-spacing limit held only the points of
/// a strip of it, at times one or two points from deep in the water (seen in the thin board's
/// draft series: 1 point 44 mm above the bed where the surface stood at 198 mm).
pub fn far_field_surface(sim: &Simulation<D2>, body_z: f64, half_length: f64) -> f64 {
    let spacing = sim.config.fluid.spacing;
    let p = &sim.particles;
    let fluid = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (p.pos[i].x, p.pos[i].y));
    surface_of_columns(
        &far_columns(fluid, spacing, body_z, half_length + 3.0 * spacing),
        spacing,
    )
}

/// The highest `y` of the points `(y, z)` in each column `[k dx, (k + 1) dx)` of z that lies
/// wholly farther than `reach` from `body_z`, by column index k.
fn far_columns(
    points: impl Iterator<Item = (f64, f64)>,
    dx: f64,
    body_z: f64,
    reach: f64,
) -> std::collections::BTreeMap<i64, f64> {
    let mut columns: std::collections::BTreeMap<i64, f64> = Default::default();
    for (y, z) in points {
        let k = (z / dx).floor();
        let (near_edge, far_edge) = (k * dx - body_z, (k + 1.0) * dx - body_z);
        // The column's nearer edge: both edges on one side of the body.
        let near = match (near_edge > 0.0, far_edge > 0.0) {
            (true, true) => near_edge,
            (false, false) => -far_edge,
            _ => 0.0,
        };
        if near >= reach {
            let top = columns.entry(k as i64).or_insert(f64::MIN);
            *top = top.max(y);
        }
    }
    columns
}

/// The surface from the highest fluid point of each column (`tops`, by column index): their
/// mean plus half a spacing, leaving out every column whose top lies more than half a spacing
/// under the median of the columns within two of it. The points are not on a lattice, so a
/// column one spacing wide now and then holds no point of the surface layer and reports one of
/// the layer under it: about a spacing low, where the surface between neighbouring columns
/// differs by a small part of one. Such columns pulled the mean of the thin board's 36 columns
/// down by about 2 mm while they lasted (docs/validation.md).
pub fn surface_of_columns(tops: &std::collections::BTreeMap<i64, f64>, spacing: f64) -> f64 {
    let columns: Vec<(i64, f64)> = tops.iter().map(|(&k, &top)| (k, top)).collect();
    let (mut sum, mut kept) = (0.0, 0usize);
    let mut near = Vec::with_capacity(5);
    for (c, &(k, top)) in columns.iter().enumerate() {
        near.clear();
        let around = &columns[c.saturating_sub(2)..(c + 3).min(columns.len())];
        near.extend(
            around
                .iter()
                .filter(|&&(l, _)| (l - k).abs() <= 2)
                .map(|&(_, t)| t),
        );
        near.sort_by(f64::total_cmp);
        if top >= near[near.len() / 2] - 0.5 * spacing {
            sum += top;
            kept += 1;
        }
    }
    sum / kept as f64 + 0.5 * spacing
}

/// What a run of the box measured.
#[derive(Clone, Debug)]
pub struct FloatingBoxResult {
    /// The mean draft (far-field surface minus the box's bottom) over whole heave periods of
    /// the last half of the run ([`whole_period_mean`]).
    pub draft: f64,
    /// Half the peak-to-peak draft over the last of those periods: the heave not yet damped.
    pub residual_heave: f64,
    /// The mean period of the heave oscillation after the release, from the upward crossings of
    /// the bottom's late mean height over the cycles above noise ([`heave_cycles`]); NaN with
    /// fewer than two such crossings: the heave died into the noise, or never rose above it,
    /// and no period is read (once it has died, crossings of the noise gave a thin board 0.124
    /// s, below the 0.201 s that even no added mass allows).
    pub heave_period: f64,
    /// The heave crossings counted.
    pub heave_crossings: usize,
    /// The noise of the bottom's height ([`heave_cycles`]), m.
    pub heave_noise: f64,
    /// The largest |inclination| after the release (rad).
    pub max_roll: f64,
    /// The inclination at the end (rad).
    pub final_roll: f64,
}

/// Half the peak-to-peak of `v`.
fn half_range(v: &[f64]) -> f64 {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    0.5 * (hi - lo)
}

/// The indices where `values` rise to `level` or above, each counted once the values have been
/// below `level - band` since the last (a hysteresis, so that noise near the level makes none).
fn upward_crossings(values: &[f64], level: f64, band: f64) -> Vec<usize> {
    let mut armed = false;
    let mut ups = vec![];
    for (k, &v) in values.iter().enumerate() {
        if v < level - band {
            armed = true;
        } else if armed && v >= level {
            ups.push(k);
            armed = false;
        }
    }
    ups
}

/// The mean of a decaying oscillation `values` over whole periods of their last `late` values,
/// so that a heave not yet damped does not bias it (over 1.2 s of the thin board's 0.52 s heave
/// of +-3 mm the plain mean was 0.44 mm off; the box's +-22 mm heave of 0.77 s fills less than
/// two periods of its window). A period runs from one upward crossing of the late values' mean
/// to the next; a crossing counts once the values have been below the mean by a tenth of their
/// half range, so that noise near the mean makes none. With fewer than two crossings among the
/// late values, the last whole period of all the values is taken; with none, the plain mean of
/// the late values. Also half the peak-to-peak over the last period taken: the heave left.
pub fn whole_period_mean(values: &[f64], late: usize) -> (f64, f64) {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let tail = &values[values.len() - late.min(values.len())..];
    if tail.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (level, band) = (mean(tail), 0.1 * half_range(tail));
    let ups = upward_crossings(values, level, band);
    let first_late = values.len() - tail.len();
    let in_tail: Vec<usize> = ups.iter().copied().filter(|&k| k >= first_late).collect();
    let (from, to, last) = match (&in_tail[..], &ups[..]) {
        ([first, .., before, end], _) => (*first, *end, *before),
        (_, [.., before, end]) => (*before, *end, *before),
        _ => return (level, half_range(tail)),
    };
    (mean(&values[from..to]), half_range(&values[last..to]))
}

/// The upward crossings of `level` by `values` (sample indices) over the cycles of an
/// oscillation that stand above its noise, and that noise.
///
/// The noise is sigma of the sample-to-sample jitter, the RMS of the differences over sqrt 2
/// (a smooth heave sampled finely changes little from one sample to the next; white noise of
/// sigma changes by sqrt 2 sigma). A crossing counts once the values have been below `level`
/// by 3 sigma (so that jitter near the level makes none); the crossings are taken from the
/// first one for as long as each cycle's half range exceeds 3 sigma, and stop at the first
/// cycle that does not: from there on the heave has died into the noise.
pub fn heave_cycles(values: &[f64], level: f64) -> (Vec<usize>, f64) {
    if values.len() < 2 {
        return (vec![], f64::NAN);
    }
    let diffs2: f64 = values.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    let sigma = (diffs2 / (values.len() - 1) as f64 / 2.0).sqrt();
    let band = 3.0 * sigma;
    let mut ups = upward_crossings(values, level, band);
    let above = ups
        .windows(2)
        .take_while(|w| half_range(&values[w[0]..w[1]]) > band)
        .count();
    ups.truncate(if above == 0 { 0 } else { above + 1 });
    (ups, sigma)
}

/// One sample of a floating run.
#[derive(Clone, Copy, Debug)]
pub struct FloatingSample {
    pub time: f64,
    /// The body's underside height.
    pub underside: f64,
    /// The far-field surface ([`far_field_surface`]).
    pub surface: f64,
    /// The inclination (rad).
    pub inclination: f64,
}

/// Runs the box scene `sim` (a board without control, released at `board.release_time`) to its
/// end, sampling every 10 steps after the release (the far-field surface costs a pass over the
/// points).
pub fn run(sim: &mut Simulation<D2>) -> Result<FloatingBoxResult> {
    run_with_series(sim).map(|(result, _)| result)
}

/// [`run`], also returning its samples.
pub fn run_with_series(
    sim: &mut Simulation<D2>,
) -> Result<(FloatingBoxResult, Vec<FloatingSample>)> {
    let board = sim
        .config
        .board
        .clone()
        .expect("a floating-box scene has a board");
    let (half_height, half_length) = (0.5 * board.size[0], 0.5 * board.size[1]);
    let (release, end) = (board.release_time, sim.config.time.end);
    let mut series: Vec<FloatingSample> = Vec::new();
    while sim.time < end - 0.5 * sim.dt() {
        sim.step()?;
        if sim.time <= release || !sim.step.is_multiple_of(10) {
            continue;
        }
        let b = sim.board.as_ref().expect("board");
        let underside = b.body_position_y() - half_height;
        let surface = far_field_surface(sim, b.z(), half_length);
        series.push(FloatingSample {
            time: sim.time,
            underside,
            surface,
            inclination: b.body.inclination_angle(),
        });
    }
    let late = &series[series.len() / 2..];
    let drafts: Vec<f64> = series.iter().map(|s| s.surface - s.underside).collect();
    let (draft, residual_heave) = whole_period_mean(&drafts, late.len());
    let mean_bottom = late.iter().map(|s| s.underside).sum::<f64>() / late.len() as f64;
    let undersides: Vec<f64> = series.iter().map(|s| s.underside).collect();
    let (crossings, heave_noise) = heave_cycles(&undersides, mean_bottom);
    let crossings: Vec<f64> = crossings.iter().map(|&k| series[k].time).collect();
    let heave_period = match crossings.len() {
        0 | 1 => f64::NAN,
        n => (crossings[n - 1] - crossings[0]) / (n - 1) as f64,
    };
    let result = FloatingBoxResult {
        draft,
        residual_heave,
        heave_period,
        heave_crossings: crossings.len(),
        heave_noise,
        max_roll: series
            .iter()
            .map(|s| s.inclination.abs())
            .fold(0.0, f64::max),
        final_roll: series.last().map_or(0.0, |s| s.inclination),
    };
    Ok((result, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_whole_columns_beyond_the_reach_are_read() {
        let dx = 0.01;
        // The body at z = 0.0013, reach 0.2: columns from z = 0.21 (k = 21) up and from
        // z = -0.20 (k = -21) down. A point deep in a cut column (k = 20: [0.20, 0.21), 0.1987
        // from the body at its near edge; k = -20 alike) must not be read.
        let points = [
            (0.198, 0.215),
            (0.044, 0.2015),
            (0.197, -0.205),
            (0.051, -0.195),
        ];
        let cols = far_columns(points.into_iter(), dx, 0.0013, 0.2);
        assert_eq!(
            cols.keys().copied().collect::<Vec<_>>(),
            vec![-21, 21],
            "{cols:?}"
        );
        assert_eq!(cols[&21], 0.198);
    }

    #[test]
    fn columns_that_lost_their_surface_points_are_left_out() {
        let dx = 0.005;
        // A sloping surface (0.05 per spacing: 1:20) with a jitter of a tenth of a spacing.
        let surface = |k: i64| 0.1 + 0.05 * dx * k as f64 + 0.1 * dx * ((k * 7) % 3 - 1) as f64;
        let tops: std::collections::BTreeMap<i64, f64> = (0..36).map(|k| (k, surface(k))).collect();
        let plain = tops.values().sum::<f64>() / 36.0 + 0.5 * dx;
        assert_eq!(surface_of_columns(&tops, dx), plain, "nothing to leave out");
        // Three columns (two of them side by side) report the layer under the surface.
        let mut dipped = tops.clone();
        for k in [5, 20, 21] {
            *dipped.get_mut(&k).unwrap() -= dx;
        }
        let kept: Vec<f64> = tops
            .iter()
            .filter(|(k, _)| ![5, 20, 21].contains(*k))
            .map(|(_, &t)| t)
            .collect();
        let expected = kept.iter().sum::<f64>() / kept.len() as f64 + 0.5 * dx;
        assert!((surface_of_columns(&dipped, dx) - expected).abs() < 1e-15);
        // The plain mean of the dipped columns is off by a twelfth of a spacing.
        let plain_dipped = dipped.values().sum::<f64>() / 36.0 + 0.5 * dx;
        assert!((plain_dipped - plain).abs() > 0.08 * dx);
    }

    #[test]
    fn the_heave_period_is_read_over_the_cycles_above_noise_only() {
        // A heave of period 100 samples decaying by e every 150 samples, on jitter of 0.01.
        let jitter = |k: usize| 0.01 * if (k * 7919) % 13 < 6 { 1.0 } else { -1.0 };
        let heave = |k: usize| {
            let t = k as f64;
            (-t / 150.0).exp() * (std::f64::consts::TAU * t / 100.0).sin()
        };
        let v: Vec<f64> = (0..2000).map(|k| heave(k) + jitter(k)).collect();
        let (ups, sigma) = heave_cycles(&v, 0.0);
        assert!(sigma > 0.005 && sigma < 0.02, "{sigma}");
        // The cycles stand above 3 sigma up to about t = 150 ln(1 / 0.045) = 465.
        assert!(ups.len() >= 3 && ups.len() <= 6, "{ups:?}");
        let period = (ups[ups.len() - 1] - ups[0]) as f64 / (ups.len() - 1) as f64;
        assert!((period - 100.0).abs() < 3.0, "{period}");
        // Jitter alone has no cycle above its noise: no period is read.
        let noise: Vec<f64> = (0..2000).map(jitter).collect();
        assert!(heave_cycles(&noise, 0.0).0.len() < 2);
    }

    #[test]
    fn the_whole_period_mean_removes_an_undamped_oscillation() {
        // 2 + sin over 2.6 periods: the plain mean is off by about 0.06, the whole-period
        // mean by the sampling only.
        let v: Vec<f64> = (0..2600)
            .map(|k| 2.0 + (2.0 * std::f64::consts::PI * k as f64 / 1000.0 + 0.3).sin())
            .collect();
        let plain = v.iter().sum::<f64>() / v.len() as f64;
        let (whole, amplitude) = whole_period_mean(&v, v.len());
        assert!((plain - 2.0).abs() > 0.03, "{plain}");
        assert!((whole - 2.0).abs() < 1e-3, "{whole}");
        assert!((amplitude - 1.0).abs() < 1e-3, "{amplitude}");
        // Noise at the mean makes no crossing: a jitter of 1 % riding on the wave.
        let noisy: Vec<f64> = v
            .iter()
            .enumerate()
            .map(|(k, x)| x + if k % 2 == 0 { 0.01 } else { -0.01 })
            .collect();
        assert!((whole_period_mean(&noisy, v.len()).0 - 2.0).abs() < 2e-3);
        // Less than two periods in the late values: the last whole period of all of them.
        let (tail_only, _) = whole_period_mean(&v, 1500);
        assert!((tail_only - 2.0).abs() < 1e-3, "{tail_only}");
        assert_eq!(whole_period_mean(&[1.0, 3.0], 2).0, 2.0);
    }

    #[test]
    fn a_square_at_half_density_is_unstable_and_a_wide_box_is_not() {
        // A square of side b at s = 0.5: GM = b/4 + b/6 - b/2 = -b/12 (it floats corner down).
        let square = LinearHydrostatics::of(0.1, 0.1, 0.5, 9.81);
        assert!((square.gm + 0.1 / 12.0).abs() < 1e-12 && square.roll_period.is_nan());
        let wide = LinearHydrostatics::of(0.2, 0.1, 0.5, 9.81);
        assert!((wide.gm - (0.025 + 0.04 / 0.6 - 0.05)).abs() < 1e-12);
        assert!((wide.heave_period - 0.4486).abs() < 1e-3, "{wide:?}");
    }
}
