//! The solver against its references: hydrostatic pressure by fluid layer and on the wall, the
//! Martin & Moyce dam break (front and column height at the fluid's edge), a floating box.
//! Figures are printed (run with --nocapture); `surf-sim validate` writes them as CSV at three
//! resolutions (docs/validation.md).

mod common;

use common::scene;
use surf_env::tools::validation::resolution::at_spacing;
use surf_env::tools::validation::{dam_break, floating_box, hydrostatic, limits};
use surf_env::{Simulation, D2, D3};

/// Fluid layers (counted from the wall) lying wholly more than one kernel support (2h) below the
/// initial surface (the layer's top, depth - dx/2, beyond 2h: the kernel misses no neighbours
/// above) and at least two supports (4h) above the wall must match the weight of the water above them to
/// 5 %. Nearer the wall the paper's zero-pressure wall points make the first fluid layers carry
/// more (`the_first_layer_and_the_wall_read_high_at_every_resolution`).
fn check_profile(name: &str, bins: &[hydrostatic::PressureBin], surface: f64, dx: f64, h: f64) {
    println!("{name}: layer, depth, p_sph, weight above, rel. error");
    let mut checked = 0;
    for b in bins {
        let interior = b.depth - 0.5 * dx > 2.0 * h && b.depth < surface - 4.0 * h;
        println!(
            "  {:3} {:.4} {:10.2} {:10.2} {:6.2}%{}",
            b.layer,
            b.depth,
            b.mean_pressure,
            b.expected,
            100.0 * b.relative_error(),
            if interior { "" } else { "  (not asserted)" }
        );
        if interior {
            checked += 1;
            assert!(
                b.relative_error() < limits::HYDROSTATIC_INTERIOR_ERROR,
                "{name}: depth {:.4}: {:.2}% off",
                b.depth,
                100.0 * b.relative_error()
            );
        }
    }
    assert!(
        checked >= limits::HYDROSTATIC_MIN_INTERIOR_LAYERS,
        "{name}: only {checked} interior bins"
    );
}

/// The averaged layers of a hydrostatic scene (the tank's bed at y = 0).
fn layers_2d(cfg: surf_env::SceneConfig) -> hydrostatic::HydrostaticResult {
    let surface = cfg.fluid_blocks[0].max[1];
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    hydrostatic::layer_profile(&mut sim, 1, 0.0, surface, 9.81, 0.6, 1.0).unwrap()
}

#[test]
fn hydrostatic_pressure_2d_matches_rho0_g_depth() {
    let cfg = scene("hydrostatic_2d", &[]);
    let (surface, dx, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.spacing, cfg.fluid.h);
    check_profile("hydrostatic_2d", &layers_2d(cfg).layers, surface, dx, h);
}

#[test]
fn hydrostatic_pressure_3d_matches_rho0_g_depth() {
    let cfg = scene("hydrostatic_3d", &[]);
    let (surface, dx, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.spacing, cfg.fluid.h);
    let mut sim = Simulation::<D3>::new(cfg).unwrap();
    let r = hydrostatic::layer_profile(&mut sim, 1, 0.0, surface, 9.81, 0.6, 1.0).unwrap();
    check_profile("hydrostatic_3d", &r.layers, surface, dx, h);
}

/// Today's behaviour, recorded: the paper's walls hold rho0 (zero pressure), so the first
/// fluid layer carries the wall's share and reads more than twice the weight above it, and
/// the pressure a probe interpolates on the wall's face reads +80-90 % over rho0 g H, at
/// dx 0.02 and 0.01 alike (and 0.005 in `surf-sim validate`): the error does not fall with
/// resolution. The cause is the wall treatment of the paper, not the resolution. The bounds sit
/// well inside the effect (first layer +118 % and +136 %, wall +83 % and +89 % measured).
#[test]
fn the_first_layer_and_the_wall_read_high_at_every_resolution() {
    let base = scene("hydrostatic_2d", &[]);
    let mut first = vec![];
    for dx in [0.02, 0.01] {
        let r = layers_2d(at_spacing(&base, dx).unwrap());
        let (layer, wall) = (r.layers[0].signed_error(), r.wall_error());
        println!(
            "dx {dx}: first layer {:+.1} %, wall probe {:+.1} %",
            100.0 * layer,
            100.0 * wall
        );
        assert!((1.0..1.6).contains(&layer), "dx {dx}: first layer {layer}");
        assert!((0.7..1.0).contains(&wall), "dx {dx}: wall probe {wall}");
        first.push(layer);
    }
    assert!(
        first[1] > 0.8 * first[0],
        "the first layer's error does not converge: {first:?}"
    );
}

