//! `surf-sim`: run, inspect and validate scenes from the command line. One file per subcommand;
//! this one holds the command list and the dispatch.

mod baseline;
mod bench;
mod check;
mod front_case;
mod ode_model;
mod overrides;
mod report;
mod run;
mod stress;
mod validate;
mod verdict;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use surf_env::SimError;

#[derive(Parser)]
#[command(
    name = "surf-sim",
    version,
    about = "SPH surf simulator (Septiawan 2018): run and inspect scenes"
)]
struct Cli {
    /// Worker threads (default: all cores). Results are bitwise the same for any count.
    #[arg(long, global = true, value_parser = thread_count)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (a built-in name or a .toml path) and write diagnostics and frames.
    Run(run::RunArgs),
    /// List the built-in scenes.
    Scenes,
    /// The paper's linearised model (2.8) solved directly (Figure 8): Z, V, theta against time
    /// for each controller mu, with mu_actual = 20 and Z~ = -0.5; writes one CSV per mu.
    OdeModel(ode_model::OdeModelArgs),
    /// The paper's experiment: relax the flow once (cached), then run the controlled board for
    /// each target Z~ and print the average positional error (4.1) per target and its mean (4.2).
    Baseline(baseline::BaselineArgs),
    /// Time steps of a scene at several thread counts: point-steps per second and the time of
    /// each phase (neighbour search, density, forces, integration, boundaries).
    Bench(bench::BenchArgs),
    /// Validate the solver at several resolutions: hydrostatic pressure by layer and on the
    /// wall, the Martin & Moyce dam break, Buchner's wall pressure, a floating box and the thin
    /// board; errors, observed orders and wall times printed, CSV tables written
    /// (docs/validation.md).
    Validate(validate::ValidateArgs),
    /// Stress runs: the largest stable time step of scenes (dt doubled until a run blows up,
    /// then bisected) and the exact point bookkeeping of a long open-flow run; Markdown report.
    Stress(stress::StressArgs),
    /// One point of the run-time-against-error front (`benchmarks/front.py` runs them all): a
    /// validation problem or a surf scene at a spacing and time-step factor, printed as TOML.
    FrontCase(front_case::FrontCaseArgs),
    /// Print a scene as TOML with every default filled in.
    Show(check::ShowArgs),
    /// Validate a scene and print its point counts.
    Check(check::CheckArgs),
}

/// `surf-sim scenes | head` ends quietly, as a Unix tool does, instead of panicking on the
/// closed pipe (Rust ignores SIGPIPE, so every print to a closed stdout would panic).
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is always valid.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_default_sigpipe();
    let cli = Cli::parse();
    // Worker threads with the main thread's stack, since the command runs on one of them.
    let mut pool = rayon::ThreadPoolBuilder::new().stack_size(8 << 20);
    if let Some(n) = cli.threads {
        pool = pool.num_threads(n);
    }
    pool.build_global().ok();
    // The whole command on a thread of the pool: a step's parallel loops then start from a
    // worker instead of each being sent to the pool and waited for (about 6 % of a 2D episode
    // on two threads against entering the pool once per step, `Simulation::step`).
    match rayon::scope(|_| dispatch(cli.command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `--threads`: a whole number, at least 1.
fn thread_count(text: &str) -> Result<usize, String> {
    match text.parse() {
        Ok(0) => Err("must be >= 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("{e}")),
    }
}

fn dispatch(command: Command) -> Result<(), SimError> {
    match command {
        Command::Run(args) => run::run(args),
        Command::Scenes => check::scenes(),
        Command::OdeModel(args) => ode_model::ode_model(args),
        Command::Baseline(args) => baseline::baseline(args),
        Command::Bench(args) => bench::bench(args),
        Command::Validate(args) => validate::validate(args),
        Command::Stress(args) => stress::stress(args),
        Command::FrontCase(args) => front_case::front_case(args),
        Command::Show(args) => check::show(args),
        Command::Check(args) => check::check(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn a_bad_mode_is_refused_with_the_valid_ones() {
        let err = Cli::try_parse_from(["surf-sim", "baseline", "--mode", "bogus"])
            .err()
            .expect("bogus is no mode");
        let text = err.to_string();
        assert!(
            text.contains("--mode") && text.contains("ode, none, constant"),
            "{text}"
        );
    }

    #[test]
    fn zero_threads_is_refused() {
        assert!(Cli::try_parse_from(["surf-sim", "--threads", "0", "scenes"]).is_err());
    }
}
