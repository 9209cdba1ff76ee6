//! `run`: step a scene to its end time, writing diagnostics rows, the board's rows and VTK
//! frames, with a progress bar.

use crate::overrides::Overrides;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::PathBuf;
use surf_env::io::write_pvd;
use surf_env::scene::SceneConfig;
use surf_env::sph::Diagnostics;
use surf_env::{AnySimulation, SimError};

#[derive(Args)]
pub struct RunArgs {
    scene: String,
    #[command(flatten)]
    overrides: Overrides,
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
}

pub fn run(args: RunArgs) -> Result<(), SimError> {
    let RunArgs {
        scene,
        overrides,
        end,
        out,
        every,
        frames,
        quiet,
    } = args;
    let config = SceneConfig::load_with(&scene, &overrides.settings())?;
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
    // With an adaptive step the run and its rows go by simulated time, the bar in 1/1000 of it.
    let adaptive = sim.config().time.adaptive.is_some();
    let mut next_row = every;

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
        ProgressBar::new(if adaptive { 1000 } else { total_steps })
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
        Some((header, _)) => Some(create_csv(&out, "board.csv", header)?),
        None => None,
    };
    // Pressure probes, sampled with the diagnostics rows (every `every` of simulated time).
    let mut probe_csv = match sim.probe_row() {
        Some((header, row)) => Some(create_csv(&out, "probes.csv", &format!("{header}\n{row}"))?),
        None => None,
    };
    let result = (|| -> Result<(), SimError> {
        let finished = |sim: &AnySimulation| match adaptive {
            true => sim.time() >= end - 1e-9 * end,
            false => sim.steps() >= total_steps,
        };
        while !finished(&sim) {
            sim.step()?;
            match adaptive {
                true => bar.set_position((1000.0 * sim.time() / end) as u64),
                false => bar.inc(1),
            }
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
            let row_due = match adaptive {
                true => sim.time() >= next_row - 1e-9 * every || finished(&sim),
                false => sim.steps() % steps_per_row == 0 || sim.steps() == total_steps,
            };
            if row_due {
                while next_row <= sim.time() + 1e-9 * every {
                    next_row += every;
                }
                bar.set_message(format!("{:.4} s", sim.time()));
                write_row(&mut csv, &sim.diagnostics())?;
                if let (Some(f), Some((_, row))) = (probe_csv.as_mut(), sim.probe_row()) {
                    writeln!(f, "{row}").map_err(|e| SimError::io("writing probes.csv", e))?;
                }
                rows += 1;
                if frames > 0 && rows.is_multiple_of(frames) {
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

/// `out/name`, created with its first lines.
fn create_csv(out: &std::path::Path, name: &str, first: &str) -> Result<std::fs::File, SimError> {
    let path = out.join(name);
    let mut f = std::fs::File::create(&path)
        .map_err(|e| SimError::io(format!("creating {}", path.display()), e))?;
    writeln!(f, "{first}").map_err(|e| SimError::io(format!("writing {name}"), e))?;
    Ok(f)
}
