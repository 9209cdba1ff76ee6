//! `stress`: the largest stable time step of scenes and the bookkeeping of a long open run
//! (`surf_env::stress`), written as a Markdown report.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use surf_env::stress;
use surf_env::SimError;

#[derive(Args)]
pub struct StressArgs {
[arg(long, default_value = "out/stress/stress.md")]/// Scenes whose largest stable dt is searched.
[arg(long, default_value = "out/stress/stress.md")]#[arg(
[arg(long, default_value = "out/stress/stress.md")]    long,
[arg(long, default_value = "out/stress/stress.md")]    value_delimiter = ',',
[arg(long, default_value = "out/stress/stress.md")]    default_value = "dam_break_2d,surf_flow_2d,surf_board_2d,hydrostatic_2d"
[arg(long, default_value = "out/stress/stress.md")])]
[arg(long, default_value = "out/stress/stress.md")]scenes: Vec<String>,
[arg(long, default_value = "out/stress/stress.md")]/// Steps each trial runs at one dt.
[arg(long, default_value = "out/stress/stress.md")]#[arg(long, default_value_t = 2000)]
[arg(long, default_value = "out/stress/stress.md")]steps: u64,
[arg(long, default_value = "out/stress/stress.md")]/// Bisections between the last stable and the first unstable dt.
[arg(long, default_value = "out/stress/stress.md")]#[arg(long, default_value_t = 3)]
[arg(long, default_value = "out/stress/stress.md")]refine: u32,
[arg(long, default_value = "out/stress/stress.md")]/// Seconds of the open-flow bookkeeping run; 0 skips it.
[arg(long, default_value = "out/stress/stress.md")]#[arg(long, default_value_t = 100.0)]
[arg(long, default_value = "out/stress/stress.md")]long_seconds: f64,
[arg(long, default_value = "out/stress/stress.md")]/// The scene of the bookkeeping run and its overrides (by default the paper's 2D flow with
[arg(long, default_value = "out/stress/stress.md")]/// the board scenes' artificial viscosity: without it the flow blows up after about 3 s).
[arg(long, default_value = "out/stress/stress.md")]#[arg(long, default_value = "surf_flow_2d")]
[arg(long, default_value = "out/stress/stress.md")]long_scene: String,
[arg(long, default_value = "out/stress/stress.md")]#[arg(
[arg(long, default_value = "out/stress/stress.md")]    long = "long-set",
[arg(long, default_value = "out/stress/stress.md")]    value_name = "KEY=VALUE",
[arg(long, default_value = "out/stress/stress.md")]    default_value = "numerics.artificial_viscosity=0.03"
[arg(long, default_value = "out/stress/stress.md")])]
[arg(long, default_value = "out/stress/stress.md")]long_set: Vec<String>,
[arg(long, default_value = "out/stress/stress.md")]/// Where the Markdown report goes (also printed).
[arg(long, default_value = "out/stress/stress.md")]#[arg(long, default_value = "out/stress/stress.md")]
[arg(long, default_value = "out/stress/stress.md")]out: PathBuf,
}

fn spinner(msg: String) -> ProgressBar {
[arg(long, default_value = "out/stress/stress.md")]let bar = ProgressBar::new_spinner();
[arg(long, default_value = "out/stress/stress.md")]bar.set_style(
[arg(long, default_value = "out/stress/stress.md")]    ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").expect("valid template"),
[arg(long, default_value = "out/stress/stress.md")]);
[arg(long, default_value = "out/stress/stress.md")]bar.set_message(msg);
[arg(long, default_value = "out/stress/stress.md")]bar
}

pub fn stress(args: StressArgs) -> Result<(), SimError> {
[arg(long, default_value = "out/stress/stress.md")]let mut limits = Vec::new();
[arg(long, default_value = "out/stress/stress.md")]for scene in &args.scenes {
[arg(long, default_value = "out/stress/stress.md")]    let bar = spinner(format!("{scene}: searching the largest stable dt"));
[arg(long, default_value = "out/stress/stress.md")]    let l = stress::dt_limit(scene, &[], args.steps, args.refine, |dt| {
[arg(long, default_value = "out/stress/stress.md")]        bar.set_message(format!("{scene}: dt = {dt:.3e}"));
[arg(long, default_value = "out/stress/stress.md")]        bar.tick();
[arg(long, default_value = "out/stress/stress.md")]    })?;
[arg(long, default_value = "out/stress/stress.md")]    bar.finish_and_clear();
[arg(long, default_value = "out/stress/stress.md")]    limits.push(l);
[arg(long, default_value = "out/stress/stress.md")]}
[arg(long, default_value = "out/stress/stress.md")]let mut books = Vec::new();
[arg(long, default_value = "out/stress/stress.md")]if args.long_seconds > 0.0 {
[arg(long, default_value = "out/stress/stress.md")]    let bar = ProgressBar::new(1);
[arg(long, default_value = "out/stress/stress.md")]    bar.set_style(
[arg(long, default_value = "out/stress/stress.md")]        ProgressStyle::with_template(
[arg(long, default_value = "out/stress/stress.md")]            "{bar:40} {pos}/{len} steps {elapsed_precise} (eta {eta}) {msg}",
[arg(long, default_value = "out/stress/stress.md")]        )
[arg(long, default_value = "out/stress/stress.md")]        .expect("valid template"),
[arg(long, default_value = "out/stress/stress.md")]    );
[arg(long, default_value = "out/stress/stress.md")]    bar.set_message(format!("{} bookkeeping", args.long_scene));
[arg(long, default_value = "out/stress/stress.md")]    books.push(stress::bookkeeping(
[arg(long, default_value = "out/stress/stress.md")]        &args.long_scene,
[arg(long, default_value = "out/stress/stress.md")]        &args.long_set,
[arg(long, default_value = "out/stress/stress.md")]        args.long_seconds,
[arg(long, default_value = "out/stress/stress.md")]        1000,
[arg(long, default_value = "out/stress/stress.md")]        |k, n| {
[arg(long, default_value = "out/stress/stress.md")]            bar.set_length(n);
[arg(long, default_value = "out/stress/stress.md")]            bar.set_position(k);
[arg(long, default_value = "out/stress/stress.md")]        },
[arg(long, default_value = "out/stress/stress.md")]    )?);
[arg(long, default_value = "out/stress/stress.md")]    bar.finish_and_clear();
[arg(long, default_value = "out/stress/stress.md")]}
[arg(long, default_value = "out/stress/stress.md")]let text = stress::report(&limits, &books);
[arg(long, default_value = "out/stress/stress.md")]print!("{text}");
[arg(long, default_value = "out/stress/stress.md")]if let Some(dir) = args.out.parent() {
[arg(long, default_value = "out/stress/stress.md")]    std::fs::create_dir_all(dir)
[arg(long, default_value = "out/stress/stress.md")]        .map_err(|e| SimError::io(format!("creating {}", dir.display()), e))?;
[arg(long, default_value = "out/stress/stress.md")]}
[arg(long, default_value = "out/stress/stress.md")]std::fs::write(&args.out, &text)
[arg(long, default_value = "out/stress/stress.md")]    .map_err(|e| SimError::io(format!("writing {}", args.out.display()), e))?;
[arg(long, default_value = "out/stress/stress.md")]eprintln!("wrote {}", args.out.display());
[arg(long, default_value = "out/stress/stress.md")]Ok(())
}
