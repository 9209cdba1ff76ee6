//! Stress runs behind `surf-sim stress`: the largest stable time step of a scene, and the point
//! bookkeeping of a long open-boundary run. Short versions of both run in the test suite
//! (`tests/stress.rs`).

use crate::any_sim::AnySimulation;
use crate::boundary::BoundaryCounters;
use crate::error::{Result, SimError};
use crate::scene::SceneConfig;

/// How a run at one time step went.
#[derive(Clone, Debug, PartialEq)]
pub enum Trial {
    /// All `steps` steps ran.
    Stable,
    /// Stopped at `step` with the detector's cause.
    BlewUp { step: u64, cause: String },
}

/// Runs `steps` steps of `scene` at `dt` (the CFL check waived); a blow-up is an outcome, any
/// other error is returned.
pub fn trial(scene: &str, overrides: &[String], dt: f64, steps: u64) -> Result<Trial> {
    let mut sets = overrides.to_vec();
    sets.push(format!("time.dt={dt:e}"));
    sets.push("time.allow_dt_above_cfl=true".into());
    let mut sim = AnySimulation::new(SceneConfig::load_with(scene, &sets)?)?;
    for _ in 0..steps {
        match sim.step() {
            Ok(()) => {}
            Err(SimError::BlowUp { step, cause, .. }) => return Ok(Trial::BlewUp { step, cause }),
            Err(e) => return Err(e),
        }
    }
    Ok(Trial::Stable)
}

/// The result of a time-step search.
#[derive(Clone, Debug)]
pub struct DtLimit {
    pub scene: String,
    /// The scene's own dt and its CFL limit 0.25 h / (c + |u|max).
    pub scene_dt: f64,
    pub cfl_dt: f64,
    /// The largest dt found stable over the steps, and the smallest found unstable with what
    /// stopped it (None if even the largest tried was stable).
    pub stable_dt: f64,
    pub unstable: Option<(f64, u64, String)>,
    pub steps: u64,
}

/// Grows dt from the scene's by factors of 2 until a run of `steps` steps blows up (at most
/// 64x), then bisects `refine` times between the last stable and the first unstable dt.
/// `progress` is called with each dt tried.
pub fn dt_limit(
    scene: &str,
    overrides: &[String],
    steps: u64,
    refine: u32,
    mut progress: impl FnMut(f64),
) -> Result<DtLimit> {
    let config = SceneConfig::load_with(scene, overrides)?;
    let (scene_dt, cfl_dt) = (config.time.dt, config.cfl_dt());
    let mut stable = 0.0;
    let mut unstable = None;
    let mut dt = scene_dt;
    while dt <= 64.0 * scene_dt {
        progress(dt);
        match trial(scene, overrides, dt, steps)? {
            Trial::Stable => stable = dt,
            Trial::BlewUp { step, cause } => {
                unstable = Some((dt, step, cause));
                break;
            }
        }
        dt *= 2.0;
    }
    for _ in 0..refine {
        let Some((bad, ..)) = unstable.clone() else {
            break;
        };
        let mid = if stable > 0.0 {
            0.5 * (stable + bad)
        } else {
            0.5 * bad
        };
        progress(mid);
        match trial(scene, overrides, mid, steps)? {
            Trial::Stable => stable = mid,
            Trial::BlewUp { step, cause } => unstable = Some((mid, step, cause)),
        }
    }
    Ok(DtLimit {
        scene: config.name,
        scene_dt,
        cfl_dt,
        stable_dt: stable,
        unstable,
        steps,
    })
}

/// Point counts of a long run against its boundary counters, sampled along the way.
#[derive(Clone, Debug)]
pub struct Bookkeeping {
    pub scene: String,
    pub seconds: f64,
    pub steps: u64,
    /// Samples where a count disagreed with the counters (empty: exact throughout).
    pub mismatches: Vec<String>,
    pub counters: BoundaryCounters,
    pub fluid: (usize, usize),
    pub fluid_mass: (f64, f64),
    /// The blow-up that ended the run early, if any (the counts are checked up to it).
    pub blow_up: Option<String>,
}

