//! The board coupled to the flow: snapshots, determinism, control sources, buoyancy.

mod common;

use common::{scene, with_threads};
use surf_env::board::{run_controlled, Outcome};
use surf_env::tools::validation::floating_box;
use surf_env::tools::validation::resolution::at_spacing;
use surf_env::Vector;
use surf_env::{BodyDim, Kind, SimError, Simulation, D2, D3};

/// The 2D board scene released early, so that tests reach the controlled part quickly.
fn quick_board(extra: &[&str]) -> surf_env::SceneConfig {
    let mut o = vec!["board.release_time=0.05"];
    o.extend_from_slice(extra);
    scene("surf_board_2d", &o)
}

fn fingerprint<D: BodyDim>(sim: &Simulation<D>) -> Vec<u64> {
    let p = &sim.particles;
    let mut out = vec![sim.time.to_bits(), sim.step];
    for i in 0..p.len() {
        for a in 0..D::N {
            out.push(p.pos[i].comp(a).to_bits());
            out.push(p.vel_half[i].comp(a).to_bits());
        }
        out.push(p.rho[i].to_bits());
        out.push(p.kind[i] as u64);
    }
    if let Some(b) = &sim.board {
        out.push(b.record.theta_hat.to_bits());
        out.push(b.z().to_bits());
        out.push(b.record.ratio.to_bits());
    }
    out
}

fn steps<D: BodyDim>(sim: &mut Simulation<D>, n: usize) {
    for _ in 0..n {
        sim.step().unwrap();
    }
}

#[test]
fn restoring_a_snapshot_continues_bitwise_identically() {
    for split in [60usize, 150] {
        // 60: before the release at step 100; 150: after it, with the controller running.
        let mut straight = Simulation::<D2>::new(quick_board(&[])).unwrap();
        steps(&mut straight, split);
        let bytes = straight.snapshot_bytes().unwrap();
        steps(&mut straight, 200);
        let mut restored = Simulation::<D2>::from_snapshot_bytes(quick_board(&[]), &bytes).unwrap();
        steps(&mut restored, 200);
        assert!(
            fingerprint(&straight) == fingerprint(&restored),
            "split at step {split}"
        );
        assert!(straight.board.as_ref().unwrap().record.released);
    }
}

#[test]
fn snapshots_from_another_scene_or_dimension_are_refused() {
    let mut sim = Simulation::<D2>::new(quick_board(&[])).unwrap();
    steps(&mut sim, 5);
    let bytes = sim.snapshot_bytes().unwrap();
    let other = scene("surf_flow_2d", &[]);
    let err = Simulation::<D2>::from_snapshot_bytes(other, &bytes)
        .unwrap_err()
        .to_string();
    assert!(err.contains("physics differs"), "{err}");
    let finer = quick_board(&["fluid.speed_of_sound=25.0"]);
    assert!(Simulation::<D2>::from_snapshot_bytes(finer, &bytes).is_err());
    let err = Simulation::<D3>::from_snapshot_bytes(scene("surf_board_3d_coarse", &[]), &bytes)
        .unwrap_err()
        .to_string();
    assert!(err.contains("snapshot"), "{err}");
    let err = Simulation::<D2>::from_snapshot_bytes(quick_board(&[]), b"not a snapshot")
        .unwrap_err()
        .to_string();
    assert!(err.contains("magic"), "{err}");
    let mut damaged = bytes.clone();
    damaged.truncate(bytes.len() / 2);
    assert!(matches!(
        Simulation::<D2>::from_snapshot_bytes(quick_board(&[]), &damaged),
        Err(SimError::Snapshot(_))
    ));
    // Another [control] and another end time are allowed: one relaxed flow serves every run.
    let retarget = quick_board(&["control.target_z=-0.5", "time.end=3.0"]);
    let sim2 = Simulation::<D2>::from_snapshot_bytes(retarget, &bytes).unwrap();
    assert_eq!(sim2.step, 5);
}

