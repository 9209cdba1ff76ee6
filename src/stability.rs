//! Blow-up detection: a diverging run stops with the step, the time and the cause.

use crate::boundary::{Bounds, FreeBoundary};
use crate::dim::{Dim, Vector};
use crate::exec::{runs_inline, PER_POINT_TASK};
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// The first problem found, as (point index, cause); None if the state is sound.
///
/// The density bound applies to points with at least `min_neighbours` neighbours
/// (`neighbours(i)`): an isolated droplet of spray has a continuity density with no meaning
/// (two droplets colliding at several m/s reach any error), and it is still checked for
/// non-finite values and for outrunning the kernel, which is where a real divergence shows.
#[allow(clippy::too_many_arguments)]
pub fn find_problem<D: Dim>(
    p: &Particles<D>,
    rho0: f64,
    max_density_error: f64,
    min_neighbours: usize,
    neighbours: &(dyn Fn(usize) -> usize + Sync),
    dt: f64,
    h: f64,
    domain: &FreeBoundary<D>,
) -> Option<(usize, String)> {
    // A cheap screen first: a sound point passes every bound with a margin, and NaN fails each
    // comparison. Only the points it flags (spray with a density error, none in a healthy
    // run of most scenes) get the exact checks below, in index order: the first problem found
    // is the one of the lowest index, as a full scan would give.
    let (h2_screen, dt2) = (0.99 * h * h, dt * dt);
    let n = p.len();
    let screen = Screen::<D> {
        pos: &p.pos[..n],
        vel_half: &p.vel_half[..n],
        rho: &p.rho[..n],
        kind: &p.kind[..n],
        rho0,
        max_density_error,
        h2_screen,
        dt2,
        // Within h/2 of the domain on the non-periodic axes.
        domain: domain.widened(0.5 * h),
    };
    // The exact checks of one flagged fluid point: the cause of the first that fails.
    let exact = |i: usize| -> Option<String> {
        let (x, u, rho) = (p.pos[i], p.vel_half[i], p.rho[i]);
        if !x.is_finite() || !u.is_finite() || !rho.is_finite() {
            return Some(format!(
                "fluid point {i} has a non-finite position, velocity or density"
            ));
        }
        let err = (rho / rho0 - 1.0).abs();
        if err > max_density_error && neighbours(i) >= min_neighbours {
            return Some(format!(
                "fluid point {i} at {x:?} has |rho/rho0 - 1| = {err:.3} > numerics.max_density_error = {max_density_error} ({} neighbours)",
                neighbours(i)
            ));
        }
        let travel = u.length() * dt;
        if travel > h {
            return Some(format!(
                "fluid point {i} moved {travel:.3e} in one step, more than h = {h}: it outruns the kernel (speed {:.3})",
                u.length()
            ));
        }
        let (dist, open) = domain.outside(x);
        if dist > h && !open {
            return Some(format!(
                "fluid point {i} leaked {dist:.3e} through a closed face of the domain (more than h)"
            ));
        }
        None
    };
    // The first point (lowest index) of `range` that fails: the screen over blocks of points
    // without a branch per point, and only a flagged block (none in a healthy run of most
    // scenes) scanned point by point, the exact checks (rarely reached) called.
    let first_in = |range: std::ops::Range<usize>| {
        let mut start = range.start;
        while start < range.end {
            let block = start..(start + SCREEN_BLOCK).min(range.end);
            start = block.end;
            if !screen.any_flagged(block.clone()) {
                continue;
            }
            for i in block {
                if screen.flags(i) {
                    if let Some(cause) = exact(i) {
                        return Some((i, cause));
                    }
                }
            }
        }
        None
    };
    if runs_inline(n) {
        first_in(0..n)
    } else {
        // Runs of a task's worth of points in parallel, the first failing run's answer kept:
        // the serial answer, without rayon's per-item bookkeeping of a search over points.
        (0..n.div_ceil(PER_POINT_TASK))
            .into_par_iter()
            .find_map_first(|run| {
                let start = run * PER_POINT_TASK;
                first_in(start..(start + PER_POINT_TASK).min(n))
            })
    }
}

/// The screen of [`find_problem`] over the points' columns.
struct Screen<'a, D: Dim> {
    pos: &'a [D::V],
    vel_half: &'a [D::V],
    rho: &'a [f64],
    kind: &'a [Kind],
    rho0: f64,
    max_density_error: f64,
    /// 0.99 h^2 and dt^2: a step's travel squared is checked against the first.
    h2_screen: f64,
    dt2: f64,
    /// The domain's box widened by the margin (unbounded on periodic axes).
    domain: Bounds,
}

/// Points per block of the screen ([`Screen::any_flagged`]).
const SCREEN_BLOCK: usize = 32;

