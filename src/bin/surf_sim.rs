//! `surf-sim`: run, inspect and validate scenes from the command line.

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use surf_env::diagnostics::Diagnostics;
use surf_env::output::write_pvd;
use surf_env::scene::{builtin_names, SceneConfig};
use surf_env::{AnySimulation, SimError};

#[derive(Parser)]
#[command(
    name = "surf-sim",
    version,
    about = "SPH surf simulator (Septiawan 2018): run and inspect scenes"
)]
struct Cli {
    /// Worker threads (default: all cores). Results are bitwise the same for any count.
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (a built-in name or a .toml path) and write diagnostics and frames.
    Run {
        scene: String,
        /// Override a scene value, e.g. --set fluid.h=0.026 (repeatable; values are TOML).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// End time in seconds (default: the scene's time.end).
        #[arg(long)]
        end: Option<f64>,
        /// Output folder (default: out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulated time between diagnostics rows (default: the scene's output.every).
        #[arg(long)]
        every: Option<f64>,
        /// Also write a VTK frame (.vtu) every this many diagnostics rows (0: no frames).
        #[arg(long, default_value_t = 0)]
        frames: u64,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// List the built-in scenes.
    Scenes,
    /// The paper's linearised model (2.8) solved directly (Figure 8): Z, V, theta against time
    /// for each controller mu, with mu_actual = 20 and Z~ = -0.5; writes one CSV per mu.
    OdeModel {
        /// Controller mu values (comma-separated); default Table 1's set.
        #[arg(long, value_delimiter = ',')]
        mu: Vec<f64>,
        /// The system's actual mu of (2.8).
        #[arg(long, default_value_t = 20.0)]
        mu_actual: f64,
        /// mu_0 of (2.8) (not given by the paper); default g sin(pi/18).
        #[arg(long)]
        mu_0: Option<f64>,
        #[arg(long, default_value_t = -0.5, allow_hyphen_values = true)]
        target_z: f64,
        #[arg(long, default_value_t = -0.07, allow_hyphen_values = true)]
        theta_tilde: f64,
        /// Initial (Z, V, theta).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "-0.27,0,0",
            allow_hyphen_values = true
        )]
        start: Vec<f64>,
        #[arg(long, default_value_t = 10.0)]
        end: f64,
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        #[arg(long, default_value = "out/ode_model")]
        out: PathBuf,
    },
    /// The paper's experiment: relax the flow once (cached), then run the controlled board for
    /// each target Z~ and print the average positional error (4.1) per target and its mean (4.2).
    Baseline {
        /// A scene with a [board] and a [control] section.
        #[arg(default_value = "surf_board_2d")]
        scene: String,
        /// Control mode: ode (the paper's controller), none (equal feet), constant (T held at
        /// --ratio: the open-loop plant).
        #[arg(long, default_value = "ode")]
        mode: String,
        /// T of (2.13) for --mode constant.
        #[arg(long, allow_hyphen_values = true)]
        ratio: Option<f64>,
        /// Targets Z~ (comma-separated); default the paper's set.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        targets: Vec<f64>,
        /// Seconds of control after the release (the paper: 10).
        #[arg(long, default_value_t = 10.0)]
        duration: f64,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output folder for board_<Z~>.csv and results.csv / results.md.
        #[arg(long, default_value = "out/baseline")]
        out: PathBuf,
        /// Folder of the relaxed-flow snapshots.
        #[arg(long, default_value = "out/cache")]
        cache: PathBuf,
        #[arg(long)]
        quiet: bool,
    },
    /// Time steps of a scene at several thread counts: point-steps per second and the time of
    /// each phase (neighbour search, density, forces, integration, boundaries).
    Bench {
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
    },
    /// Validate the solver: hydrostatic pressure (2D, 3D) and dam-break front (2D, 3D) against
    /// their references; writes CSV tables to the output folder.
    Validate {
        /// Output folder.
        #[arg(long, default_value = "out/validation")]
        out: PathBuf,
        /// Override a value of every validation scene, e.g. --set fluid.h=0.01.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Run only the cases whose name contains this.
        #[arg(long)]
        only: Option<String>,
    },
    /// Print a scene as TOML with every default filled in.
    Show { scene: String },
    /// Validate a scene and print its point counts.
    Check {
        scene: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: invalid argument `--threads`: must be >= 1");
            return ExitCode::from(2);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<(), SimError> {
    match command {
        Command::Scenes => {
            for name in builtin_names() {
                let s = SceneConfig::load(name)?;
                println!("{name:<18} {}D  {}", s.dimension, s.description);
            }
            Ok(())
        }
        Command::Baseline {
            scene,
            mode,
            ratio,
            targets,
            duration,
            set,
            out,
            cache,
            quiet,
        } => baseline(
            &scene, &mode, ratio, targets, duration, &set, &out, &cache, quiet,
        ),
        Command::OdeModel {
            mu,
            mu_actual,
            mu_0,
            target_z,
            theta_tilde,
            start,
            end,
            dt,
            out,
        } => ode_model(
            &mu,
            mu_actual,
            mu_0,
            target_z,
            theta_tilde,
            &start,
            end,
            dt,
            &out,
        ),
        Command::Bench {
            scene,
            steps,
            threads,
            compare_reorder,
            set,
        } => bench(&scene, steps, &threads, compare_reorder, &set),
        Command::Validate { out, set, only } => validate(&out, &set, only.as_deref()),
        Command::Show { scene } => {
            print!("{}", SceneConfig::load(&scene)?.to_toml());
            Ok(())
        }
        Command::Check { scene, set } => {
            let sim = AnySimulation::new(SceneConfig::load_with(&scene, &set)?)?;
            let d = sim.diagnostics();
            let c = sim.config();
            println!(
                "{}: {}D, {} points (fluid {}, wall {}, inflow ghosts {}), dt {} (CFL limit {:.3e}), {} steps to t = {}",
                c.name,
                c.dimension,
                sim.point_count(),
                d.fluid,
                d.wall,
                d.inflow_ghost,
                c.time.dt,
                c.cfl_dt(),
                (c.time.end / c.time.dt).round(),
                c.time.end
            );
            Ok(())
        }
        Command::Run {
            scene,
            set,
            end,
            out,
            every,
            frames,
            quiet,
        } => run_scene(
            SceneConfig::load_with(&scene, &set)?,
            end,
            out,
            every,
            frames,
            quiet,
        ),
    }
}

fn run_scene(
    config: SceneConfig,
    end: Option<f64>,
    out: Option<PathBuf>,
    every: Option<f64>,
    frames: u64,
    quiet: bool,
) -> Result<(), SimError> {
    let end = end.unwrap_or(config.time.end);
    if !(end.is_finite() && end >= 0.0) {
        return Err(SimError::argument(
            "--end",
            format!("must be finite and >= 0, got {end}"),
        ));
    }
    let every = every.unwrap_or(config.output.every);
    if !(every.is_finite() && every > 0.0) {
        return Err(SimError::argument(
            "--every",
            format!("must be > 0, got {every}"),
        ));
    }
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&config.name));
    std::fs::create_dir_all(&out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    let mut sim = AnySimulation::new(config)?;
    let dt = sim.dt();
    let steps_per_row = ((every / dt).round() as u64).max(1);
    let total_steps = (end / dt).round() as u64;

    let csv_path = out.join("diagnostics.csv");
    let mut csv = std::fs::File::create(&csv_path)
        .map_err(|e| SimError::io(format!("creating {}", csv_path.display()), e))?;
    let write_row = |csv: &mut std::fs::File, d: &Diagnostics| {
        writeln!(csv, "{}", d.csv_row()).map_err(|e| SimError::io("writing diagnostics.csv", e))
    };
    writeln!(csv, "{}", Diagnostics::CSV_HEADER)
        .map_err(|e| SimError::io("writing diagnostics.csv", e))?;
    write_row(&mut csv, &sim.diagnostics())?;
    let mut frame_list = Vec::new();
    let write_frame =
        |sim: &AnySimulation, frame_list: &mut Vec<(f64, String)>| -> Result<(), SimError> {
            let name = format!("frame_{:05}.vtu", frame_list.len());
            sim.write_vtu(&out.join(&name))?;
            frame_list.push((sim.time(), name));
            write_pvd(&out.join("frames.pvd"), frame_list)
        };
    if frames > 0 {
        write_frame(&sim, &mut frame_list)?;
    }

    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total_steps)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps  t = {msg}  eta {eta}",
        )
        .expect("valid template"),
    );
    let started = std::time::Instant::now();
    let mut rows = 0u64;
    let mut board_csv = match sim.board_row() {
        Some((header, _)) => {
            let path = out.join("board.csv");
            let mut f = std::fs::File::create(&path)
                .map_err(|e| SimError::io(format!("creating {}", path.display()), e))?;
            writeln!(f, "{header}").map_err(|e| SimError::io("writing board.csv", e))?;
            Some(f)
        }
        None => None,
    };
    let result = (|| -> Result<(), SimError> {
        while sim.steps() < total_steps {
            sim.step()?;
            bar.inc(1);
            if let (Some(f), Some((_, row))) = (board_csv.as_mut(), sim.board_row()) {
                writeln!(f, "{row}").map_err(|e| SimError::io("writing board.csv", e))?;
            }
            if sim.board_outside() {
                bar.println(format!(
                    "the board left the domain at t = {:.4} s: stopping",
                    sim.time()
                ));
                break;
            }
            if sim.steps() % steps_per_row == 0 || sim.steps() == total_steps {
                bar.set_message(format!("{:.4} s", sim.time()));
                write_row(&mut csv, &sim.diagnostics())?;
                rows += 1;
                if frames > 0 && rows % frames == 0 {
                    write_frame(&sim, &mut frame_list)?;
                }
            }
        }
        Ok(())
    })();
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    result?;
    let d = sim.diagnostics();
    let t = sim.timings();
    let points = sim.point_count();
    println!(
        "{}: t = {:.4} s in {} steps, wall {:.1} s ({:.3e} point-steps/s at the final {} points)",
        sim.config().name,
        sim.time(),
        sim.steps(),
        wall,
        points as f64 * sim.steps() as f64 / wall.max(1e-9),
        points
    );
    println!(
        "final: fluid {} wall {} inflow ghosts {} outflow ghosts {} | inserted {} removed {} | mass {:.6e} KE {:.6e} max|rho/rho0-1| {:.3e} max speed {:.3}",
        d.fluid, d.wall, d.inflow_ghost, d.outflow_ghost, d.counters.inflow_to_fluid, d.counters.removed, d.fluid_mass, d.kinetic_energy, d.max_density_error, d.max_speed
    );
    println!(
        "phases: neighbours {:.2} s, density {:.2} s, forces {:.2} s, integrate {:.2} s, boundaries {:.2} s",
        t.neighbours.as_secs_f64(),
        t.density.as_secs_f64(),
        t.forces.as_secs_f64(),
        t.integrate.as_secs_f64(),
        t.boundaries.as_secs_f64()
    );
    println!("wrote {}", csv_path.display());
    Ok(())
}