#[test]
fn the_board_is_bitwise_identical_on_one_and_two_threads() {
    let run = || {
        let mut sim = Simulation::<D2>::new(quick_board(&[])).unwrap();
        steps(&mut sim, 300);
        fingerprint(&sim)
    };
    assert!(with_threads(1, run) == with_threads(2, run));
}

#[test]
fn the_board_is_held_until_release_and_then_moves() {
    let mut sim = Simulation::<D2>::new(quick_board(&[])).unwrap();
    let rigid: Vec<usize> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Rigid)
        .collect();
    assert_eq!(rigid.len(), 3 * 40, "0.06 x 0.8 at spacing 0.02");
    let z0 = sim.board.as_ref().unwrap().z();
    steps(&mut sim, 99);
    assert_eq!(
        sim.board.as_ref().unwrap().z(),
        z0,
        "held during relaxation"
    );
    steps(&mut sim, 100);
    let b = sim.board.as_ref().unwrap();
    assert!(b.record.released);
    assert!(b.z() != z0 && b.record.ode_theta.is_some());
    // (2.11)-(2.12): the feet always carry W together.
    assert!((b.record.foot_1 + b.record.foot_2 - 50.0).abs() < 1e-9);
}

#[test]
fn the_t_source_decides_the_feet() {
    // External T = 1: all weight on r_c1; no control: equal feet; both differ from each other.
    let mut ext = Simulation::<D2>::new(quick_board(&[
        "control.mode=\"external\"",
        "control.external_t=1.0",
    ]))
    .unwrap();
    let mut none = Simulation::<D2>::new(quick_board(&["control.mode=\"none\""])).unwrap();
    steps(&mut ext, 200);
    steps(&mut none, 200);
    let (be, bn) = (ext.board.as_ref().unwrap(), none.board.as_ref().unwrap());
    assert_eq!((be.record.foot_1, be.record.foot_2), (50.0, 0.0));
    assert_eq!((bn.record.foot_1, bn.record.foot_2), (25.0, 25.0));
    assert!(be.record.theta_hat != bn.record.theta_hat);
    let b = ext.board.as_mut().unwrap();
    assert!(b.set_external_ratio(f64::NAN).is_err());
    b.set_external_ratio(0.3).unwrap();
    ext.step().unwrap();
    assert_eq!(ext.board.as_ref().unwrap().record.ratio, 0.3);
    // Setting T on an ODE-controlled board is refused rather than silently replacing it.
    let mut ode = Simulation::<D2>::new(quick_board(&[])).unwrap();
    assert!(ode.board.as_mut().unwrap().set_external_ratio(0.5).is_err());
}

#[test]
fn a_controlled_episode_records_z_every_step_for_the_positional_error() {
    let mut sim = Simulation::<D2>::new(quick_board(&[])).unwrap();
    steps(&mut sim, 100);
    let result = run_controlled(&mut sim, 0.1, |_| {}).unwrap();
    assert_eq!(result.outcome, Outcome::Completed);
    assert_eq!(result.z.len(), 201, "Z at m = 0..=Upsilon");
    let e = result.positional_error.unwrap();
    let direct = result.z.iter().map(|z| (z + 0.2).abs()).sum::<f64>() / 201.0;
    assert_eq!(e, direct);
    let header = surf_env::board::Board::<D2>::csv_header();
    assert_eq!(result.rows[0].split(',').count(), header.split(',').count());
}

/// The draft of the thin free board at `spacing` in `floating_board_2d_small` (the board's
/// section in a smaller periodic channel, started at Archimedes' draft with the water carved
/// out under it, so that it settles within its 3 s), by `validation::floating_box::run`:
/// against the measured far-field water surface, not the initial level, as the mean over whole
/// heave periods of the run's last half.
fn measured_draft(spacing: f64) -> f64 {
    let cfg = at_spacing(&scene("floating_board_2d_small", &[]), spacing).unwrap();
    floating_box::run(&mut Simulation::<D2>::new(cfg).unwrap())
        .unwrap()
        .draft
}

