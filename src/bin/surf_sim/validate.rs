//! `validate`: the hydrostatic pressure profile and the dam-break surge front, 2D and 3D,
//! against their references, printed and written as CSV.

use clap::Args;
use std::path::PathBuf;
use surf_env::scene::SceneConfig;
use surf_env::validation::{dam_break, hydrostatic};
use surf_env::{SimError, Simulation, D2, D3};

#[derive(Args)]
pub struct ValidateArgs {
    /// Output folder.
    #[arg(long, default_value = "out/validation")]
    out: PathBuf,
    /// Override a value of every validation scene, e.g. --set fluid.h=0.01.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run only the cases whose name contains this.
    #[arg(long)]
    only: Option<String>,
}

pub fn validate(args: ValidateArgs) -> Result<(), SimError> {
    let (out, set, only) = (args.out.as_path(), &args.set[..], args.only.as_deref());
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
