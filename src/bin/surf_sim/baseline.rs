//! `baseline`: the paper's experiment. Relax the flow once (cached), run the controlled board
//! from the relaxed snapshot for each target Z~ in parallel, and write the report of
//! `report.rs`.

use crate::overrides::Overrides;
use crate::report::{
    board_csv, board_file_name, is_baseline_output, results_csv, results_markdown, BaselineRow,
    BaselineRun,
};
use clap::{Args, ValueEnum};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use surf_env::board::{run_controlled, Board, PAPER_TARGETS};
use surf_env::scene::SceneConfig;
use surf_env::{BodyDim, SimError, Simulation, D2, D3};

#[derive(Args)]
pub struct BaselineArgs {
    /// A scene with a [board] and a [control] section.
    #[arg(default_value = "surf_board_2d")]
    scene: String,
    /// Control mode: ode (the paper's controller), none (equal feet), constant (T held at
    /// --ratio: the open-loop plant).
    #[arg(long, value_enum, default_value_t = Mode::Ode)]
    mode: Mode,
    /// T of (2.13) for --mode constant.
    #[arg(long, allow_hyphen_values = true)]
    ratio: Option<f64>,
    /// Targets Z~ (comma-separated); default the paper's set.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    targets: Vec<f64>,
    /// Seconds of control after the release (the paper: 10).
    #[arg(long, default_value_t = 10.0)]
    duration: f64,
    #[command(flatten)]
    overrides: Overrides,
    /// Output folder for board_<Z~>.csv and results.csv / results.md. It holds one run: the
    /// board CSVs and tables of an earlier run there are removed once this run's are ready (a
    /// run with other targets would otherwise leave a mixed folder); other files are kept.
    /// Give each run its own --out to keep several.
    #[arg(long, default_value = "out/baseline")]
    out: PathBuf,
    /// Folder of the relaxed-flow snapshots.
    #[arg(long, default_value = "out/cache")]
    cache: PathBuf,
    #[arg(long)]
    quiet: bool,
}

/// The source of T for every run; `--mode`'s help says what each is.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    Ode,
    None,
    Constant,
}

impl Mode {
    /// The spelling on the command line, also the scene's `control.mode` for `ode` and `none`.
    fn name(self) -> String {
        let value = self.to_possible_value().expect("no mode is skipped");
        value.get_name().to_string()
    }
}

pub fn baseline(args: BaselineArgs) -> Result<(), SimError> {
    let mut overrides = args.overrides.settings();
    match (args.mode, args.ratio) {
        (Mode::Constant, Some(t)) if t.is_finite() => {
            overrides.push("control.mode=\"external\"".into());
            overrides.push(format!("control.external_t={t:?}"));
        }
        (Mode::Constant, _) => {
            return Err(SimError::argument(
                "--ratio",
                "--mode constant needs a finite --ratio T (T of (2.13))",
            ))
        }
        (_, Some(_)) => {
            return Err(SimError::argument(
                "--ratio",
                "is only read with --mode constant",
            ))
        }
        (mode, None) => overrides.push(format!("control.mode=\"{}\"", mode.name())),
    }
    let duration = args.duration;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::argument(
            "--duration",
            format!("must be > 0, got {duration}"),
        ));
    }
    let targets = if args.targets.is_empty() {
        PAPER_TARGETS.to_vec()
    } else {
        args.targets.clone()
    };
    if let Some(t) = targets.iter().find(|t| !t.is_finite()) {
        return Err(SimError::argument(
            "--targets",
            format!("must be finite, got {t}"),
        ));
    }
    let scene = &args.scene;
    let config = SceneConfig::load_with(scene, &overrides)?;
    if config.board.is_none() || config.control.is_none() {
        return Err(SimError::argument(
            "scene",
            format!("`{scene}` needs a [board] and a [control] section (try surf_board_2d)"),
        ));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| SimError::io(format!("creating {}", args.out.display()), e))?;
    match config.dimension {
        2 => baseline_dim::<D2>(config, &targets, &args),
        _ => baseline_dim::<D3>(config, &targets, &args),
    }
}