fn validate(out: &std::path::Path, set: &[String], only: Option<&str>) -> Result<(), SimError> {
    use surf_env::validation::{dam_break, hydrostatic};
    use surf_env::{Simulation, D2, D3};
    std::fs::create_dir_all(out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    let wanted = |name: &str| only.is_none_or(|o| name.contains(o));
    let write = |name: &str, text: String| -> Result<(), SimError> {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))
    };
    for (name, dim) in [("hydrostatic_2d", 2), ("hydrostatic_3d", 3)] {
        if !wanted(name) {
            continue;
        }
        let source = std::env::var(format!("SURF_VALIDATE_{}", name.to_uppercase()))
            .unwrap_or(name.to_string());
        let cfg = SceneConfig::load_with(&source, set)?;
        let surface = cfg.fluid_blocks[0].max[1];
        let (end, from) = (cfg.time.end, cfg.time.gravity_ramp + 0.2);
        let started = std::time::Instant::now();
        let bins = if dim == 2 {
            hydrostatic::averaged_profile(
                &mut Simulation::<D2>::new(cfg)?,
                1,
                surface,
                9.81,
                from,
                end,
            )?
        } else {
            hydrostatic::averaged_profile(
                &mut Simulation::<D3>::new(cfg)?,
                1,
                surface,
                9.81,
                from,
                end,
            )?
        };
        let mut csv = String::from("depth,mean_pressure,expected,relative_error,samples\n");
        println!(
            "{name}: time-averaged pressure over t in [{from}, {end}] s ({:.1} s wall)",
            started.elapsed().as_secs_f64()
        );
        println!(
            "  {:>8} {:>12} {:>12} {:>9}",
            "depth", "p_sph", "rho0 g d", "rel.err"
        );
        for b in &bins {
            csv += &format!(
                "{},{},{},{},{}\n",
                b.depth,
                b.mean_pressure,
                b.expected,
                b.relative_error(),
                b.samples
            );
            println!(
                "  {:>8.4} {:>12.2} {:>12.2} {:>8.2}%",
                b.depth,
                b.mean_pressure,
                b.expected,
                100.0 * b.relative_error()
            );
        }
        write(&format!("{name}_pressure.csv"), csv)?;
    }
    for (name, dim) in [("dam_break_2d", 2), ("dam_break_3d", 3)] {
        if !wanted(name) {
            continue;
        }
        let cfg = SceneConfig::load_with(name, set)?;
        let a = cfg.fluid_blocks[0].max[0] - cfg.fluid_blocks[0].min[0];
        let started = std::time::Instant::now();
        let samples = if dim == 2 {
            dam_break::surge_front(&mut Simulation::<D2>::new(cfg)?, a, 9.81, 0, 1, 0.0, 0.0)?
        } else {
            dam_break::surge_front(&mut Simulation::<D3>::new(cfg)?, a, 9.81, 0, 1, 0.0, 0.0)?
        };
        let mut csv = String::from("T,Z_martin_moyce,Z_sph,relative_error\n");
        println!(
            "{name}: surge front Z = z/a against Martin & Moyce (1952) Table 2 ({:.1} s wall)",
            started.elapsed().as_secs_f64()
        );
        println!("  {:>6} {:>8} {:>8} {:>9}", "T", "Z_MM", "Z_SPH", "rel.err");
        let mut sum2 = 0.0;
        for s in &samples {
            let rel = (s.z_sph - s.z_experiment) / s.z_experiment;
            sum2 += rel * rel;
            csv += &format!("{},{},{},{}\n", s.t_nondim, s.z_experiment, s.z_sph, rel);
            println!(
                "  {:>6.2} {:>8.3} {:>8.3} {:>8.2}%",
                s.t_nondim,
                s.z_experiment,
                s.z_sph,
                100.0 * rel
            );
        }
        println!(
            "  RMS relative error {:.2}%",
            100.0 * (sum2 / samples.len() as f64).sqrt()
        );
        write(&format!("{name}_front.csv"), csv)?;
    }
    Ok(())
}