/// The front against Martin & Moyce, judged as docs/validation.md decides: every scheme's front
/// converges about 13.5 % ahead of the data, a start the experiment's release sets, so the raw
/// RMS is printed, not judged. Judged: the late speed dZ/dT (T >= 2) within 5 % of the data's,
/// the shape once delayed by its one best shift within 3 % RMS, and the front travelling.
/// The front is measured at the fluid's edge (the last point's centre plus dx / 2).
fn check_front(name: &str, r: &dam_break::DamBreakResult) {
    println!("{name}: T, Z_MM, Z_SPH, rel. error");
    for s in &r.front {
        println!(
            "  {:.2} {:.3} {:.3} {:+.2}%",
            s.t_nondim,
            s.experiment,
            s.sph,
            100.0 * s.relative_error()
        );
    }
    let raw = surf_env::tools::validation::resolution::rms_relative(
        r.front.iter().map(|s| (s.sph, s.experiment)),
    );
    let d = r.diagnose_front();
    let late = d.late_speed_sph / d.late_speed_experiment - 1.0;
    println!(
        "  raw RMS {:.2}% (reported); late dZ/dT {:.3} vs {:.3} ({:+.1}%); best delay {:.3} in T, RMS once delayed {:.2}%",
        100.0 * raw,
        d.late_speed_sph,
        d.late_speed_experiment,
        100.0 * late,
        d.best_shift,
        100.0 * d.rms_at_best_shift
    );
    assert!(
        late.abs() < limits::FRONT_LATE_SPEED_ERROR,
        "{name}: late front speed {:+.1}% off the data's",
        100.0 * late
    );
    assert!(
        d.rms_at_best_shift < limits::FRONT_SHIFTED_RMS_ERROR,
        "{name}: front RMS once delayed by {:.3}: {:.2}%",
        d.best_shift,
        100.0 * d.rms_at_best_shift
    );
    let last = r.front.last().unwrap();
    assert!(
        last.sph > limits::FRONT_FINAL_Z,
        "{name}: the front must travel: {last:?}"
    );
}

/// The residual column at the back wall (Table 6, tau = t sqrt(g/a) <= 2.45 in the 0.25 s run):
/// 2.25 % RMS in 2D (a/25) and 5.6 % in 3D (a/10) measured.
fn check_height(name: &str, samples: &[dam_break::Sample], max_rms: f64) {
    let rms = surf_env::tools::validation::resolution::rms_relative(
        samples.iter().map(|s| (s.sph, s.experiment)),
    );
    println!(
        "{name}: column height RMS {:.2}% over {} points",
        100.0 * rms,
        samples.len()
    );
    assert!(
        samples.len() >= limits::COLUMN_MIN_SAMPLES,
        "{name}: {} height samples",
        samples.len()
    );
    assert!(rms < max_rms, "{name}: column height RMS error {rms}");
}

#[test]
fn dam_break_2d_front_follows_martin_moyce() {
    let cfg = scene("dam_break_2d", &[]);
    let column = dam_break::Column::of_scene(&cfg);
    let r = dam_break::run(&mut Simulation::<D2>::new(cfg).unwrap(), column).unwrap();
    check_front("dam_break_2d", &r);
    check_height("dam_break_2d", &r.height, limits::COLUMN_RMS_ERROR_2D);
}

