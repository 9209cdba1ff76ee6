//! `bench`: time steps of scenes at several thread counts ([`surf_env::tools::bench`]) and print
//! point-steps per second, ms per step, the per-phase split, pairs per point, and bytes and
//! flops per pair against what this machine's cores measurably do.

use crate::overrides::Overrides;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write;
use std::path::PathBuf;
use surf_env::tools::bench::{self, BenchRow, MachineLimits};
use surf_env::SimError;

#[derive(Args)]
pub struct BenchArgs {
    /// Scenes (built-in names or .toml paths), comma-separated.
    #[arg(default_value = "surf_flow_3d", value_delimiter = ',')]
    scenes: Vec<String>,
    /// Steps timed per configuration (after 10 warm-up steps).
    #[arg(long, default_value_t = 100)]
    steps: u64,
    /// Thread counts to time, comma-separated.
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    threads: Vec<usize>,
    /// Also time each configuration without the per-step reordering of the arrays by cell.
    #[arg(long)]
    compare_reorder: bool,
    #[command(flatten)]
    overrides: Overrides,
    /// Start from a board scene's relaxed flow at the release, the state a controlled run
    /// starts from (relaxed once and cached in --cache, as `baseline` does), instead of the
    /// scene's initial state.
    #[arg(long)]
    relaxed: bool,
    /// Folder of the relaxed-flow snapshots (with --relaxed).
    #[arg(long, default_value = "out/cache")]
    cache: PathBuf,
    /// Also write the rows as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
}

fn csv(rows: &[BenchRow]) -> String {
    let mut s = String::from("scene,threads,points,point_steps_per_s,ms_per_step,neighbours_ms,density_ms,forces_ms,bodies_ms,integrate_ms,boundaries_ms,pairs_per_point,candidates_per_pair,bytes_per_pair,flops_per_pair\n");
    for r in rows {
        let p = r.phase_ms;
        let _ = writeln!(
            s,
            "{},{},{:.0},{:.6e},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3},{:.3},{:.0},{:.0}",
            r.scene,
            r.threads,
            r.points,
            r.point_steps_per_s,
            r.ms_per_step,
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
            r.pairs_per_point,
            r.candidates_per_pair,
            r.cost.bytes,
            r.cost.flops
        );
    }
    s
}

pub fn bench(args: BenchArgs) -> Result<(), SimError> {
    let reorders: &[bool] = if args.compare_reorder {
        &[true, false]
    } else {
        &[true]
    };
    let mut configs = Vec::new();
    for scene in &args.scenes {
        for &reorder in reorders {
            for &threads in &args.threads {
                configs.push((scene, reorder, threads));
            }
        }
    }
    let bar = ProgressBar::new(configs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}")
            .expect("valid template"),
    );
    let mut rows = Vec::new();
    for (scene, reorder, threads) in configs {
        bar.set_message(format!("{scene}, {threads} thread(s), reorder {reorder}"));
        let mut set = args.overrides.settings();
        if !reorder {
            set.push("numerics.reorder=false".into());
        }
        let start = if args.relaxed {
            bar.set_message(format!(
                "{scene}, {threads} thread(s), from the relaxed flow (relaxed first unless cached)"
            ));
            bench::Start::Relaxed(args.cache.clone())
        } else {
            bench::Start::Initial
        };
        let mut r = bench::run(scene, args.steps, &[threads], &set, &start)?;
        for row in &mut r {
            if !reorder {
                row.scene += " (no reorder)";
            }
            if args.relaxed {
                row.scene += " (relaxed)";
            }
        }
        rows.extend(r);
        bar.inc(1);
    }
    bar.set_message("measuring the machine's limits");
    let limits = MachineLimits::measure();
    bar.finish_and_clear();
    print!("{}", bench::report(&rows, &limits));
    if let Some(path) = &args.csv {
        std::fs::write(path, csv(&rows))
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