impl<D: Dim> Screen<'_, D> {
    /// Whether any point of `block` is flagged ([`Self::flags`]): a fold over the block's
    /// columns, which the compiler unrolls without a branch per point or bounds checks.
    #[inline(always)]
    fn any_flagged(&self, block: std::ops::Range<usize>) -> bool {
        let (pos, vel) = (&self.pos[block.clone()], &self.vel_half[block.clone()]);
        let (rho, kind) = (&self.rho[block.clone()], &self.kind[block]);
        pos.iter()
            .zip(vel)
            .zip(rho.iter().zip(kind))
            .fold(false, |any, ((&x, &u), (&rho, &kind))| {
                any | self.fails(x, u, rho, kind)
            })
    }

    /// Whether point `i` is fluid and fails a bound: every test evaluated and combined
    /// without short cuts, so no branch per test and point.
    #[inline(always)]
    fn flags(&self, i: usize) -> bool {
        self.fails(self.pos[i], self.vel_half[i], self.rho[i], self.kind[i])
    }

    /// [`Self::flags`] of a point's values.
    #[inline(always)]
    fn fails(&self, x: D::V, u: D::V, rho: f64, kind: Kind) -> bool {
        let err = (rho / self.rho0 - 1.0).abs();
        let travel2 = u.length_squared() * self.dt2;
        let sound = (err <= self.max_density_error)
            & (travel2 <= self.h2_screen)
            & self.domain.contains::<D>(x);
        (kind == Kind::Fluid) & !sound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use glam::DVec2;

    fn domain() -> FreeBoundary<D2> {
        FreeBoundary {
            min: DVec2::ZERO,
            max: DVec2::ONE,
            open: [[false, false], [false, true], [false, false]],
            periodic: [false; 3],
            removal_distance: 0.01,
        }
    }

    /// 50 sound fluid points at rest in the unit box, then `spoil` applied.
    fn check(spoil: impl Fn(&mut Particles<D2>)) -> Option<(usize, String)> {
        check_n(50, &|_| 10, spoil)
    }

    /// `n` sound fluid points at rest in the unit box with `neighbours` each, then `spoil`.
    fn check_n(
        n: usize,
        neighbours: &(dyn Fn(usize) -> usize + Sync),
        spoil: impl Fn(&mut Particles<D2>),
    ) -> Option<(usize, String)> {
        let mut p = Particles::<D2>::default();
        for k in 0..n {
            let x = DVec2::new(0.1 + 0.75 * k as f64 / n as f64, 0.5);
            p.push(Kind::Fluid, x, DVec2::ZERO, 1000.0, 0.1, 0);
        }
        spoil(&mut p);
        for i in 0..p.len() {
            p.vel_half[i] = p.vel[i];
        }
        find_problem(&p, 1000.0, 0.25, 4, neighbours, 1e-3, 0.01, &domain())
    }

    /// Above a task's worth of points the search runs in parallel and still reports the lowest
    /// failing index, skipping flagged points that pass (spray with few neighbours).
    #[test]
    fn a_large_scene_reports_the_lowest_failing_point_on_any_thread_count() {
        let spray = |i: usize| if i < 9000 { 2 } else { 10 };
        let spoil = |p: &mut Particles<D2>| {
            p.rho[100] = 1400.0; // flagged, but 2 neighbours: spray, not a problem
            p.rho[8_995] = 1400.0; // the same, in the failing point's block of the screen
            p.rho[15_000] = f64::NAN;
            p.rho[9_000] = 1300.0;
        };
        for threads in [1, 2, 3] {
            let found = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| check_n(20_000, &spray, spoil));
            let (i, cause) = found.unwrap();
            assert_eq!(i, 9_000, "{threads} threads: {cause}");
            assert!(cause.contains("max_density_error"), "{cause}");
        }
        assert!(check_n(20_000, &spray, |p| p.rho[100] = 1400.0).is_none());
    }

    #[test]
    fn the_screen_passes_sound_states_and_every_problem_reaches_the_exact_check() {
        assert!(check(|_| {}).is_none());
        // the lowest index wins, whatever kinds of problem come later
        let (i, cause) = check(|p| {
            p.rho[30] = f64::NAN;
            p.rho[7] = 1300.0;
        })
        .unwrap();
        assert_eq!(i, 7);
        assert!(cause.contains("max_density_error"), "{cause}");
        let (_, cause) = check(|p| p.vel[3] = DVec2::new(f64::INFINITY, 0.0)).unwrap();
        assert!(cause.contains("non-finite"), "{cause}");
        // 11 m/s x 1 ms = 1.1 h: outruns the kernel; 9.9 m/s does not
        let (_, cause) = check(|p| p.vel[3] = DVec2::new(11.0, 0.0)).unwrap();
        assert!(cause.contains("outruns the kernel"), "{cause}");
        assert!(check(|p| p.vel[3] = DVec2::new(9.9, 0.0)).is_none());
        // 1.2 h below the closed bottom is a leak; 0.8 h below is not, nor 2 h above the open top
        let (_, cause) = check(|p| p.pos[3].y = -0.012).unwrap();
        assert!(cause.contains("leaked"), "{cause}");
        assert!(check(|p| p.pos[3].y = -0.008).is_none());
        assert!(check(|p| p.pos[3].y = 1.02).is_none());
        // walls are not checked
        assert!(check(|p| p.kind[5] = Kind::Wall).is_none());
        assert!(check(|p| {
            p.kind[5] = Kind::Wall;
            p.rho[5] = f64::NAN;
        })
        .is_none());
    }
}
