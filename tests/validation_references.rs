//! The solver against its references: hydrostatic pressure and the Martin & Moyce dam break.
//! Figures are printed (run with --nocapture); `surf-sim validate` writes them as CSV.

mod common;

use common::scene;
use surf_env::validation::{dam_break, hydrostatic};
use surf_env::{Simulation, D2, D3};

/// Bins below the first two surface layers and at least two kernel supports (4h) above the
/// wall must match rho0 g (H - y) to 5 %. Nearer the wall the paper's zero-pressure wall points
/// make the first fluid layers carry more: printed, not asserted.
fn check_profile(name: &str, bins: &[hydrostatic::PressureBin], surface: f64, dx: f64, h: f64) {
    println!("{name}: depth, p_sph, rho0 g d, rel. error");
    let mut checked = 0;
    for b in bins {
        let interior = b.depth > 2.0 * dx && b.depth < surface - 4.0 * h;
        println!(
            "  {:.4} {:10.2} {:10.2} {:6.2}%{}",
            b.depth,
            b.mean_pressure,
            b.expected,
            100.0 * b.relative_error(),
            if interior { "" } else { "  (not asserted)" }
        );
        if interior {
            checked += 1;
            assert!(
                b.relative_error() < 0.05,
                "{name}: depth {:.4}: {:.2}% off",
                b.depth,
                100.0 * b.relative_error()
            );
        }
    }
    assert!(checked >= 5, "{name}: only {checked} interior bins");
}

#[test]
fn hydrostatic_pressure_2d_matches_rho0_g_depth() {
    let cfg = scene("hydrostatic_2d", &[]);
    let (surface, dx, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.spacing, cfg.fluid.h);
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    let bins = hydrostatic::averaged_profile(&mut sim, 1, surface, 9.81, 0.6, 1.0).unwrap();
    check_profile("hydrostatic_2d", &bins, surface, dx, h);
}

#[test]
fn hydrostatic_pressure_3d_matches_rho0_g_depth() {
    let cfg = scene("hydrostatic_3d", &[]);
    let (surface, dx, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.spacing, cfg.fluid.h);
    let mut sim = Simulation::<D3>::new(cfg).unwrap();
    let bins = hydrostatic::averaged_profile(&mut sim, 1, surface, 9.81, 0.6, 1.0).unwrap();
    check_profile("hydrostatic_3d", &bins, surface, dx, h);
}

/// The inviscid scheme runs ahead of the experiment (no friction, no gate): we bound the error
/// curve at what it measures today so that a regression shows, and print it.
fn check_front(name: &str, samples: &[dam_break::FrontSample], max_rms: f64) {
    let mut sum2 = 0.0;
    println!("{name}: T, Z_MM, Z_SPH, rel. error");
    for s in samples {
        let rel = (s.z_sph - s.z_experiment) / s.z_experiment;
        sum2 += rel * rel;
        println!(
            "  {:.2} {:.3} {:.3} {:+.2}%",
            s.t_nondim,
            s.z_experiment,
            s.z_sph,
            100.0 * rel
        );
        assert!(
            rel.abs() < 0.2,
            "{name}: at T = {} the front is {:.1}% off",
            s.t_nondim,
            100.0 * rel
        );
    }
    let rms = (sum2 / samples.len() as f64).sqrt();
    println!("  RMS {:.2}%", 100.0 * rms);
    assert!(rms < max_rms, "{name}: RMS error {rms}");
    let last = samples.last().unwrap();
    assert!(last.z_sph > 3.5, "{name}: the front must travel: {last:?}");
}

#[test]
fn dam_break_2d_front_follows_martin_moyce() {
    let mut sim = Simulation::<D2>::new(scene("dam_break_2d", &[])).unwrap();
    let samples = dam_break::surge_front(&mut sim, 0.1, 9.81, 0, 1, 0.0, 0.0).unwrap();
    check_front("dam_break_2d", &samples, 0.15);
}

#[test]
fn dam_break_3d_front_follows_martin_moyce() {
    let mut sim = Simulation::<D3>::new(scene("dam_break_3d", &[])).unwrap();
    let samples = dam_break::surge_front(&mut sim, 0.1, 9.81, 0, 1, 0.0, 0.0).unwrap();
    check_front("dam_break_3d", &samples, 0.15);
}

/// The paper's zero-pressure walls overload the first fluid layers; dynamic boundaries (not in
/// the paper, `numerics.boundary_density = "dynamic"`) let the wall push back.
#[test]
fn dynamic_boundaries_remove_the_near_wall_overpressure() {
    let near_wall_worst = |overrides: &[&str]| {
        let cfg = scene("hydrostatic_2d", overrides);
        let (surface, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.h);
        let mut sim = Simulation::<D2>::new(cfg).unwrap();
        let bins = hydrostatic::averaged_profile(&mut sim, 1, surface, 9.81, 0.6, 1.0).unwrap();
        bins.iter()
            .filter(|b| b.depth > surface - 4.0 * h && b.depth < surface)
            .map(|b| b.relative_error())
            .fold(0.0, f64::max)
    };
    let reference = near_wall_worst(&[]);
    let dynamic = near_wall_worst(&["numerics.boundary_density=\"dynamic\""]);
    println!(
        "worst near-wall error: reference walls {:.1}%, dynamic walls {:.1}%",
        100.0 * reference,
        100.0 * dynamic
    );
    assert!(
        reference > 0.5,
        "the paper's walls overload the first layer: {reference}"
    );
    assert!(dynamic < 0.1, "dynamic walls: {dynamic}");
}
