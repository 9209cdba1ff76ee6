//! The numerical options beyond the paper (kernel, delta-SPH, Adami walls, shifting) and the
//! named profiles that set them: the board scenes run the robust profile the accuracy front
//! chose and switch to the paper's scheme (and their viscosity) by one setting, every other
//! built-in scene stays on the paper's scheme, and each option does what it is for.

mod common;

use common::scene;
use glam::DVec2;
use surf_env::scene::{builtin_names, BoundaryDensity, Profile};
use surf_env::sph::KernelChoice;
use surf_env::tools::validation::elliptical_drop::run as run_drop;
use surf_env::tools::validation::hydrostatic::layer_profile;
use surf_env::Kind;
use surf_env::{SceneConfig, Simulation, D2};

/// The scenes behind the env ids (but the stable one, whose numerics are its own): the robust
/// profile by default (docs/accuracy.md, docs/surf_ensemble.md).
const ROBUST_SCENES: [&str; 6] = [
    "surf_board_2d",
    "surf_board_3d",
    "surf_board_3d_coarse",
    "sheet_wave_2d",
    "sheet_wave_3d_coarse",
    "sheet_wave_3d_steep",
];

fn assert_paper_scheme(n: &surf_env::scene::NumericsConfig, name: &str) {
    assert_eq!(n.profile, Profile::Paper, "{name}");
    assert_eq!(n.kernel, KernelChoice::CubicSpline, "{name}");
    assert_ne!(n.boundary_density, BoundaryDensity::Adami, "{name}");
    assert_eq!((n.density_diffusion, n.shifting), (0.0, 0.0), "{name}");
}

#[test]
fn the_board_scenes_run_the_robust_profile_and_every_other_scene_the_papers() {
    for name in builtin_names() {
        let n = SceneConfig::load(name).unwrap().numerics;
        if ROBUST_SCENES.contains(&name) {
            assert_eq!(n.profile, Profile::Robust, "{name}");
            assert_eq!(n, scene(name, &["numerics.profile=\"robust\""]).numerics);
            assert_eq!(n.artificial_viscosity, 0.0, "{name}: robust is inviscid");
        } else {
            assert_paper_scheme(&n, name);
        }
    }
}

#[test]
fn the_paper_profile_of_a_board_scene_is_the_papers_scheme_with_the_scenes_viscosity() {
    for name in ROBUST_SCENES {
        let n = scene(name, &["numerics.profile=\"paper\""]).numerics;
        assert_paper_scheme(&n, name);
        assert_eq!(n.artificial_viscosity, 0.03, "{name}");
        let inviscid = scene(
            name,
            &[
                "numerics.profile=\"paper\"",
                "numerics.artificial_viscosity=0",
            ],
        );
        assert_eq!(inviscid.numerics.artificial_viscosity, 0.0, "{name}");
    }
}

#[test]
fn a_profile_is_overridden_by_the_keys_a_scene_sets() {
    let n = scene(
        "dam_break_2d",
        &["numerics.profile=\"robust\"", "numerics.shifting=2.0"],
    )
    .numerics;
    assert_eq!(n.kernel, KernelChoice::WendlandC2);
    assert_eq!(n.boundary_density, BoundaryDensity::Adami);
    assert_eq!((n.density_diffusion, n.shifting), (0.1, 2.0));
    let shown = scene("dam_break_2d", &["numerics.profile=\"robust\""]).to_toml();
    assert!(shown.contains("kernel = \"wendland_c2\""), "{shown}");
    assert!(shown.contains("density_diffusion = 0.1"), "{shown}");
}

