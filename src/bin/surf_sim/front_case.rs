//! `front-case`: one point of the run-time-against-error front (`benchmarks/front.py`): a
//! validation problem or the surf scene at a spacing and time-step factor, under the numerics
//! given by `--set`, printed as one TOML document (error measures, wall time, how it ended).

use clap::{Args, ValueEnum};
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;
use surf_env::board::{run_controlled, Outcome};
use surf_env::scene::SceneConfig;
use surf_env::tools::validation::resolution::{at_spacing, rms_relative};
use surf_env::tools::validation::{dam_break, elliptical_drop, floating_box, hydrostatic};
use surf_env::{SimError, Simulation, D2};

#[derive(Clone, Copy, ValueEnum)]
enum Problem {
    #[value(name = "hydrostatic_2d")]
    Hydrostatic2d,
    #[value(name = "dam_break_2d")]
    DamBreak2d,
    #[value(name = "elliptical_drop_2d")]
    EllipticalDrop2d,
    #[value(name = "floating_box_2d")]
    FloatingBox2d,
    #[value(name = "surf_board_2d")]
    SurfBoard2d,
    #[value(name = "sheet_wave_2d")]
    SheetWave2d,
}

impl Problem {
    fn scene(self) -> &'static str {
        match self {
            Problem::Hydrostatic2d => "hydrostatic_2d",
            Problem::DamBreak2d => "dam_break_2d",
            Problem::EllipticalDrop2d => "elliptical_drop_2d",
            Problem::FloatingBox2d => "floating_box_2d",
            Problem::SurfBoard2d => "surf_board_2d",
            Problem::SheetWave2d => "sheet_wave_2d",
        }
    }
}

#[derive(Args)]
pub struct FrontCaseArgs {
    #[arg(value_enum)]
    problem: Problem,
    /// The lattice spacing as a multiple of the scene's (h and dt follow it).
    #[arg(long, default_value_t = 1.0)]
    dx_factor: f64,
    /// The time step as a multiple of the scene's at that spacing.
    #[arg(long, default_value_t = 1.0)]
    dt_factor: f64,
    /// Override a scene value (the numerics of the case), e.g. --set 'numerics.profile="robust"'.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The smoothing length as a multiple of the spacing (default: the scene's h/dx).
    #[arg(long)]
    h_over_dx: Option<f64>,
    /// Surf scenes: the target Z~ and the seconds of control after the release.
    #[arg(long, default_value_t = -0.2)]
    target: f64,
    #[arg(long, default_value_t = 10.0)]
    control_seconds: f64,
}

/// What one case measured. `stopped` is empty when the run reached its end.
#[derive(Serialize)]
struct CaseResult {
    problem: String,
    dx: f64,
    dt: f64,
    points: usize,
    steps: u64,
    wall_seconds: f64,
    /// CPU seconds of this (one-thread) process: the cost axis of the front, insensitive to
    /// other work on the machine.
    cpu_seconds: f64,
    stopped: String,
    /// Surf scenes: the board's Z every `z_every` seconds from the release on.
    z_every: f64,
    z: Vec<f64>,
    metrics: BTreeMap<String, f64>,
}

pub fn front_case(args: FrontCaseArgs) -> Result<(), SimError> {
    for (name, value) in [
        ("--dx-factor", args.dx_factor),
        ("--dt-factor", args.dt_factor),
    ] {
        if !(value.is_finite() && value > 0.0 && value <= 8.0) {
            return Err(SimError::argument(
                name,
                format!("must be in (0, 8], got {value}"),
            ));
        }
    }
    let mut base = SceneConfig::load_with(args.problem.scene(), &args.set)?;
    if let Some(ratio) = args.h_over_dx {
        if !(ratio.is_finite() && (0.5..=4.0).contains(&ratio)) {
            return Err(SimError::argument(
                "--h-over-dx",
                format!("must be in [0.5, 4], got {ratio}"),
            ));
        }
        base.fluid.h = ratio * base.fluid.spacing;
        base.validate()?;
    }
    let mut cfg = at_spacing(&base, base.fluid.spacing * args.dx_factor)?;
    cfg.time.dt *= args.dt_factor;
    if let Some(control) = cfg.control.as_mut() {
        control.target_z = args.target;
    }
    cfg.validate()?;
    let mut result = CaseResult {
        problem: args.problem.scene().to_string(),
        dx: cfg.fluid.spacing,
        dt: cfg.time.dt,
        points: 0,
        steps: 0,
        wall_seconds: 0.0,
        cpu_seconds: 0.0,
        stopped: String::new(),
        z_every: 0.0,
        z: vec![],
        metrics: BTreeMap::new(),
    };
    let mut sim = Simulation::<D2>::new(cfg.clone())?;
    result.points = sim.particles.len();
    let started = Instant::now();
    let cpu_start = process_cpu_seconds();
    let measured = match args.problem {
        Problem::Hydrostatic2d => hydrostatic_metrics(&mut sim, &base, &mut result.metrics),
        Problem::DamBreak2d => dam_break_metrics(&mut sim, &base, &mut result.metrics),
        Problem::EllipticalDrop2d => drop_metrics(&mut sim, &mut result.metrics),
        Problem::FloatingBox2d => box_metrics(&mut sim, &mut result.metrics),
        Problem::SurfBoard2d | Problem::SheetWave2d => surf_metrics(&mut sim, &args, &mut result),
    };
    result.wall_seconds = started.elapsed().as_secs_f64();
    result.cpu_seconds = process_cpu_seconds() - cpu_start;
    result.steps = sim.step;
    match measured {
        Ok(()) => {}
        Err(SimError::BlowUp { step, time, cause }) => {
            result.stopped = format!("blow-up at step {step}, t = {time:.4} s: {cause}");
        }
        Err(e) => return Err(e),
    }
    let text = toml::to_string(&result)
        .map_err(|e| SimError::argument("front-case", format!("serialising the result: {e}")))?;
    print!("{text}");
    Ok(())
}

