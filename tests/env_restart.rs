//! An env's reset restarts the last episode's simulation in place (`Simulation::restart`): the
//! episode after it must be the episode of a new env's first reset, bit for bit, whichever
//! targets the two episodes aim at and whatever the last episode did to the board's control.

use surf_env::rl::{Env, EnvSpec, EpisodeEnd, Kick};
use surf_env::scene::ControlMode;
use surf_env::sph::Cancel;

fn spec(cache: &std::path::Path, controller: ControlMode) -> EnvSpec {
    EnvSpec {
        scene: "surf_board_2d".into(),
        overrides: vec![],
        controller,
        control_interval: 10,
        episode_time: Some(0.3),
        cache_dir: cache.to_path_buf(),
        record_trace: true,
        num_threads: None,
        discount: 0.99,
    }
}

/// Every number an episode at `target` gives, as bits: the observations, rewards, Z after
/// every SPH step, mean T and time of each action.
fn episode(env: &mut Env, target: f64, warmup: u32) -> Vec<u64> {
    let cancel = Cancel::new();
    let obs = env.reset(target, warmup, Kick::NONE, &cancel).unwrap();
    let mut bits: Vec<u64> = obs.iter().map(|x| x.to_bits()).collect();
    for k in 0..100 {
        // Actions far apart, so that a T source left from the last episode would show.
        let out = env.step([1.5, -0.8, 0.2][k % 3], &cancel).unwrap();
        bits.extend(out.obs.iter().map(|x| x.to_bits()));
        bits.extend(out.trace.iter().map(|x| x.to_bits()));
        bits.extend([out.reward, out.ratio, out.time].map(f64::to_bits));
        if out.end != EpisodeEnd::Running {
            return bits;
        }
    }
    panic!("the episode did not end");
}

#[test]
fn a_reset_in_place_gives_a_new_envs_episode() {
    let cache = std::env::temp_dir().join(format!("surf_restart_{}", std::process::id()));
    // The scene's own target: the relaxed snapshot's controller state holds under it. Any
    // other target gets a new controller.
    let own = -0.2;
    for controller in [ControlMode::Ode, ControlMode::External] {
        for (before, after) in [(own, -0.3), (-0.3, own), (-0.25, -0.25)] {
            let mut reused = Env::new(spec(&cache, controller)).unwrap();
            let first = episode(&mut reused, before, 7);
            let again = episode(&mut reused, after, 3);
            let fresh = episode(&mut Env::new(spec(&cache, controller)).unwrap(), after, 3);
            assert!(
                again == fresh,
                "{controller:?}: the episode at {after} after one at {before} differs from a new env's"
            );
            if before != after {
                assert!(first != again, "the two targets gave one episode");
            }
        }
    }
    let _ = std::fs::remove_dir_all(cache);
}
