//! Stress tests that fit in the suite: the time step from safe to far beyond the stability
//! limit, exact point bookkeeping over a long open-boundary run, and hostile control of the
//! board for 10,000 env steps. Every run either goes on with finite values or stops with a
//! named cause; none panics or writes a NaN.

mod common;

use common::{scene, Lcg};
use surf_env::rl::{Env, EnvSpec, EpisodeEnd, Kick};
use surf_env::scene::ControlMode;
use surf_env::sph::Cancel;
use surf_env::{AnySimulation, SimError};

/// Runs `steps` steps; Ok(steps run) or the blow-up's cause. Diagnostics after every good step
/// must be finite.
fn run(config: surf_env::SceneConfig, steps: u64) -> Result<u64, String> {
    let mut sim = AnySimulation::new(config).expect("a valid scene");
    for k in 0..steps {
        match sim.step() {
            Ok(()) => {}
            Err(SimError::BlowUp { cause, .. }) => return Err(cause),
            Err(e) => panic!("unexpected error: {e}"),
        }
        let d = sim.diagnostics();
        for (what, x) in [
            ("kinetic energy", d.kinetic_energy),
            ("fluid mass", d.fluid_mass),
            ("density error", d.max_density_error),
        ] {
            assert!(x.is_finite(), "step {k}: non-finite {what} written");
        }
    }
    Ok(steps)
}

#[test]
fn beyond_the_stable_time_step_the_run_stops_with_a_named_cause() {
    let base = scene("dam_break_2d", &[]);
    let limit = base.cfl_dt();
    let mut outcomes = Vec::new();
    for factor in [0.5, 1.0, 4.0, 16.0, 64.0] {
        let dt = format!("time.dt={:e}", factor * limit);
        let config = scene("dam_break_2d", &[&dt, "time.allow_dt_above_cfl=true"]);
        let r = run(config, 600);
        if let Err(cause) = &r {
            assert!(!cause.trim().is_empty(), "a blow-up must name its cause");
        }
        outcomes.push((factor, r));
    }
    eprintln!("dt / CFL limit -> steps run or cause: {outcomes:?}");
    // Below the CFL limit the run is stable; far above it the detector stops it.
    assert!(outcomes[0].1.is_ok(), "{outcomes:?}");
    assert!(outcomes[1].1.is_ok(), "{outcomes:?}");
    assert!(
        outcomes[4].1.is_err(),
        "64x the CFL step must blow up: {outcomes:?}"
    );
    // Without the explicit permission a step above the limit is refused at load.
    let over = format!("time.dt={:e}", 2.0 * limit);
    let e = surf_env::SceneConfig::load_with("dam_break_2d", &[over]).unwrap_err();
    assert!(e.to_string().contains("CFL"), "{e}");
}

#[test]
fn open_boundary_bookkeeping_is_exact_over_a_long_run() {
    // The paper's flow without the board, 2 s (4,000 steps), checked every 500 steps: inflow
    // in = present + outflowing + removed (the identities of `tools::stress::bookkeeping`).
    let b = surf_env::tools::stress::bookkeeping("surf_flow_2d", &[], 2.0, 500, |_, _| {}).unwrap();
    assert_eq!(b.steps, 4000, "{:?}", b.blow_up);
    assert!(b.mismatches.is_empty(), "{:?}", b.mismatches);
    let c = b.counters;
    assert!(c.inflow_to_fluid > 0 && c.fluid_to_ghost > 0, "{c:?}");
}

#[test]
fn hostile_control_for_ten_thousand_env_steps() {
    let cache = std::env::temp_dir().join(format!("surf_stress_{}", std::process::id()));
    let spec = EnvSpec {
        scene: "surf_board_2d".into(),
        overrides: vec![],
        controller: ControlMode::External,
        control_interval: 1,
        episode_time: None,
        cache_dir: cache.clone(),
        record_trace: false,
        num_threads: None,
        discount: 0.99,
    };
    let mut env = Env::new(spec).unwrap();
    let cancel = Cancel::new();
    let mut rng = Lcg(17);
    let mut ends = std::collections::BTreeMap::new();
    let patterns: [fn(u64, &mut Lcg) -> f64; 4] = [
        |k, _| if k % 2 == 0 { -1.0 } else { 2.0 }, // the action range's extremes, alternating
        |_, _| 2.0,                                 // all weight on the nose
        |_, r| 0.5 + 1.5 * r.next(),                // random over the range
        |k, _| if (k / 50) % 2 == 0 { -1.0 } else { 2.0 }, // slow bang-bang
    ];
    let mut steps = 0u64;
    for (p, pattern) in patterns.iter().enumerate() {
        env.reset(-0.2, 0, Kick::NONE, &cancel).unwrap();
        for k in 0..2500u64 {
            let out = env.step(pattern(k, &mut rng), &cancel).unwrap();
            steps += 1;
            assert!(
                out.obs.iter().all(|x| x.is_finite()),
                "pattern {p} step {k}"
            );
            assert!(out.reward.is_finite() && out.reward <= 0.0);
            if out.end != EpisodeEnd::Running {
                *ends.entry(out.end.name()).or_insert(0) += 1;
                env.reset(-0.2, 0, Kick::NONE, &cancel).unwrap();
            }
        }
    }
    assert_eq!(steps, 10_000);
    eprintln!("episode ends under hostile control: {ends:?}");
    let _ = std::fs::remove_dir_all(cache);
}