/// Code to code: our front against PySPH's stock WCSPH on the same 2D dam break (matched
/// spacing, kernel and sound speed; tests/data/pysph_dam_break_2d_front_a*.csv from
/// benchmarks/pysph/dam_break_2d.sh): within 2 % RMS at a/50, the finest resolution both ran,
/// and closer than at a/25 (measured 2.06 % at a/25, 0.94 % at a/50; about 15 s).
#[test]
fn dam_break_2d_front_agrees_with_pysph_and_closer_when_refined() {
    let base = scene("dam_break_2d", &[]);
    let column = dam_break::Column::of_scene(&base);
    let difference = |per_a: f64| {
        let cfg = at_spacing(&base, column.a / per_a).unwrap();
        let r = dam_break::run(&mut Simulation::<D2>::new(cfg).unwrap(), column).unwrap();
        let pysph = dam_break::pysph_front_2d(per_a).unwrap();
        dam_break::front_difference(&r.front_series, &pysph)
    };
    let (coarse, fine) = (difference(25.0), difference(50.0));
    println!(
        "front against PySPH: RMS difference {:.2} % at a/25, {:.2} % at a/50",
        100.0 * coarse,
        100.0 * fine
    );
    assert!(fine < limits::FRONT_PYSPH_RMS_DIFFERENCE, "a/50: {fine}");
    assert!(fine < coarse, "a/25 {coarse}, a/50 {fine}");
}

#[test]
fn dam_break_3d_front_follows_martin_moyce() {
    let cfg = scene("dam_break_3d", &[]);
    let column = dam_break::Column::of_scene(&cfg);
    let r = dam_break::run(&mut Simulation::<D3>::new(cfg).unwrap(), column).unwrap();
    check_front("dam_break_3d", &r);
    check_height("dam_break_3d", &r.height, limits::COLUMN_RMS_ERROR_3D);
}

/// The paper's zero-pressure walls overload the first fluid layers; dynamic boundaries (not in
/// the paper, `numerics.boundary_density = "dynamic"`) let the wall push back.
#[test]
fn dynamic_boundaries_remove_the_near_wall_overpressure() {
    let near_wall_worst = |overrides: &[&str]| {
        let cfg = scene("hydrostatic_2d", overrides);
        let (surface, h) = (cfg.fluid_blocks[0].max[1], cfg.fluid.h);
        layers_2d(cfg)
            .layers
            .iter()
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

/// A 0.2 x 0.1 m box at rho_b / rho0 = 0.5 dropped from the surface (`floating_box_2d`):
/// linear hydrostatics gives a draft of 50 mm, GM = 41.7 mm (stable) and a heave period of
/// 0.449 s without added mass. Measured at dx 0.02 and 0.01: draft +1.9 % and +1.7 % (against
/// the far-field surface, the mean over whole heave periods), heave period about 0.8 s (the
/// added mass of the water moving with the box, not in the linear figure, lengthens it),
/// |roll| at most 0.07 rad (not excited: the box stays upright). The draft must be within 3 %
/// (1.5 mm) at both: a buoyancy or datum wrong by a spacing misses by 10-20 mm. (Before the
/// far-field surface left out the columns that lost their surface points it read -6.9 % and
/// -3.0 %, and this test asked the error to fall; at +1.9 and +1.7 % it is under what the
/// box's undamped +-20 mm heave over less than two periods lets a run resolve.)
#[test]
fn a_floating_box_settles_at_its_draft_and_stays_upright() {
    let base = scene("floating_box_2d", &[]);
    let linear = floating_box::LinearHydrostatics::of(0.2, 0.1, 0.5, 9.81);
    let mut errors = vec![];
    for dx in [0.02, 0.01] {
        let cfg = at_spacing(&base, dx).unwrap();
        let r = floating_box::run(&mut Simulation::<D2>::new(cfg).unwrap()).unwrap();
        println!("dx {dx}: {r:?} against {linear:?}");
        errors.push((r.draft / linear.draft - 1.0).abs());
        assert!(
            r.heave_period > linear.heave_period
                && r.heave_period < limits::BOX_HEAVE_PERIOD_RATIO * linear.heave_period,
            "dx {dx}: heave period {} against {} without added mass",
            r.heave_period,
            linear.heave_period
        );
        assert!(
            r.max_roll < limits::BOX_MAX_ROLL,
            "dx {dx}: roll {}",
            r.max_roll
        );
    }
    assert!(
        errors.iter().all(|&e| e < limits::BOX_DRAFT_ERROR),
        "draft errors {errors:?} at dx 0.02 and 0.01: more than 3 %"
    );
}