fn baseline_dim<D: BodyDim>(
    config: SceneConfig,
    targets: &[f64],
    args: &BaselineArgs,
) -> Result<(), SimError> {
    let (duration, out) = (args.duration, args.out.as_path());
    let style = ProgressStyle::with_template(
        "{prefix:>12} [{elapsed_precise}] {bar:36} {pos}/{len} steps  eta {eta}",
    )
    .expect("valid template");
    let multi = if args.quiet {
        MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let relax_bar = multi.add(
        ProgressBar::new(0)
            .with_style(style.clone())
            .with_prefix("relaxation"),
    );
    let started = std::time::Instant::now();
    let (relaxed, cached) =
        surf_env::io::relaxed::<D>(config.clone(), &args.cache, |step, total| {
            relax_bar.set_length(total);
            relax_bar.set_position(step);
        })?;
    relax_bar.finish_and_clear();
    let relax_wall_seconds = started.elapsed().as_secs_f64();
    let snapshot = relaxed.snapshot_bytes()?;
    drop(relaxed);
    let steps = (duration / config.time.dt).round() as u64;
    let results: Vec<Result<_, SimError>> = targets
        .par_iter()
        .map(|&target| {
            let mut cfg = config.clone();
            if let Some(c) = cfg.control.as_mut() {
                c.target_z = target;
            }
            let mut sim = Simulation::<D>::from_snapshot_bytes(cfg, &snapshot)?;
            let bar = multi.add(
                ProgressBar::new(steps)
                    .with_style(style.clone())
                    .with_prefix(format!("Z~ = {target:+.2}")),
            );
            let result = run_controlled(&mut sim, duration, |_| bar.inc(1))?;
            bar.finish_and_clear();
            Ok((target, result))
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let removed = remove_earlier_run(out)?;
    if removed > 0 {
        println!(
            "replaced an earlier run's {removed} files in {}",
            out.display()
        );
    }
    let mut rows = Vec::with_capacity(results.len());
    for (target, result) in results {
        let path = out.join(board_file_name(target));
        std::fs::write(&path, board_csv(Board::<D>::csv_header(), &result.rows))
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))?;
        rows.push(BaselineRow::new(target, &result, config.time.dt));
    }
    let run = BaselineRun {
        scene: config.name.clone(),
        dimension: D::N,
        numerics: numerics_words(&config.numerics),
        mode: args.mode.name(),
        duration,
        release_time: config.board.as_ref().map(|b| b.release_time).unwrap_or(0.0),
        cached,
        relax_wall_seconds,
    };
    let table = results_markdown(&run, &rows);
    print!("{table}");
    std::fs::write(out.join("results.md"), &table)
        .map_err(|e| SimError::io("writing results.md", e))?;
    std::fs::write(out.join("results.csv"), results_csv(&run, &rows))
        .map_err(|e| SimError::io("writing results.csv", e))?;
    println!("wrote {}", out.display());
    Ok(())
}

/// Removes the board CSVs and tables an earlier run left in `out` (`is_baseline_output`);
/// returns how many.
fn remove_earlier_run(out: &Path) -> Result<usize, SimError> {
    let listing = |e| SimError::io(format!("listing {}", out.display()), e);
    let mut removed = 0;
    for entry in std::fs::read_dir(out).map_err(listing)? {
        let path = entry.map_err(listing)?.path();
        let owned = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(is_baseline_output);
        if owned && path.is_file() {
            std::fs::remove_file(&path)
                .map_err(|e| SimError::io(format!("removing {}", path.display()), e))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// "robust profile", "paper profile, alpha = 0.03": what the report's heading says ran.
fn numerics_words(n: &surf_env::scene::NumericsConfig) -> String {
    let profile = format!("{} profile", n.profile.name());
    if n.artificial_viscosity > 0.0 {
        format!("{profile}, alpha = {}", n.artificial_viscosity)
    } else {
        profile
    }
}
