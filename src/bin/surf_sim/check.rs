//! `scenes`, `show` and `check`: list the built-in scenes, print one with its defaults, count
//! the points of one.

use crate::overrides::Overrides;
use clap::Args;
use surf_env::scene::{builtin_names, crest_estimate, SceneConfig};
use surf_env::{AnySimulation, SimError};

#[derive(Args)]
pub struct ShowArgs {
    scene: String,
    #[command(flatten)]
    overrides: Overrides,
}

#[derive(Args)]
pub struct CheckArgs {
    scene: String,
    #[command(flatten)]
    overrides: Overrides,
}

pub fn scenes() -> Result<(), SimError> {
    for name in builtin_names() {
        let s = SceneConfig::load(name)?;
        println!("{name:<18} {}D  {}", s.dimension, s.description);
    }
    Ok(())
}

pub fn show(args: ShowArgs) -> Result<(), SimError> {
    print!(
        "{}",
        SceneConfig::load_with(&args.scene, &args.overrides.settings())?.to_toml()
    );
    Ok(())
}

pub fn check(args: CheckArgs) -> Result<(), SimError> {
    let sim = AnySimulation::new(SceneConfig::load_with(
        &args.scene,
        &args.overrides.settings(),
    )?)?;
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
    if let Some(estimate) = crest_estimate(c) {
        println!("{}", estimate.summary());
    }
    Ok(())
}
