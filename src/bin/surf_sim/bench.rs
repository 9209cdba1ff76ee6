//! `bench`: time steps of a scene at several thread counts, with and without the per-step
//! reordering, and print point-steps per second and each phase's time.

use clap::Args;
use surf_env::scene::SceneConfig;
use surf_env::{AnySimulation, SimError};

#[derive(Args)]
pub struct BenchArgs {
    #[arg(default_value = "surf_flow_3d")]
    scene: String,
    /// Steps timed per configuration (after 10 warm-up steps).
    #[arg(long, default_value_t = 100)]
    steps: u64,
    /// Thread counts to time, comma-separated.
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    threads: Vec<usize>,
    /// Also time without the per-step reordering of the arrays by cell.
    #[arg(long)]
    compare_reorder: bool,
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

pub fn bench(args: BenchArgs) -> Result<(), SimError> {
    let BenchArgs {
        ref scene,
        steps,
        ref threads,
        compare_reorder,
        ref set,
    } = args;
    if steps == 0 {
        return Err(SimError::argument("--steps", "must be >= 1"));
    }
    if let Some(&t) = threads.iter().find(|&&t| t == 0) {
        return Err(SimError::argument(
            "--threads",
            format!("thread counts must be >= 1, got {t}"),
        ));
    }
    let reorders: &[bool] = if compare_reorder {
        &[true, false]
    } else {
        &[true]
    };
    println!(
        "{:<14} {:>7} {:>8} {:>8} {:>12} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "scene",
        "threads",
        "reorder",
        "points",
        "pt-steps/s",
        "ms/step",
        "neigh ms",
        "dens ms",
        "force ms",
        "integ ms",
        "bound ms"
    );
    for &reorder in reorders {
        for &n in threads {
            let mut overrides = set.to_vec();
            overrides.push(format!("numerics.reorder={reorder}"));
            let cfg = SceneConfig::load_with(scene, &overrides)?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| SimError::argument("--threads", e.to_string()))?;
            let (elapsed, t, points) = pool.install(|| -> Result<_, SimError> {
                let mut sim = AnySimulation::new(cfg)?;
                for _ in 0..10 {
                    sim.step()?;
                }
                let before = sim.timings();
                let mut point_steps = 0usize;
                let started = std::time::Instant::now();
                for _ in 0..steps {
                    point_steps += sim.point_count();
                    sim.step()?;
                }
                let elapsed = started.elapsed().as_secs_f64();
                let after = sim.timings();
                let phase = |a: std::time::Duration, b: std::time::Duration| {
                    (a - b).as_secs_f64() * 1e3 / steps as f64
                };
                Ok((
                    elapsed,
                    [
                        phase(after.neighbours, before.neighbours),
                        phase(after.density, before.density),
                        phase(after.forces, before.forces),
                        phase(after.integrate, before.integrate),
                        phase(after.boundaries, before.boundaries),
                    ],
                    point_steps as f64 / steps as f64,
                ))
            })?;
            println!(
                "{:<14} {:>7} {:>8} {:>8.0} {:>12.3e} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2}",
                scene,
                n,
                reorder,
                points,
                points * steps as f64 / elapsed,
                elapsed * 1e3 / steps as f64,
                t[0],
                t[1],
                t[2],
                t[3],
                t[4]
            );
        }
    }
    Ok(())
}
