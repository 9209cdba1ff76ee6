//! `stress`: the largest stable time step of scenes and the bookkeeping of a long open run
//! (`surf_env::tools::stress`), written as a Markdown report.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use surf_env::tools::stress;
use surf_env::SimError;

#[derive(Args)]
pub struct StressArgs {
    /// Scenes whose largest stable dt is searched.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "dam_break_2d,surf_flow_2d,surf_board_2d,hydrostatic_2d"
    )]
    scenes: Vec<String>,
    /// Steps each trial runs at one dt.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Bisections between the last stable and the first unstable dt.
    #[arg(long, default_value_t = 3)]
    refine: u32,
    /// Seconds of the open-flow bookkeeping run; 0 skips it.
    #[arg(long, default_value_t = 100.0)]
    long_seconds: f64,
    /// The scene of the bookkeeping run and its overrides (by default the paper's 2D flow with
    /// the board scenes' artificial viscosity: without it the flow blows up after about 3 s).
    #[arg(long, default_value = "surf_flow_2d")]
    long_scene: String,
    #[arg(
        long = "long-set",
        value_name = "KEY=VALUE",
        default_value = "numerics.artificial_viscosity=0.03"
    )]
    long_set: Vec<String>,
    /// Where the Markdown report goes (also printed).
    #[arg(long, default_value = "out/stress/stress.md")]
    out: PathBuf,
}

fn spinner(msg: String) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").expect("valid template"),
    );
    bar.set_message(msg);
    bar
}

pub fn stress(args: StressArgs) -> Result<(), SimError> {
    let mut limits = Vec::new();
    for scene in &args.scenes {
        let bar = spinner(format!("{scene}: searching the largest stable dt"));
        let l = stress::dt_limit(scene, &[], args.steps, args.refine, |dt| {
            bar.set_message(format!("{scene}: dt = {dt:.3e}"));
            bar.tick();
        })?;
        bar.finish_and_clear();
        limits.push(l);
    }
    let mut books = Vec::new();
    if args.long_seconds > 0.0 {
        let bar = ProgressBar::new(1);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps {elapsed_precise} (eta {eta}) {msg}",
            )
            .expect("valid template"),
        );
        bar.set_message(format!("{} bookkeeping", args.long_scene));
        books.push(stress::bookkeeping(
            &args.long_scene,
            &args.long_set,
            args.long_seconds,
            1000,
            |k, n| {
                bar.set_length(n);
                bar.set_position(k);
            },
        )?);
        bar.finish_and_clear();
    }
    let text = stress::report(&limits, &books);
    print!("{text}");
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| SimError::io(format!("creating {}", dir.display()), e))?;
    }
    std::fs::write(&args.out, &text)
        .map_err(|e| SimError::io(format!("writing {}", args.out.display()), e))?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}