#[test]
fn a_free_board_floats_at_archimedes_draft_against_the_far_field_surface() {
    // rho_b / rho0 = 0.1 and thickness 0.1 m: Archimedes' draft is 10 mm. Measured: 9.84 mm
    // at dx 0.01 and 10.20 mm at dx 0.005 (-1.6 % and +2.0 %; `surf-sim validate --full`,
    // docs/validation.md). Both must be within 5 % (0.5 mm, a twentieth of the draft): a
    // buoyancy or datum wrong by a spacing or by a factor of the density misses by 5-10 mm.
    // Until the far-field surface left out the columns that lost their surface points
    // (`floating_box::surface_of_columns`) it read 7.23 and 9.22 mm here, and this test asked
    // for the error to halve and dx 0.005 to be within 1.5 mm; with the surface measured
    // right, dx 0.01 is already within the heave's and the slosh's +-0.3 mm of the draft, so
    // the halving is no longer what the two runs can show (the three-spacing study is
    // `validate`'s).
    let coarse = measured_draft(0.01);
    let fine = measured_draft(0.005);
    println!("floating board draft: {coarse:.5} m at dx 0.01, {fine:.5} m at dx 0.005, Archimedes 0.01 m");
    for (dx, draft) in [(0.01, coarse), (0.005, fine)] {
        assert!(
            (draft - 0.01).abs() < 0.0005,
            "draft {draft} at dx {dx} is more than 0.5 mm (5 %) from Archimedes' 10 mm"
        );
    }
}

#[test]
fn the_coarse_3d_board_scene_runs_through_release() {
    let mut sim =
        Simulation::<D3>::new(scene("surf_board_3d_coarse", &["board.release_time=0.02"])).unwrap();
    steps(&mut sim, 80);
    let b = sim.board.as_ref().unwrap();
    assert!(b.record.released && b.record.iterations >= 1);
    assert!(b.record.theta_hat.is_finite());
}

#[test]
fn relaxation_reaches_the_release_when_dt_does_not_divide_it() {
    // 0.05 / 1.8e-4 = 277.8 steps: the relaxed state must be the first step past the release.
    let dir = std::env::temp_dir().join(format!("surf_env_relax_test_{}", std::process::id()));
    let cfg = quick_board(&["time.dt=1.8e-4"]);
    let (sim, cached) = surf_env::io::relaxed::<D2>(cfg.clone(), &dir, |_, _| {}).unwrap();
    assert!(!cached);
    assert_eq!(sim.step, 278);
    assert!(sim.board.as_ref().unwrap().is_released(sim.time));
    let (again, cached) = surf_env::io::relaxed::<D2>(cfg, &dir, |_, _| {}).unwrap();
    assert!(cached && again.step == 278);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_2d_experiment_lives_inviscid_under_the_default_and_viscous_under_the_papers_scheme() {
    // Inviscid, the paper's scheme blows up in the 2D board scene 0.13 s after the release;
    // with the scene's alpha = 0.03 it runs on (measured: the full 10 s at Z~ = -0.2), and so
    // does the scene's default, the robust profile, inviscid.
    let mut robust = Simulation::<D2>::new(scene("surf_board_2d", &[])).unwrap();
    assert_eq!(robust.config.numerics.artificial_viscosity, 0.0);
    robust.run_until(4.0, |_| Ok(())).unwrap();
    let paper = "numerics.profile=\"paper\"";
    let mut viscous = Simulation::<D2>::new(scene("surf_board_2d", &[paper])).unwrap();
    viscous.run_until(4.0, |_| Ok(())).unwrap();
    assert!(viscous.board.as_ref().unwrap().record.released);
    let mut inviscid = Simulation::<D2>::new(scene(
        "surf_board_2d",
        &[paper, "numerics.artificial_viscosity=0"],
    ))
    .unwrap();
    assert!(matches!(
        inviscid.run_until(2.5, |_| Ok(())),
        Err(SimError::BlowUp { .. })
    ));
}