/// The hydrostatic tank without gravity (still water), its middle point 1 % denser: the
/// density variance of the fluid after 400 steps.
fn bump(delta: f64) -> f64 {
    let delta = format!("numerics.density_diffusion={delta}");
    let overrides = ["time.gravity=[0.0, 0.0]", "time.gravity_ramp=0.0", &delta];
    let mut sim = Simulation::<D2>::new(scene("hydrostatic_2d", &overrides)).unwrap();
    let p = &sim.particles;
    let middle = (0..p.len())
        .min_by(|&i, &j| {
            let d = |k: usize| (p.pos[k] - DVec2::new(0.2, 0.15)).length();
            d(i).total_cmp(&d(j))
        })
        .unwrap();
    sim.particles.rho[middle] *= 1.01;
    for _ in 0..400 {
        sim.step().unwrap();
    }
    let p = &sim.particles;
    let fluid: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| p.rho[i])
        .collect();
    let mean = fluid.iter().sum::<f64>() / fluid.len() as f64;
    fluid.iter().map(|r| (r - mean).powi(2)).sum::<f64>()
}

#[test]
fn density_diffusion_damps_a_density_bump_that_the_paper_scheme_keeps() {
    let (paper, diffused) = (bump(0.0), bump(0.1));
    assert!(
        diffused < 0.1 * paper,
        "density variance after 400 steps: {diffused:.3e} with delta = 0.1, {paper:.3e} without"
    );
}

#[test]
fn adami_walls_carry_the_hydrostatic_pressure_of_the_water_above_them() {
    let mut config = scene(
        "hydrostatic_2d",
        &[
            "time.gravity_ramp=0.0",
            "numerics.boundary_density=\"adami\"",
        ],
    );
    config.fluid_blocks[0].hydrostatic = true;
    let mut sim = Simulation::<D2>::new(config).unwrap();
    sim.step().unwrap();
    let p = &sim.particles;
    // The first wall layer sits half a spacing below the bed, 0.305 m under the surface.
    let expected = 1000.0 * 9.81 * 0.305;
    let first_layer: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Wall && p.pos[i].y > -0.01)
        .map(|i| sim.pressure(i))
        .collect();
    assert!(!first_layer.is_empty());
    for pw in first_layer {
        assert!(
            (pw / expected - 1.0).abs() < 0.02,
            "wall pressure {pw} against {expected}"
        );
    }
}

#[test]
fn the_robust_profile_holds_the_pressure_next_to_the_wall_where_the_paper_is_far_off() {
    let wall_bin_error = |profile: &str| {
        let mut sim = Simulation::<D2>::new(scene(
            "hydrostatic_2d",
            &[&format!("numerics.profile=\"{profile}\"")],
        ))
        .unwrap();
        // the fluid layer on the wall, against the weight of the water above it
        let r = layer_profile(&mut sim, 1, 0.0, 0.3, 9.81, 0.6, 1.0).unwrap();
        r.layers[0].relative_error()
    };
    let (paper, robust) = (wall_bin_error("paper"), wall_bin_error("robust"));
    assert!(paper > 0.5, "paper's wall layer {paper}");
    assert!(robust < 0.03, "robust wall layer {robust}");
}

/// The drop at R / 20 (the coarse case of tests/elliptical_drop.rs): its larger semi-axis error.
fn drop_error(profile: &str) -> f64 {
    let profile = format!("numerics.profile=\"{profile}\"");
    let overrides = [
        profile.as_str(),
        "fluid.spacing=0.05",
        "fluid.h=0.1",
        "time.dt=1e-5",
    ];
    let mut sim = Simulation::<D2>::new(scene("elliptical_drop_2d", &overrides)).unwrap();
    let clock = std::time::Instant::now();
    let r = run_drop(&mut sim, 100.0, 1.0, 0.0076).unwrap();
    let error = r.measured.relative_error(r.exact);
    println!(
        "{profile}: semi-axes {:?} vs exact {:?}: {:.2} %, {:.2} s",
        r.measured,
        r.exact,
        100.0 * error,
        clock.elapsed().as_secs_f64()
    );
    error
}

#[test]
fn the_robust_profile_follows_the_elliptical_drop() {
    let error = drop_error("robust");
    assert!(error < 0.02, "robust drop error {error}");
}
