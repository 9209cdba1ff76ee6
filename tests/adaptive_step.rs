//! The adaptive time step (`[time.adaptive]`): every step within the CFL and force criteria,
//! fewer steps than the fixed step at the same criterion, the same dam-break physics, bitwise
//! reproducible across threads and snapshots, and refused where a fixed step is needed.

mod common;

use common::{scene, with_threads};
use surf_env::scene::AdaptiveStep;
use surf_env::sph::adapted_dt;
use surf_env::tools::validation::dam_break::{run, Column};
use surf_env::tools::validation::resolution::{at_spacing, rms_relative};
use surf_env::{SimError, Simulation, D2};

/// The dam break at twice the scene's spacing (a/12.5), with `sets`.
fn coarse_dam_break(sets: &[&str]) -> surf_env::scene::SceneConfig {
    let base = scene("dam_break_2d", sets);
    at_spacing(&base, 2.0 * base.fluid.spacing).unwrap()
}

#[test]
fn every_step_meets_the_criteria_and_the_run_lands_on_its_end() {
    // dt = 1e-3 is 12x the CFL limit: only the criteria bound the step
    let cfg = coarse_dam_break(&["time.adaptive.cfl=0.25", "time.dt=1e-3"]);
    let criteria = cfg.time.adaptive.unwrap();
    let (h, c, end) = (cfg.fluid.h, cfg.fluid.speed_of_sound, cfg.time.end);
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    let (mut smallest, mut largest) = (f64::INFINITY, 0.0f64);
    while sim.time < end - 1e-12 {
        let before = sim.particles.clone();
        sim.step().unwrap();
        let dt = sim.dt();
        // the step just taken meets the CFL criterion on the velocities it started from
        let fastest = (0..before.len())
            .filter(|&i| before.kind[i] == surf_env::Kind::Fluid)
            .map(|i| before.vel[i].length())
            .fold(0.0, f64::max);
        let cfl_bound = criteria.cfl * h / (c + fastest);
        assert!(
            dt <= cfl_bound * (1.0 + 1e-12),
            "dt {dt} above the CFL bound {cfl_bound}"
        );
        assert!(dt > 0.0);
        smallest = smallest.min(dt);
        largest = largest.max(dt);
    }
    assert!(
        (sim.time - end).abs() < 1e-12,
        "ended at {} not {end}",
        sim.time
    );
    // the flow speeds up, so the step falls (CFL) from the quiet start
    assert!(
        smallest < 0.8 * largest,
        "dt only in [{smallest}, {largest}]"
    );
}

#[test]
fn the_adaptive_step_takes_fewer_steps_for_the_same_front() {
    let fixed_cfg = coarse_dam_break(&[]);
    let column = Column::of_scene(&fixed_cfg);
    let rms = |cfg: surf_env::scene::SceneConfig| {
        let mut sim = Simulation::<D2>::new(cfg).unwrap();
        let r = run(&mut sim, column).unwrap();
        (
            rms_relative(r.front.iter().map(|s| (s.sph, s.experiment))),
            sim.step,
        )
    };
    let (fixed, fixed_steps) = rms(fixed_cfg);
    let (adaptive, adaptive_steps) = rms(coarse_dam_break(&[
        "time.adaptive.cfl=0.25",
        "time.dt=1e-3",
    ]));
    assert!(
        adaptive_steps * 10 < fixed_steps * 9,
        "adaptive {adaptive_steps} steps against fixed {fixed_steps}"
    );
    // the front error is ~10 % at this spacing; the step choice moves it by well under 1 point
    assert!(
        (adaptive - fixed).abs() < 0.01,
        "front RMS {adaptive} (adaptive) against {fixed} (fixed)"
    );
}

#[test]
fn adaptive_runs_are_bitwise_across_threads_and_snapshots() {
    let cfg = coarse_dam_break(&["time.adaptive.cfl=0.3", "time.dt=1e-3"]);
    let run_to = |sim: &mut Simulation<D2>, steps: u64| {
        while sim.step < steps {
            sim.step().unwrap();
        }
    };
    let state = |sim: &Simulation<D2>| {
        (
            sim.time,
            sim.dt(),
            sim.particles.pos.clone(),
            sim.particles.rho.clone(),
        )
    };
    let one = with_threads(1, || {
        let mut s = Simulation::<D2>::new(cfg.clone()).unwrap();
        run_to(&mut s, 400);
        state(&s)
    });
    let two = with_threads(2, || {
        let mut s = Simulation::<D2>::new(cfg.clone()).unwrap();
        run_to(&mut s, 200);
        let bytes = s.snapshot_bytes().unwrap();
        let mut restored = Simulation::<D2>::from_snapshot_bytes(cfg.clone(), &bytes).unwrap();
        run_to(&mut restored, 400);
        state(&restored)
    });
    assert!(
        one == two,
        "adaptive run differs between threads or across a snapshot"
    );
}

#[test]
fn bad_adaptive_settings_are_refused_by_name() {
    let err = |sets: &[&str], name: &str| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = surf_env::scene::SceneConfig::load_with(name, &sets).unwrap_err();
        assert!(matches!(e, SimError::Scene { .. }), "{e}");
        e.to_string()
    };
    let board = err(&["time.adaptive.cfl=0.25"], "surf_board_2d");
    assert!(
        board.contains("time.adaptive") && board.contains("board"),
        "{board}"
    );
    for bad in ["0", "1.5", "-0.1", "nan"] {
        let text = err(&[&format!("time.adaptive.cfl={bad}")], "dam_break_2d");
        assert!(
            text.contains("time.adaptive.cfl") && text.contains("(0, 1]"),
            "{text}"
        );
    }
    let text = err(&["time.adaptive.force=2"], "dam_break_2d");
    assert!(text.contains("time.adaptive.force"), "{text}");
}

#[test]
fn the_criterion_is_exposed_for_callers() {
    // a scene at rest is bounded by the CFL criterion on c alone
    let cfg = scene("hydrostatic_2d", &[]);
    let sim = Simulation::<D2>::new(cfg.clone()).unwrap();
    let zero = vec![glam::DVec2::ZERO; sim.particles.len()];
    let criteria = AdaptiveStep {
        cfl: 0.25,
        force: 0.25,
    };
    let dt = adapted_dt(
        &sim.particles,
        &zero,
        criteria,
        cfg.fluid.h,
        cfg.fluid.speed_of_sound,
        1.0,
    );
    assert!((dt - 0.25 * cfg.fluid.h / cfg.fluid.speed_of_sound).abs() < 1e-15);
}
