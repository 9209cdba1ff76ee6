//! Resolution studies: a validation scene at another spacing, and the observed order of
//! convergence of an error measured at several spacings.

use crate::error::Result;
use crate::scene::{Components, SceneConfig};

/// `config` at lattice spacing `dx`: h and the time step scale with the spacing (h/dx and the
/// CFL number kept), the point mass follows (its default, rho0 dx^n), and every wall box that
/// reaches outside the domain is made as thick as the kernel support (2h, whole spacings)
/// outside it, so that a coarser lattice still gives the fluid a full wall.
pub fn at_spacing(config: &SceneConfig, dx: f64) -> Result<SceneConfig> {
    // The scene's own spacing, with walls as thick as its support already, is the scene
    // itself: rebuilding its walls could move their lattice by a rounding step (-0.8 - 0.04
    // is not -0.84), and a chaotic run with it.
    if dx == config.fluid.spacing && walls_cover_support(config) {
        let c = config.clone();
        c.validate()?;
        return Ok(c);
    }
    let mut c = config.clone();
    let ratio = dx / config.fluid.spacing;
    c.fluid.spacing = dx;
    c.fluid.h = config.fluid.h * ratio;
    c.fluid.mass = None;
    c.time.dt = config.time.dt * ratio;
    let thickness = (2.0 * c.fluid.h / dx - 1e-9).ceil() * dx;
    let (lo, hi) = (&config.domain.min, &config.domain.max);
    for wall in &mut c.walls {
        let mut min = wall.min.to_vec();
        let mut max = wall.max.to_vec();
        for a in 0..min.len() {
            if min[a] < lo[a] {
                min[a] = lo[a] - thickness;
            }
            if max[a] > hi[a] {
                max[a] = hi[a] + thickness;
            }
        }
        wall.min = Components::try_from(min).expect("finite");
        wall.max = Components::try_from(max).expect("finite");
    }
    widen_short_periodic_axes(&mut c);
    c.validate()?;
    Ok(c)
}

/// A periodic axis must be at least 6h long: a coarser lattice can leave a thin periodic slab
/// (a planar 3D case) shorter than that. Such an axis is widened to the fewest whole spacings
/// that reach 6h, and every box spanning it (fluid blocks, walls) with it: the flow is uniform
/// along a periodic slab, so its width changes nothing but the point count.
fn widen_short_periodic_axes(c: &mut SceneConfig) {
    let (dx, need) = (c.fluid.spacing, 6.0 * c.fluid.h);
    for a in 0..c.domain.periodic.len() {
        let (lo, hi) = (c.domain.min[a], c.domain.max[a]);
        if !c.domain.periodic[a] || hi - lo >= need {
            continue;
        }
        let widened = lo + (need / dx - 1e-9).ceil() * dx;
        let extend = |max: &mut Components, min: &Components| {
            if min[a] <= lo && max[a] >= hi {
                let mut m = max.to_vec();
                m[a] = widened + (m[a] - hi);
                *max = Components::try_from(m).expect("finite");
            }
        };
        for block in &mut c.fluid_blocks {
            extend(&mut block.max, &block.min);
        }
        for wall in &mut c.walls {
            extend(&mut wall.max, &wall.min);
        }
        let mut m = c.domain.max.to_vec();
        m[a] = widened;
        c.domain.max = Components::try_from(m).expect("finite");
    }
}

/// Whether every wall box reaching outside the domain does so by at least the kernel support
/// 2h on each side it reaches out of.
fn walls_cover_support(config: &SceneConfig) -> bool {
    let support = 2.0 * config.fluid.h * (1.0 - 1e-9);
    let (lo, hi) = (&config.domain.min, &config.domain.max);
    config.walls.iter().all(|wall| {
        (0..wall.min.len()).all(|a| {
            (wall.min[a] >= lo[a] || lo[a] - wall.min[a] >= support)
                && (wall.max[a] <= hi[a] || wall.max[a] - hi[a] >= support)
        })
    })
}

/// The observed order of convergence between successive runs: log(e_coarse / e_fine) /
/// log(dx_coarse / dx_fine), one value per pair of neighbouring spacings (`dx` and `error`
/// in the same order). Negative: the error grew with resolution.
pub fn observed_orders(dx: &[f64], error: &[f64]) -> Vec<f64> {
    dx.windows(2)
        .zip(error.windows(2))
        .map(|(d, e)| (e[0] / e[1]).ln() / (d[0] / d[1]).ln())
        .collect()
}

/// Root mean square of the relative errors (sph - reference) / reference.
pub fn rms_relative(pairs: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    let (sum2, n) = pairs
        .into_iter()
        .fold((0.0, 0usize), |(s, n), (sph, reference)| {
            let rel = (sph - reference) / reference;
            (s + rel * rel, n + 1)
        });
    (sum2 / n.max(1) as f64).sqrt()
}

/// The rows `x,y` of a two-column CSV reference (`tests/data`): its `#` comment lines and its
/// header (or any line that does not read as two numbers) skipped.
pub fn read_series(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let (x, y) = l.split_once(',')?;
            Some((x.trim().parse().ok()?, y.trim().parse().ok()?))
        })
        .collect()
}

/// A time series `(t, value)` (times increasing) at `t`, linear between its samples.
pub fn interpolate(series: &[(f64, f64)], t: f64) -> f64 {
    let k = series
        .partition_point(|s| s.0 < t)
        .clamp(1, series.len() - 1);
    let (a, b) = (series[k - 1], series[k]);
    a.1 + (t - a.0) / (b.0 - a.0).max(f64::MIN_POSITIVE) * (b.1 - a.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_halving_with_the_spacing_is_first_order() {
        let orders = observed_orders(&[0.02, 0.01, 0.005], &[0.4, 0.2, 0.05]);
        assert!((orders[0] - 1.0).abs() < 1e-12 && (orders[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_coarser_planar_3d_scene_gets_a_periodic_slab_of_6h() {
        let base = SceneConfig::load("dam_break_3d").unwrap();
        let coarse = at_spacing(&base, 2.0 * base.fluid.spacing).unwrap();
        let width = coarse.domain.max[2] - coarse.domain.min[2];
        assert!(width >= 6.0 * coarse.fluid.h - 1e-12, "{width}");
        assert!(
            width < 6.0 * coarse.fluid.h + coarse.fluid.spacing,
            "{width}"
        );
        assert_eq!(coarse.fluid_blocks[0].max[2], coarse.domain.max[2]);
        assert!(coarse
            .walls
            .iter()
            .all(|w| w.max[2] == coarse.domain.max[2]));
        // the scene's own spacing is left as it is
        let own = at_spacing(&base, base.fluid.spacing).unwrap();
        assert_eq!(own.domain.max[2], base.domain.max[2]);
    }

    #[test]
    fn a_coarser_scene_gets_walls_as_thick_as_the_support() {
        let base = SceneConfig::load("dam_break_2d").unwrap();
        let coarse = at_spacing(&base, 0.008).unwrap();
        assert_eq!(coarse.fluid.h, base.fluid.h * 2.0);
        // 2h = 0.0208: three layers of 0.008 below the bed and left of the back wall.
        assert!((coarse.walls[0].min[1] + 0.024).abs() < 1e-12);
        assert!((coarse.walls[1].min[0] + 0.024).abs() < 1e-12);
        assert!((coarse.walls[2].max[0] - 0.624).abs() < 1e-12);
        assert_eq!(coarse.walls[1].max[1], base.walls[1].max[1]);
    }
}
