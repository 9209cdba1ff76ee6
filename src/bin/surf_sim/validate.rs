//! `validate`: the validation problems against their references at three resolutions each,
//! with the error, the observed order of convergence and the wall time, printed and written as
//! CSV (docs/validation.md). The 3D resolution studies are long: `--full`.
//!
//! Each case ends with a verdict against the tolerance its test in `tests/` asserts (see
//! [`Verdict`]), at the spacings that test runs; the other spacings are the resolution study,
//! printed only. A case without a tolerance is reported only. The command ends with a summary
//! and exits with status 1 when a case fails.

use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use surf_env::scene::SceneConfig;
use surf_env::tools::validation::resolution::{at_spacing, observed_orders, rms_relative};
use surf_env::tools::validation::{buchner, dam_break, floating_box, hydrostatic, limits};
use surf_env::{SimError, Simulation, D2, D3};

use crate::verdict::{summary, Verdict};

#[derive(Args)]
pub struct ValidateArgs {
    /// Output folder.
    #[arg(long, default_value = "out/validation")]
    out: PathBuf,
    /// Override a value of every validation scene, e.g. --set fluid.h=0.01.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run only these cases: names matched exactly, comma-separated, `*` matching any run of
    /// characters (e.g. `--only dam_break_2d`, `--only 'floating_*'`). Without it, every case.
    #[arg(long, value_name = "NAMES")]
    only: Option<String>,
    /// Also run the long resolution studies (3D at three spacings, the finer Buchner runs,
    /// the floating box and board at dx 0.005): about 15 minutes on two cores, plus about
    /// 7 for the board and 30 for the board's finest spacings (down to 0.00125) in the
    /// smaller channel of `floating_board_2d_small`.
    #[arg(long)]
    full: bool,
}

/// A case's spacings: the scene's, a coarser and a finer one (3D: only the scene's unless --full).
fn spacings(base: f64, factors: &[f64], full: bool, quick: usize) -> Vec<f64> {
    let n = if full { factors.len() } else { quick };
    factors[..n].iter().map(|f| base * f).collect()
}

pub fn validate(args: ValidateArgs) -> Result<(), SimError> {
    let out = args.out.as_path();
    std::fs::create_dir_all(out)
        .map_err(|e| SimError::io(format!("creating {}", out.display()), e))?;
    let patterns: Option<Vec<&str>> = args
        .only
        .as_deref()
        .map(|o| o.split(',').map(str::trim).collect());
    if let Some(patterns) = &patterns {
        check_patterns(patterns)?;
    }
    let wanted = |name: &str| {
        patterns
            .as_ref()
            .is_none_or(|ps| ps.iter().any(|p| glob_match(p, name)))
    };
    let load = |name: &str| {
        let source = std::env::var(format!("SURF_VALIDATE_{}", name.to_uppercase()))
            .unwrap_or(name.to_string());
        SceneConfig::load_with(&source, &args.set)
    };
    type Study = fn(&Path, &str, &SceneConfig, &[f64]) -> Result<Verdict, SimError>;
    let studies: [(&str, usize, Study); 4] = [
        ("hydrostatic_2d", 3, hydrostatic_study),
        ("hydrostatic_3d", 1, hydrostatic_study),
        ("dam_break_2d", 3, dam_break_study),
        ("dam_break_3d", 1, dam_break_study),
    ];
    let mut verdicts = vec![];
    // Spacings: the scene's, twice and half it; `quick` of them without --full.
    for (name, quick, study) in studies {
        if wanted(name) {
            let cfg = load(name)?;
            let dx = spacings(cfg.fluid.spacing, &[1.0, 2.0, 0.5], args.full, quick);
            verdicts.push(study(out, name, &cfg, &dx)?);
        }
    }
    if wanted("buchner_dam_break_2d") {
        let cfg = load("buchner_dam_break_2d")?;
        let dx = spacings(cfg.fluid.spacing, &[1.0, 2.0, 0.5], args.full, 2);
        verdicts.push(buchner_study(out, &cfg, &dx)?);
    }
    // The box, and the surf scenes' thin board (rho_b / rho0 = 0.1, draft one spacing); with
    // --full also the board's finest spacings (0.005, 0.0025, 0.00125) in a smaller channel.
    for (name, full_only) in [
        ("floating_box_2d", false),
        ("floating_board_2d", false),
        ("floating_board_2d_small", true),
    ] {
        if wanted(name) && (args.full || !full_only) {
            let cfg = load(name)?;
            verdicts.push(floating_box_study(out, name, &cfg, args.full)?);
        }
    }
    let (summary, failed) = summary(&verdicts);
    println!("{summary}");
    if failed {
        std::io::stdout().flush().ok();
        std::process::exit(1);
    }
    Ok(())
}