/// Runs `scene` for `seconds` and checks at every `every` steps that fluid = initial + in -
/// out + back, outflow ghosts = out - back - removed and inflow ghosts = initial + refilled -
/// in. A blow-up ends the run early and is reported in the result.
pub fn bookkeeping(
    scene: &str,
    overrides: &[String],
    seconds: f64,
    every: u64,
    mut progress: impl FnMut(u64, u64),
) -> Result<Bookkeeping> {
    let config = SceneConfig::load_with(scene, overrides)?;
    let steps = crate::scene::steps_for(seconds, config.time.dt);
    let name = config.name.clone();
    let mut sim = AnySimulation::new(config)?;
    let start = sim.diagnostics();
    let mut mismatches = Vec::new();
    let mut blow_up = None;
    let mut ran = 0;
    for k in 1..=steps {
        match sim.step() {
            Ok(()) => ran = k,
            Err(e @ SimError::BlowUp { .. }) => {
                blow_up = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e),
        }
        if k % every.max(1) == 0 || k == steps {
            progress(k, steps);
            let d = sim.diagnostics();
            let c = d.counters;
            let expect = [
                (
                    "fluid",
                    d.fluid as i64,
                    start.fluid as i64 + c.inflow_to_fluid as i64 - c.fluid_to_ghost as i64
                        + c.ghost_to_fluid as i64,
                ),
                (
                    "outflow ghosts",
                    d.outflow_ghost as i64,
                    start.outflow_ghost as i64 + c.fluid_to_ghost as i64
                        - c.ghost_to_fluid as i64
                        - c.removed as i64,
                ),
                (
                    "inflow ghosts",
                    d.inflow_ghost as i64,
                    start.inflow_ghost as i64 + c.inflow_refilled as i64 - c.inflow_to_fluid as i64,
                ),
            ];
            for (what, have, want) in expect {
                if have != want {
                    mismatches.push(format!("step {k}: {what} {have}, counters say {want}"));
                }
            }
        }
    }
    let end = sim.diagnostics();
    Ok(Bookkeeping {
        scene: name,
        seconds,
        steps: ran,
        mismatches,
        counters: end.counters,
        fluid: (start.fluid, end.fluid),
        fluid_mass: (start.fluid_mass, end.fluid_mass),
        blow_up,
    })
}

/// The Markdown report of `surf-sim stress`.
pub fn report(limits: &[DtLimit], books: &[Bookkeeping]) -> String {
    let mut s = String::from(
        "| scene | steps | scene dt | CFL limit | largest stable dt (x CFL) | first unstable dt (x CFL): what stopped it |\n|---|---|---|---|---|---|\n",
    );
    for l in limits {
        let bad = match &l.unstable {
            Some((dt, step, cause)) => {
                // A cause quotes |rho/rho0 - 1|: escape the bars of the table.
                let cause = cause.replace('|', "\\|");
                format!("{dt:.3e} ({:.1}x), step {step}: {cause}", dt / l.cfl_dt)
            }
            None => "none up to 64x the scene's dt".into(),
        };
        s += &format!(
            "| {} | {} | {:.3e} | {:.3e} | {:.3e} ({:.1}x) | {bad} |\n",
            l.scene,
            l.steps,
            l.scene_dt,
            l.cfl_dt,
            l.stable_dt,
            l.stable_dt / l.cfl_dt
        );
    }
    if !books.is_empty() {
        s += "\n| scene | asked s | steps run | fluid start -> end | inflow in | out | back | removed | bookkeeping | ended |\n|---|---|---|---|---|---|---|---|---|---|\n";
        for b in books {
            let c = b.counters;
            s += &format!(
                "| {} | {} | {} | {} -> {} | {} | {} | {} | {} | {} | {} |\n",
                b.scene,
                b.seconds,
                b.steps,
                b.fluid.0,
                b.fluid.1,
                c.inflow_to_fluid,
                c.fluid_to_ghost,
                c.ghost_to_fluid,
                c.removed,
                if b.mismatches.is_empty() {
                    "exact at every sample".to_string()
                } else {
                    b.mismatches.join("; ")
                },
                b.blow_up
                    .as_deref()
                    .map_or("ran to the end".to_string(), |e| e.replace('|', "\\|"))
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_brackets_the_limit_and_the_report_keeps_its_columns() {
        let l = dt_limit("dam_break_2d", &[], 200, 1, |_| {}).unwrap();
        let (bad, _, cause) = l.unstable.clone().expect("64x the scene's dt blows up");
        assert!(l.stable_dt >= l.scene_dt && l.stable_dt < bad, "{l:?}");
        assert!(cause.contains("|rho/rho0 - 1|"), "{cause}");
        let text = report(&[l], &[]);
        let row = text.lines().nth(2).unwrap();
        assert_eq!(row.matches(" | ").count(), 5, "{row}");
    }
}
