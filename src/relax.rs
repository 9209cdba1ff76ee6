//! Relaxation once, then reuse: the flow is run to the board's release time a single time and
//! kept as a snapshot; every controlled run restores it.

use crate::cancel::Cancel;
use crate::error::Result;
use crate::rigid::BodyDim;
use crate::scene::{steps_for, SceneConfig};
use crate::sim::Simulation;
use std::path::{Path, PathBuf};

/// The revision of the step's arithmetic: raised whenever a change alters trajectories on
/// purpose (2: each pair summed once, issue 11), so that a cache made by an older build is not
/// restored by a newer one (the scene's digest alone would match).
pub const TRAJECTORY_REVISION: u32 = 2;

/// Where the relaxed snapshot of a scene is cached in `dir`.
pub fn snapshot_path(dir: &Path, config: &SceneConfig) -> PathBuf {
    dir.join(format!(
        "{}_{:016x}_r{TRAJECTORY_REVISION}_relaxed.snap",
        config.name,
        crate::snapshot::physics_digest(config)
    ))
}

/// A simulation of `config` at its board's release time: restored from the cache in `dir` if a
/// matching snapshot is there, otherwise relaxed (calling `progress(step, total)`) and cached.
/// Returns the simulation and whether it came from the cache.
pub fn relaxed<D: BodyDim>(
    config: SceneConfig,
    dir: &Path,
    progress: impl FnMut(u64, u64),
) -> Result<(Simulation<D>, bool)> {
    relaxed_cancellable(config, dir, progress, &Cancel::new())
}

/// [`relaxed`], polling `cancel` between steps (nothing is cached if it stops early).
pub fn relaxed_cancellable<D: BodyDim>(
    config: SceneConfig,
    dir: &Path,
    mut progress: impl FnMut(u64, u64),
    cancel: &Cancel,
) -> Result<(Simulation<D>, bool)> {
    let path = snapshot_path(dir, &config);
    let release = config
        .board
        .as_ref()
        .map(|b| b.release_time)
        .unwrap_or(config.time.end);
    // The first step at or after the release time (dt need not divide it).
    let total = steps_for(release, config.time.dt);
    if path.exists() {
        if let Ok(sim) = Simulation::<D>::load_snapshot(config.clone(), &path) {
            if sim.step == total {
                return Ok((sim, true));
            }
        }
    }
    let mut sim = Simulation::<D>::new(config)?;
    while sim.step < total {
        cancel.check("the relaxation")?;
        sim.step()?;
        progress(sim.step, total);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| crate::error::SimError::io(format!("creating {}", dir.display()), e))?;
    sim.save_snapshot(&path)?;
    Ok((sim, false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cache_file_is_keyed_by_physics_not_by_control() {
        let load = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            snapshot_path(
                Path::new("/c"),
                &SceneConfig::load_with("surf_board_2d", &sets).unwrap(),
            )
        };
        let base = load(&[]);
        assert!(base.to_string_lossy().starts_with("/c/surf_board_2d_"));
        assert_eq!(base, load(&["control.mu=2.0", "control.theta_tilde=-0.1"]));
        assert_eq!(base, load(&["time.end=3.0"]));
        assert_ne!(base, load(&["numerics.profile=\"paper\""]));
        assert_ne!(
            load(&["numerics.profile=\"paper\""]),
            load(&[
                "numerics.profile=\"paper\"",
                "numerics.artificial_viscosity=0.0"
            ])
        );
        assert_ne!(base, load(&["fluid.speed_of_sound=30.0"]));
    }
}