fn bench(
    scene: &str,
    steps: u64,
    threads: &[usize],
    compare_reorder: bool,
    set: &[String],
) -> Result<(), SimError> {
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

#[allow(clippy::too_many_arguments)]
fn baseline(
    scene: &str,
    mode: &str,
    ratio: Option<f64>,
    targets: Vec<f64>,
    duration: f64,
    set: &[String],
    out: &std::path::Path,
    cache: &std::path::Path,
    quiet: bool,
) -> Result<(), SimError> {
    if !["ode", "none", "constant"].contains(&mode) {
        return Err(SimError::argument(
            "--mode",
            format!("must be `ode`, `none` or `constant`, got `{mode}`"),
        ));
    }
    let mut overrides = set.to_vec();
    match (mode, ratio) {
        ("constant", Some(t)) if t.is_finite() => {
            overrides.push("control.mode=\"external\"".into());
            overrides.push(format!("control.external_t={t:?}"));
        }
        ("constant", _) => {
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
        _ => overrides.push(format!("control.mode=\"{mode}\"")),
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::argument(
            "--duration",
            format!("must be > 0, got {duration}"),
        ));
    }
    let targets = if targets.is_empty() {
        surf_env::metrics::PAPER_TARGETS.to_vec()
    } else {
        targets
    };
    if let Some(t) = targets.iter().find(|t| !t.is_finite()) {
        return Err(SimError::argument(
            "--targets",
            format!("must be finite, got {t}"),
        ));
    }
    let config = SceneConfig::load_with(scene, &overrides)?;
    if config.board.is_none() || config.control.is_none() {
        return Err(SimError::argument(
            "scene",
            format!("`{scene}` needs a [board] and a [control] section (try surf_board_2d)"),
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    match config.dimension {
        2 => baseline_dim::<surf_env::D2>(config, mode, &targets, duration, out, cache, quiet),
        _ => baseline_dim::<surf_env::D3>(config, mode, &targets, duration, out, cache, quiet),
    }
}

fn baseline_dim<D: surf_env::Dim>(
    config: SceneConfig,
    mode: &str,
    targets: &[f64],
    duration: f64,
    out: &std::path::Path,
    cache: &std::path::Path,
    quiet: bool,
) -> Result<(), SimError> {
    use indicatif::MultiProgress;
    use rayon::prelude::*;
    use surf_env::episode::{run_controlled, Outcome};
    use surf_env::Simulation;

    let style = ProgressStyle::with_template(
        "{prefix:>12} [{elapsed_precise}] {bar:36} {pos}/{len} steps  eta {eta}",
    )
    .expect("valid template");
    let multi = if quiet {
        MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let relax_bar = multi.add(
        ProgressBar::new(0)
            .with_style(style.clone())
            .with_prefix("relaxation"),
    );
    let started = std::time::Instant::now();
    let (relaxed, cached) = surf_env::relax::relaxed::<D>(config.clone(), cache, |step, total| {
        relax_bar.set_length(total);
        relax_bar.set_position(step);
    })?;
    relax_bar.finish_and_clear();
    let relax_wall = started.elapsed().as_secs_f64();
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
    let header = surf_env::coupling::Board::<D>::csv_header();
    let mut table = String::new();
    let mut csv =
        String::from("scene,mode,target_z,positional_error,outcome,end_time,steps,wall_seconds\n");
    table += &format!(
        "{} ({}D), mode {mode}, {duration} s of control after a {} s relaxation ({}{:.1} s wall)\n\n",
        config.name,
        D::N,
        config.board.as_ref().map(|b| b.release_time).unwrap_or(0.0),
        if cached { "cached snapshot, " } else { "" },
        relax_wall
    );
    table +=
        "| Z~ | eps_Z (4.1) | outcome | controlled time (s) | wall (s) |\n|---|---|---|---|---|\n";
    let mut errors = Vec::new();
    let mut complete = true;
    for r in results {
        let (target, res) = r?;
        let end_time = (res.z.len() - 1) as f64 * config.time.dt;
        let outcome = match &res.outcome {
            Outcome::Completed => "completed".to_string(),
            Outcome::LeftDomain { time } => format!("board left the domain at {time:.3} s"),
            Outcome::Capsized { time } => format!("capsized at {time:.3} s"),
            Outcome::BlowUp { step, time, cause } => {
                format!(
                    "blow-up at step {step} (t = {time:.3} s): {}",
                    cause.split(" has ").last().unwrap_or(cause)
                )
            }
        };
        complete &= res.outcome == Outcome::Completed;
        let e = res.positional_error.unwrap_or(f64::NAN);
        errors.push(e);
        table += &format!(
            "| {target:+.2} | {e:.3e}{} | {outcome} | {end_time:.3} | {:.1} |\n",
            if res.outcome == Outcome::Completed {
                ""
            } else {
                " *"
            },
            res.wall_seconds
        );
        csv += &format!(
            "{},{mode},{target},{e},\"{outcome}\",{end_time},{},{}\n",
            config.name,
            res.z.len() - 1,
            res.wall_seconds
        );
        let path = out.join(format!("board_{target:+.2}.csv"));
        let mut text = String::from(header);
        text.push('\n');
        for row in &res.rows {
            text += row;
            text.push('\n');
        }
        std::fs::write(&path, text)
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))?;
    }
    let mean = surf_env::metrics::mean_over_targets(&errors).unwrap_or(f64::NAN);
    table += &format!(
        "\nmean over Z~ (4.2): {mean:.3e}{}   (paper, 3D, mu = 5, theta~ = -0.07: 4.62e-2)\n",
        if complete { "" } else { " *" }
    );
    if !complete {
        table += "* over the part of the run before it ended early: not comparable with the paper's 10 s runs\n";
    }
    print!("{table}");
    std::fs::write(out.join("results.md"), &table)
        .map_err(|e| SimError::io("writing results.md", e))?;
    std::fs::write(out.join("results.csv"), csv)
        .map_err(|e| SimError::io("writing results.csv", e))?;
    println!("wrote {}", out.display());
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn ode_model(
    mus: &[f64],
    mu_actual: f64,
    mu_0: Option<f64>,
    target_z: f64,
    theta_tilde: f64,
    start: &[f64],
    end: f64,
    dt: f64,
    out: &std::path::Path,
) -> Result<(), SimError> {
    use surf_env::control::{LinearModel, OdeGains, DEFAULT_MU_0};
    if start.len() != 3 {
        return Err(SimError::argument(
            "--start",
            format!("expected Z,V,theta (3 values), got {}", start.len()),
        ));
    }
    let mus = if mus.is_empty() {
        vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
    } else {
        mus.to_vec()
    };
    std::fs::create_dir_all(out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    println!("linearised model (2.8): mu_actual = {mu_actual}, Z~ = {target_z}, theta~ = {theta_tilde}, mu_0 = {}", mu_0.unwrap_or(DEFAULT_MU_0));
    println!(
        "{:>6} {:>10} {:>10} {:>12} {:>12} {:>10}",
        "mu", "a", "b", "Z* (stat.)", "Z(end)", "theta*"
    );
    for &mu in &mus {
        let gains = OdeGains::from_poles([-3.0, -4.0, -5.0], mu)?;
        let model = LinearModel::new(
            mu_actual,
            0.0,
            0.0,
            mu_0.unwrap_or(DEFAULT_MU_0),
            gains,
            target_z,
            theta_tilde,
        )?;
        let samples = model.integrate_rk4([start[0], start[1], start[2]], dt, end)?;
        let stationary = model.stationary_point()?;
        let mut csv = String::from("t,z,v,theta\n");
        for s in &samples {
            csv += &format!("{},{},{},{}\n", s.t, s.z, s.v, s.theta);
        }
        let path = out.join(format!("mu_{mu}.csv"));
        std::fs::write(&path, csv)
            .map_err(|e| SimError::io(format!("writing {}", path.display()), e))?;
        let last = samples.last().expect("at least the start");
        println!(
            "{:>6} {:>10.4} {:>10.4} {:>12.5} {:>12.5} {:>10.5}",
            mu, gains.a, gains.b, stationary[0], last.z, stationary[2]
        );
    }
    println!("wrote {}", out.display());
    Ok(())
}