/// CPU time of this process (all its threads); the wall clock where that is not available.
fn process_cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut t = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `t` is a valid timespec to write; the clock id is a constant libc knows.
        if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } == 0 {
            return t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64;
        }
    }
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

fn hydrostatic_metrics(
    sim: &mut Simulation<D2>,
    base: &SceneConfig,
    metrics: &mut BTreeMap<String, f64>,
) -> Result<(), SimError> {
    let surface = base.fluid_blocks[0].max[1];
    let (end, from) = (base.time.end, base.time.gravity_ramp + 0.2);
    let (dx, h) = (sim.config.fluid.spacing, sim.config.fluid.h);
    let r = hydrostatic::layer_profile(sim, 1, 0.0, surface, 9.81, from, end)?;
    // Every layer wholly more than 2h below the surface, the wall's own layer included.
    let below = |b: &&hydrostatic::PressureBin| b.depth - 0.5 * dx > 2.0 * h;
    let worst = r
        .layers
        .iter()
        .filter(below)
        .map(|b| b.relative_error())
        .fold(0.0, f64::max);
    let interior = r
        .layers
        .iter()
        .filter(below)
        .filter(|b| b.depth < surface - 4.0 * h)
        .map(|b| b.relative_error())
        .fold(0.0, f64::max);
    metrics.insert("worst_layer".into(), worst);
    metrics.insert("interior_max".into(), interior);
    metrics.insert("first_layer".into(), r.layers[0].relative_error());
    metrics.insert("wall_probe".into(), r.wall_error().abs());
    Ok(())
}

fn dam_break_metrics(
    sim: &mut Simulation<D2>,
    base: &SceneConfig,
    metrics: &mut BTreeMap<String, f64>,
) -> Result<(), SimError> {
    let r = dam_break::run(sim, dam_break::Column::of_scene(base))?;
    let rms = |v: &[dam_break::Sample]| rms_relative(v.iter().map(|s| (s.sph, s.experiment)));
    metrics.insert("front_rms".into(), rms(&r.front));
    metrics.insert("height_rms".into(), rms(&r.height));
    Ok(())
}

fn drop_metrics(
    sim: &mut Simulation<D2>,
    metrics: &mut BTreeMap<String, f64>,
) -> Result<(), SimError> {
    // The scene's drop: R = 1 m, A0 = 100 /s (scenes/elliptical_drop_2d.toml).
    let end = sim.config.time.end;
    let r = elliptical_drop::run(sim, 100.0, 1.0, end)?;
    // The largest error over the run, not the end's (docs/validation.md, "Elliptical drop").
    metrics.insert("semi_axis".into(), r.max_error);
    Ok(())
}

fn box_metrics(
    sim: &mut Simulation<D2>,
    metrics: &mut BTreeMap<String, f64>,
) -> Result<(), SimError> {
    let board = sim
        .config
        .board
        .clone()
        .expect("floating_box_2d has a board");
    let ratio = board.density / sim.config.fluid.rho0;
    let linear = floating_box::LinearHydrostatics::of(board.size[1], board.size[0], ratio, 9.81);
    let r = floating_box::run(sim)?;
    metrics.insert("draft".into(), (r.draft / linear.draft - 1.0).abs());
    metrics.insert(
        "heave_period".into(),
        r.heave_period / linear.heave_period - 1.0,
    );
    metrics.insert("max_roll".into(), r.max_roll);
    Ok(())
}

/// The board scene from rest: the relaxation (not cached: its time is part of the run's cost),
/// then `control_seconds` of the paper's controller at `target`. Z is sampled every 0.01 s;
/// the error against a reference run is computed by the front script.
fn surf_metrics(
    sim: &mut Simulation<D2>,
    args: &FrontCaseArgs,
    result: &mut CaseResult,
) -> Result<(), SimError> {
    let release = sim.board.as_ref().map_or(0.0, |b| b.release_time);
    while sim.time < release - 0.5 * sim.dt() {
        sim.step()?;
    }
    let episode = run_controlled(sim, args.control_seconds, |_| {})?;
    let every = (0.01 / sim.dt()).round().max(1.0) as usize;
    result.z_every = every as f64 * sim.dt();
    result.z = episode.z.iter().step_by(every).copied().collect();
    result.metrics.insert(
        "eps_4_1".into(),
        episode.positional_error.unwrap_or(f64::NAN),
    );
    let (ended, at) = match &episode.outcome {
        Outcome::Completed => (0.0, args.control_seconds),
        Outcome::LeftDomain { time } => (1.0, *time),
        Outcome::Capsized { time } => (2.0, *time),
        Outcome::BlowUp { time, .. } => (3.0, *time - release),
    };
    result.metrics.insert("end_kind".into(), ended);
    result.metrics.insert("control_seconds".into(), at);
    if let Outcome::BlowUp { step, time, cause } = &episode.outcome {
        result.stopped = format!("blow-up at step {step}, t = {time:.4} s: {cause}");
    }
    Ok(())
}
