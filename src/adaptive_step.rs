//! The adaptive time step (`[time.adaptive]`, not the paper's: its tau is fixed): the CFL
//! criterion on the fastest fluid point and the force criterion on the largest acceleration
//! (Monaghan 1989, 1992), bounded above by the scene's `dt`.

use crate::dim::{Dim, Vector};
use crate::particles::{Kind, Particles};
use crate::scene::AdaptiveStep;
use rayon::prelude::*;

/// min(dt_max, cfl h / (c + max|u|), force sqrt(h / max|a|)) over the fluid points, with u(t)
/// and a = du/dt(t). A max-reduction: the same on any number of threads.
pub fn adapted_dt<D: Dim>(
    p: &Particles<D>,
    acc: &[D::V],
    criteria: AdaptiveStep,
    h: f64,
    speed_of_sound: f64,
    dt_max: f64,
) -> f64 {
    let (speed2, acc2) = (0..p.len())
        .into_par_iter()
        .with_min_len(4096)
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (p.vel[i].length_squared(), acc[i].length_squared()))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let cfl = criteria.cfl * h / (speed_of_sound + speed2.sqrt());
    let force = if acc2 > 0.0 {
        criteria.force * (h / acc2.sqrt()).sqrt()
    } else {
        f64::INFINITY
    };
    dt_max.min(cfl).min(force)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use glam::DVec2;

    fn fluid(vel: &[DVec2]) -> Particles<D2> {
        let mut p = Particles::<D2>::default();
        for &v in vel {
            p.push(Kind::Fluid, DVec2::ZERO, v, 1000.0, 1.0, 0);
        }
        p
    }

    #[test]
    fn the_step_is_the_tightest_criterion() {
        let c = AdaptiveStep {
            cfl: 0.25,
            force: 0.25,
        };
        let p = fluid(&[DVec2::new(3.0, 4.0), DVec2::ZERO]);
        // at rest but for one point at 5 m/s, no acceleration: the CFL limit 0.25 h / (c + 5)
        let quiet = adapted_dt(&p, &[DVec2::ZERO; 2], c, 0.01, 15.0, 1.0);
        assert!((quiet - 0.25 * 0.01 / 20.0).abs() < 1e-15, "{quiet}");
        // a large acceleration: 0.25 sqrt(h / |a|)
        let hard = adapted_dt(&p, &[DVec2::ZERO, DVec2::new(0.0, 1e6)], c, 0.01, 15.0, 1.0);
        assert!(
            (hard - 0.25 * (0.01f64 / 1e6).sqrt()).abs() < 1e-15,
            "{hard}"
        );
        // the scene's dt caps it
        assert_eq!(adapted_dt(&p, &[DVec2::ZERO; 2], c, 0.01, 15.0, 1e-5), 1e-5);
    }

    #[test]
    fn walls_do_not_limit_the_step() {
        let c = AdaptiveStep {
            cfl: 0.25,
            force: 0.25,
        };
        let mut p = fluid(&[DVec2::ZERO]);
        p.push(
            Kind::Wall,
            DVec2::ZERO,
            DVec2::new(100.0, 0.0),
            1000.0,
            1.0,
            0,
        );
        let dt = adapted_dt(&p, &[DVec2::ZERO, DVec2::new(1e9, 0.0)], c, 0.01, 15.0, 1.0);
        assert!((dt - 0.25 * 0.01 / 15.0).abs() < 1e-15);
    }
}