/// Every case `validate` knows, in the order it runs them.
pub const CASES: [&str; 8] = [
    "hydrostatic_2d",
    "hydrostatic_3d",
    "dam_break_2d",
    "dam_break_3d",
    "buchner_dam_break_2d",
    "floating_box_2d",
    "floating_board_2d",
    "floating_board_2d_small",
];

/// Fails, naming `--only` and the known cases, when a pattern matches none of them.
fn check_patterns(patterns: &[&str]) -> Result<(), SimError> {
    for p in patterns {
        if !CASES.iter().any(|c| glob_match(p, c)) {
            return Err(SimError::argument(
                "--only",
                format!(
                    "{p:?} matches no validation case (names match exactly, `*` any run of characters); the cases: {}",
                    CASES.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Whether `name` matches `pattern` whole, `*` standing for any run of characters.
fn glob_match(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            let Some(rest) = name.strip_prefix(head) else {
                return false;
            };
            // `*` takes 0, 1, ... characters of the rest; the tail must match what is left.
            (0..=rest.len())
                .filter(|&k| rest.is_char_boundary(k))
                .any(|k| glob_match(tail, &rest[k..]))
        }
    }
}

/// Whether two spacings are the same up to the rounding of `base * factor`.
fn same_spacing(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

fn write(out: &Path, name: &str, text: &str) -> Result<(), SimError> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(|e| SimError::io(format!("writing {}", path.display()), e))
}

/// Runs `f` on the scene in its dimension, timing it.
fn timed<T>(
    cfg: SceneConfig,
    f2: impl FnOnce(&mut Simulation<D2>) -> Result<T, SimError>,
    f3: impl FnOnce(&mut Simulation<D3>) -> Result<T, SimError>,
) -> Result<(T, f64), SimError> {
    let started = Instant::now();
    let value = match cfg.dimension {
        2 => f2(&mut Simulation::new(cfg)?)?,
        _ => f3(&mut Simulation::new(cfg)?)?,
    };
    Ok((value, started.elapsed().as_secs_f64()))
}

/// Sorted by spacing, coarse first, with the observed orders of `error`.
fn print_orders(label: &str, rows: &[(f64, f64)]) {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (dx, e): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
    if dx.len() > 1 {
        let orders: Vec<String> = observed_orders(&dx, &e)
            .iter()
            .map(|o| format!("{o:.2}"))
            .collect();
        println!("  {label}: observed order {}", orders.join(", "));
    }
}

/// Hydrostatic tolerance (`check_profile` of tests/validation_references.rs), at the scene's
/// spacing: every interior layer within 5 % of the weight above it, at least 5 such layers.
fn hydrostatic_study(
    out: &Path,
    name: &str,
    base: &SceneConfig,
    spacings: &[f64],
) -> Result<Verdict, SimError> {
    let mut verdict = Verdict::new(name);
    let surface = base.fluid_blocks[0].max[1];
    let (end, from) = (base.time.end, base.time.gravity_ramp + 0.2);
    println!(
        "{name}: pressure by fluid layer from the wall, time-averaged over t in [{from}, {end}] s, against the weight of the water above"
    );
    let mut csv = String::from("dx,layer,depth,mean_pressure,expected,relative_error,samples\n");
    let (mut inner_errors, mut first, mut wall) = (vec![], vec![], vec![]);
    for &dx in spacings {
        let cfg = at_spacing(base, dx)?;
        let h = cfg.fluid.h;
        let run =
            |s: &mut Simulation<_>| hydrostatic::layer_profile(s, 1, 0.0, surface, 9.81, from, end);
        let (r, seconds) = timed(cfg, run, |s: &mut Simulation<D3>| {
            hydrostatic::layer_profile(s, 1, 0.0, surface, 9.81, from, end)
        })?;
        let near: Vec<String> = r.layers[..6.min(r.layers.len())]
            .iter()
            .map(|b| format!("{:+.1}%", 100.0 * b.signed_error()))
            .collect();
        let interior: Vec<f64> = r
            .layers
            .iter()
            .filter(|b| b.depth - 0.5 * dx > 2.0 * h && b.depth < surface - 4.0 * h)
            .map(|b| b.relative_error())
            .collect();
        let inner = interior.iter().copied().fold(0.0, f64::max);
        if same_spacing(dx, base.fluid.spacing) {
            verdict.check(
                inner < limits::HYDROSTATIC_INTERIOR_ERROR,
                format!(
                    "dx {dx}: interior max error {:.2} % (limit < {} %)",
                    100.0 * inner,
                    100.0 * limits::HYDROSTATIC_INTERIOR_ERROR
                ),
            );
            verdict.check(
                interior.len() >= limits::HYDROSTATIC_MIN_INTERIOR_LAYERS,
                format!(
                    "dx {dx}: {} interior layers (limit >= {})",
                    interior.len(),
                    limits::HYDROSTATIC_MIN_INTERIOR_LAYERS
                ),
            );
        }
        println!(
            "  dx {dx}: layers 0-5 from the wall {}; interior (layers wholly 2h below the surface, 4h above the wall) max {:.2}%; wall probe {:.1} Pa vs rho0 g H {:.1} Pa ({:+.1}%); {seconds:.1} s wall",
            near.join(" "),
            100.0 * inner,
            r.wall_probe,
            r.wall_expected,
            100.0 * r.wall_error()
        );
        for b in &r.layers {
            csv += &format!(
                "{dx},{},{},{},{},{},{}\n",
                b.layer,
                b.depth,
                b.mean_pressure,
                b.expected,
                b.signed_error(),
                b.samples
            );
        }
        csv += &format!(
            "{dx},wall,{surface},{},{},{},\n",
            r.wall_probe,
            r.wall_expected,
            r.wall_error()
        );
        inner_errors.push((dx, inner));
        first.push((dx, r.layers[0].relative_error()));
        wall.push((dx, r.wall_error().abs()));
    }
    print_orders("interior max error", &inner_errors);
    print_orders("first-layer error", &first);
    print_orders("wall-probe error", &wall);
    write(out, &format!("{name}_pressure.csv"), &csv)?;
    Ok(verdict.printed())
}

/// Dam-break tolerance (`check_front`, `check_height` of tests/validation_references.rs), at
/// the scene's spacing: every front sample within 20 % and the front RMS under 15 %, the front
/// past Z = 3.5 at the end, the column height's RMS under 3.5 % in 2D and 7 % in 3D over at
/// least 10 samples.
fn dam_break_study(
    out: &Path,
    name: &str,
    base: &SceneConfig,
    spacings: &[f64],
) -> Result<Verdict, SimError> {
    let mut verdict = Verdict::new(name);
    let height_limit = if base.dimension == 2 {
        limits::COLUMN_RMS_ERROR_2D
    } else {
        limits::COLUMN_RMS_ERROR_3D
    };
    println!(
        "{name}: surge front Z = z/a (Table 2) and column height H = eta/2a (Table 6) against Martin & Moyce (1952), both at the fluid's edge (outermost centre + dx/2)"
    );
    let column = dam_break::Column::of_scene(base);
    let mut csv = String::from("dx,quantity,t_nondim,experiment,sph,relative_error\n");
    let (mut fronts, mut heights) = (vec![], vec![]);
    // Against PySPH's front (2D), at each spacing it was run at: (a / dx, RMS difference).
    let mut against_pysph: Vec<(f64, f64)> = vec![];
    for &dx in spacings {
        let cfg = at_spacing(base, dx)?;
        let (r, seconds) = timed(
            cfg,
            |s| dam_break::run(s, column),
            |s| dam_break::run(s, column),
        )?;
        let rms = |v: &[dam_break::Sample]| rms_relative(v.iter().map(|s| (s.sph, s.experiment)));
        let worst = r
            .front
            .iter()
            .map(|s| s.relative_error())
            .fold(0.0, f64::max);
        let last = r.front.last().map_or(f64::NAN, |s| s.sph);
        println!(
            "  a/{:.1}: front RMS {:.2}% (max {:+.1}%, Z(3.33) = {last:.3} vs 4.11); column height RMS {:.2}% over tau <= {:.2}; {seconds:.1} s wall",
            column.a / dx,
            100.0 * rms(&r.front),
            100.0 * worst,
            100.0 * rms(&r.height),
            r.height.last().map_or(0.0, |s| s.t_nondim),
        );
        let d = r.diagnose_front();
        let per_a = column.a / dx;
        if let Some(pysph) = (base.dimension == 2)
            .then(|| dam_break::pysph_front_2d(per_a))
            .flatten()
        {
            let difference = dam_break::front_difference(&r.front_series, &pysph);
            println!(
                "    against PySPH's stock WCSPH at a/{per_a:.1} (benchmarks/pysph/dam_break_2d.sh): front RMS difference {:.2}%",
                100.0 * difference
            );
            against_pysph.push((per_a, difference));
        }
        if same_spacing(dx, base.fluid.spacing) {
            let pct = |x: f64| 100.0 * x;
            let late = d.late_speed_sph / d.late_speed_experiment - 1.0;
            verdict.check(
                late.abs() < limits::FRONT_LATE_SPEED_ERROR,
                format!(
                    "a/{:.1}: late front speed {:+.1} % off the data's (limit < {} %)",
                    column.a / dx,
                    pct(late),
                    pct(limits::FRONT_LATE_SPEED_ERROR)
                ),
            );
            verdict.check(
                d.rms_at_best_shift < limits::FRONT_SHIFTED_RMS_ERROR,
                format!(
                    "front RMS once delayed by {:.3} in T: {:.2} % (limit < {} %; raw RMS {:.2} %, reported only)",
                    d.best_shift,
                    pct(d.rms_at_best_shift),
                    pct(limits::FRONT_SHIFTED_RMS_ERROR),
                    pct(rms(&r.front))
                ),
            );
            verdict.check(
                last > limits::FRONT_FINAL_Z,
                format!(
                    "front at the end Z = {last:.3} (limit > {})",
                    limits::FRONT_FINAL_Z
                ),
            );
            verdict.check(
                rms(&r.height) < height_limit && r.height.len() >= limits::COLUMN_MIN_SAMPLES,
                format!(
                    "column height RMS {:.2} % over {} samples (limit < {:.1} % over >= {})",
                    pct(rms(&r.height)),
                    r.height.len(),
                    pct(height_limit),
                    limits::COLUMN_MIN_SAMPLES
                ),
            );
        }
        println!(
            "    late front speed dZ/dT over T >= {:.1}: {:.3} vs the data's {:.3} ({:+.1}%); delayed by its best shift {:.3} in T, front RMS {:.2}%",
            dam_break::LATE_FROM,
            d.late_speed_sph,
            d.late_speed_experiment,
            100.0 * (d.late_speed_sph / d.late_speed_experiment - 1.0),
            d.best_shift,
            100.0 * d.rms_at_best_shift,
        );
        for (quantity, samples) in [("front", &r.front), ("height", &r.height)] {
            for s in samples {
                csv += &format!(
                    "{dx},{quantity},{},{},{},{}\n",
                    s.t_nondim,
                    s.experiment,
                    s.sph,
                    s.relative_error()
                );
            }
        }
        fronts.push((dx, rms(&r.front)));
        heights.push((dx, rms(&r.height)));
    }
    print_orders("front RMS", &fronts);
    print_orders("column height RMS", &heights);
    // Code to code at the finest resolution both ran.
    if let Some(&(per_a, difference)) = against_pysph.iter().max_by(|a, b| a.0.total_cmp(&b.0)) {
        verdict.check(
            difference < limits::FRONT_PYSPH_RMS_DIFFERENCE,
            format!(
                "a/{per_a:.1}: front against PySPH's, RMS difference {:.2} % (limit < {} %)",
                100.0 * difference,
                100.0 * limits::FRONT_PYSPH_RMS_DIFFERENCE
            ),
        );
    }
    write(out, &format!("{name}.csv"), &csv)?;
    Ok(verdict.printed())
}

/// Buchner's sensors against their records (`validation::buchner`), at each spacing: impact,
/// peak, plateau, RMS difference; the orders of the RMS. The verdict, at the finest spacing
/// run: P1's impact time within 5 % of the record's and its plateau within 15 %, P2 wet with
/// its impact within 10 % (the 6 mm point is reported only). The impacts are the first
/// crossings, as the issue states them; the smoothed ones (`Features::impact_time_smoothed`,
/// record and run alike) are printed beside them.
fn buchner_study(out: &Path, base: &SceneConfig, spacings: &[f64]) -> Result<Verdict, SimError> {
    let height = base.fluid_blocks[0].max[1] - base.fluid_blocks[0].min[1];
    println!(
        "buchner_dam_break_2d: pressure on the far wall, p/(rho g H) against Buchner (2002) P1 and P2 (digitised; see tests/data), sensors as 9 mm faces with tops at 0.160 and 0.584 m; P1_6mm a point 6 mm above the floor"
    );
    for sensor in &buchner::SENSORS {
        let f = buchner::Features::of(&buchner::record(sensor.record), sensor);
        println!(
            "  Buchner {} (for {}): impact at t sqrt(g/H) = {:.2} (smoothed {:.2}), peak {:.3}, plateau {:.3} over {:.1}-{:.1}",
            sensor.record,
            sensor.probe,
            f.impact_time,
            f.impact_time_smoothed,
            f.peak,
            f.plateau,
            sensor.plateau.0,
            sensor.plateau.1
        );
    }
    let mut csv = String::from("dx,sensor,t_sqrt_g_over_H,p_over_rho_g_H\n");
    let mut errors = vec![vec![]; buchner::SENSORS.len()];
    let mut finest: Option<(f64, buchner::BuchnerResult)> = None;
    for &dx in spacings {
        let cfg = at_spacing(base, dx)?;
        let started = Instant::now();
        let r = buchner::run(&mut Simulation::<D2>::new(cfg)?, height)?;
        let stopped = r.stopped.as_ref().map_or(String::new(), |(t, why)| {
            format!("; STOPPED at t sqrt(g/H) = {t:.2}: {why}")
        });
        println!(
            "  H/{:.0}: {:.1} s wall{stopped}",
            height / dx,
            started.elapsed().as_secs_f64()
        );
        for (k, s) in r.sensors.iter().enumerate() {
            let relative = |sph: f64, exp: f64| 100.0 * (sph / exp - 1.0);
            println!(
                "    {:>6}: impact {:.2} ({:+.1} %; smoothed {:.2}, {:+.1} %), peak {:.3}, plateau {:.3} ({:+.1} %); RMS difference over the record {:.3} rho g H",
                s.sensor.probe,
                s.sph.impact_time,
                relative(s.sph.impact_time, s.experiment.impact_time),
                s.sph.impact_time_smoothed,
                relative(s.sph.impact_time_smoothed, s.experiment.impact_time_smoothed),
                s.sph.peak,
                s.sph.plateau,
                relative(s.sph.plateau, s.experiment.plateau),
                s.rms_difference,
            );
            for (t, p) in &s.signal {
                csv += &format!("{dx},{},{t},{p}\n", s.sensor.probe);
            }
            if r.stopped.is_none() {
                errors[k].push((dx, s.rms_difference));
            }
        }
        if r.stopped.is_none() && finest.as_ref().is_none_or(|(f, _)| dx < *f) {
            finest = Some((dx, r));
        }
    }
    for (sensor, errors) in buchner::SENSORS.iter().zip(&errors) {
        print_orders(&format!("{} RMS difference", sensor.probe), errors);
    }
    write(out, "buchner_dam_break_2d_sensors.csv", &csv)?;
    let mut verdict = Verdict::new("buchner_dam_break_2d");
    let Some((dx, r)) = finest else {
        verdict.check(false, "no run reached the end".into());
        return Ok(verdict.printed());
    };
    let at = format!("H/{:.0}", height / dx);
    let (p1, p2) = (r.sensor("P1"), r.sensor("P2"));
    let mut within = |sph: f64, exp: f64, limit: f64, what: &str| {
        let e = (sph / exp - 1.0).abs();
        verdict.check(
            e < limit,
            format!(
                "{what} at {at}: {sph:.3} against {exp:.3}, {:.1} % (limit < {:.0} %)",
                100.0 * e,
                100.0 * limit
            ),
        );
    };
    within(
        p1.sph.impact_time,
        p1.experiment.impact_time,
        limits::BUCHNER_IMPACT_TIME_ERROR,
        "P1 impact time",
    );
    within(
        p1.sph.plateau,
        p1.experiment.plateau,
        limits::BUCHNER_PLATEAU_ERROR,
        "P1 plateau",
    );
    if p2.sph.wet() {
        within(
            p2.sph.impact_time,
            p2.experiment.impact_time,
            limits::BUCHNER_P2_IMPACT_TIME_ERROR,
            "P2 impact time",
        );
    } else {
        verdict.check(
            false,
            format!(
                "P2 at {at}: dry (never above 0.1 rho g H), the record's wet from {:.2}",
                p2.experiment.impact_time
            ),
        );
    }
    Ok(verdict.printed())
}

/// Floating-body tolerances. The box (`a_floating_box_settles_at_its_draft_and_stays_upright`
/// of tests/validation_references.rs) at dx 0.02 and 0.01: draft within 3 %, heave period
/// between the linear one and 2.5 times it, |roll| under 0.1 rad. The thin board
/// (`a_free_board_floats_at_archimedes_draft_against_the_far_field_surface` of tests/board.rs)
/// at every spacing from 0.01 down: draft within 5 % (0.5 mm) of Archimedes'; coarser, the
/// board rides on the water's first layer (docs/validation.md), printed only.
fn floating_box_study(
    out: &Path,
    name: &str,
    base: &SceneConfig,
    full: bool,
) -> Result<Verdict, SimError> {
    let mut verdict = Verdict::new(name);
    let is_box = name.starts_with("floating_box");
    let board = base.board.as_ref().ok_or_else(|| {
        SimError::scene(
            "board",
            format!("{name}: a floating-body case needs a [board] section"),
        )
    })?;
    let (height, width) = (board.size[0], board.size[1]);
    let ratio = board.density / base.fluid.rho0;
    let linear = floating_box::LinearHydrostatics::of(width, height, ratio, 9.81);
    println!(
        "{name}: a {width} x {height} m body at rho_b/rho0 = {ratio} against linear hydrostatics: draft {:.4} m, KB {:.4} KG {:.4} BM {:.4} GM {:.4} m; heave period {:.3} s, roll period {:.3} s (both without added mass)",
        linear.draft, linear.kb, linear.kg, linear.bm, linear.gm, linear.heave_period, linear.roll_period
    );
    let mut csv = String::from(
        "dx,draft,residual_heave,draft_linear,heave_period,heave_period_linear,max_roll,final_roll\n",
    );
    let mut errors = vec![];
    let factors: &[f64] = if full { &[2.0, 1.0, 0.5] } else { &[2.0, 1.0] };
    for &dx in &spacings(base.fluid.spacing, factors, true, 0) {
        let started = Instant::now();
        let (r, series) =
            floating_box::run_with_series(&mut Simulation::<D2>::new(at_spacing(base, dx)?)?)?;
        let mut samples = String::from("t,underside,far_field_surface,draft,inclination\n");
        for s in series {
            samples += &format!(
                "{},{},{},{},{}\n",
                s.time,
                s.underside,
                s.surface,
                s.surface - s.underside,
                s.inclination
            );
        }
        write(out, &format!("{name}_dx{dx}_series.csv"), &samples)?;
        // A period only where the heave stood above its noise for two crossings; it is
        // bounded below by the period without added mass, not compared with one that has it.
        let period = if r.heave_period.is_finite() {
            format!(
                "heave period {:.3} s over {} crossings above noise ({:+.0}% vs no added mass, its floor)",
                r.heave_period,
                r.heave_crossings,
                100.0 * (r.heave_period / linear.heave_period - 1.0)
            )
        } else {
            format!(
                "heave period not read (fewer than two crossings above the noise of +-{:.3} mm)",
                1e3 * r.heave_noise
            )
        };
        println!(
            "  dx {dx}: draft {:.4} m (mean over whole heave periods: {:+.1}%; heave left +-{:.2} mm), {period}, max |roll| {:.4} rad; {:.1} s wall",
            r.draft,
            100.0 * (r.draft / linear.draft - 1.0),
            1e3 * r.residual_heave,
            r.max_roll,
            started.elapsed().as_secs_f64()
        );
        csv += &format!(
            "{dx},{},{},{},{},{},{},{}\n",
            r.draft,
            r.residual_heave,
            linear.draft,
            r.heave_period,
            linear.heave_period,
            r.max_roll,
            r.final_roll
        );
        let draft_error = (r.draft / linear.draft - 1.0).abs();
        if is_box && (same_spacing(dx, 0.02) || same_spacing(dx, 0.01)) {
            verdict.check(
                draft_error < limits::BOX_DRAFT_ERROR,
                format!(
                    "dx {dx}: draft error {:.2} % (limit < {} %)",
                    100.0 * draft_error,
                    100.0 * limits::BOX_DRAFT_ERROR
                ),
            );
            let period = r.heave_period / linear.heave_period;
            verdict.check(
                period > 1.0 && period < limits::BOX_HEAVE_PERIOD_RATIO,
                format!(
                    "dx {dx}: heave period {period:.2} x the linear one (limit in (1, {}))",
                    limits::BOX_HEAVE_PERIOD_RATIO
                ),
            );
            verdict.check(
                r.max_roll < limits::BOX_MAX_ROLL,
                format!(
                    "dx {dx}: max |roll| {:.4} rad (limit < {})",
                    r.max_roll,
                    limits::BOX_MAX_ROLL
                ),
            );
        } else if !is_box && (dx < 0.01 || same_spacing(dx, 0.01)) {
            verdict.check(
                draft_error < limits::BOARD_DRAFT_ERROR,
                format!(
                    "dx {dx}: draft error {:.2} % (limit < {} %)",
                    100.0 * draft_error,
                    100.0 * limits::BOARD_DRAFT_ERROR
                ),
            );
        }
        errors.push((dx, draft_error));
    }
    print_orders("draft error", &errors);
    write(out, &format!("{name}.csv"), &csv)?;
    Ok(verdict.printed())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacings_match_up_to_rounding() {
        assert!(same_spacing(0.01 * 2.0, 0.02) && same_spacing(0.0025 * 2.0, 0.005));
        assert!(!same_spacing(0.01, 0.0125));
    }

    #[test]
    fn only_matches_names_exactly_or_by_glob() {
        assert!(glob_match("dam_break_2d", "dam_break_2d"));
        // The Buchner case contains "dam_break_2d" but is not it.
        assert!(!glob_match("dam_break_2d", "buchner_dam_break_2d"));
        assert!(glob_match("*dam_break_2d", "buchner_dam_break_2d"));
        assert!(glob_match("floating_*", "floating_board_2d_small"));
        assert!(!glob_match("floating_*_2d", "floating_board_2d_small"));
        assert!(glob_match("*", "hydrostatic_3d"));
        assert!(check_patterns(&["dam_break_2d", "floating_*"]).is_ok());
        let e = check_patterns(&["dam_break"]).unwrap_err().to_string();
        assert!(e.contains("--only") && e.contains("dam_break_2d"), "{e}");
    }
}
