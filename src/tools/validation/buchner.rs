//! The dam break of Buchner (2002) as used by Colagrossi & Landrini (2003) and Marrone et al.
//! (2011): a column H = 0.6 m high and 2H wide in a tank 5.366 H long; the pressure on the far
//! wall at probe P1 against Buchner's record (tests/data/buchner2002_p1_via_trixiparticles.csv,
//! a digitised figure: see its header for the source and the caveat on P1's position).
//!
//! Compared in the record's units, t sqrt(g / H) and p / (rho0 g H): the impact time (the
//! first time P1 reads more than 0.1), the first peak (over t sqrt(g/H) < 3.5), the plateau
//! (the mean over 3.5 to 5.3, before the second impact) and the RMS difference over the record.

use super::resolution::interpolate;
use crate::dim::D2;
use crate::error::Result;
use crate::output::Probes;
use crate::sim::Simulation;

/// Buchner's P1 record: (t sqrt(g/H), p / (rho g H)).
pub fn buchner_p1() -> Vec<(f64, f64)> {
    include_str!("../../../tests/data/buchner2002_p1_via_trixiparticles.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .filter_map(|l| {
            let (t, p) = l.split_once(',')?;
            Some((t.trim().parse().ok()?, p.trim().parse().ok()?))
        })
        .collect()
}

/// The features of one pressure signal, in the record's units.
#[derive(Clone, Copy, Debug)]
pub struct Features {
    /// The first time the pressure exceeds 0.1 rho g H (NaN: never).
    pub impact_time: f64,
    /// The largest pressure before t sqrt(g/H) = 3.5.
    pub first_peak: f64,
    /// The mean pressure over 3.5 <= t sqrt(g/H) <= 5.3.
    pub plateau: f64,
}

impl Features {
    pub fn of(signal: &[(f64, f64)]) -> Self {
        let impact_time = signal.iter().find(|s| s.1 > 0.1).map_or(f64::NAN, |s| s.0);
        let first_peak = signal
            .iter()
            .filter(|s| s.0 < 3.5)
            .map(|s| s.1)
            .fold(f64::NAN, f64::max);
        let plateau: Vec<f64> = signal
            .iter()
            .filter(|s| (3.5..=5.3).contains(&s.0))
            .map(|s| s.1)
            .collect();
        Features {
            impact_time,
            first_peak,
            plateau: plateau.iter().sum::<f64>() / plateau.len() as f64,
        }
    }
}

/// A run against the record.
#[derive(Clone, Debug)]
pub struct BuchnerResult {
    /// (t sqrt(g/H), p / (rho g H)) at probe P1 every output interval.
    pub p1: Vec<(f64, f64)>,
    /// The time the run stopped early and why (a blow-up or a leak), if it did.
    pub stopped: Option<(f64, String)>,
    pub sph: Features,
    pub experiment: Features,
    /// RMS of p_sph - p_exp over the record's times the run reached, in rho g H.
    pub rms_difference: f64,
}

/// Runs `sim` (the Buchner scene, probe `P1` first among its probes) to its end, sampling P1
/// every `output.every`. A run that fails keeps what it measured and says where it stopped.
pub fn run(sim: &mut Simulation<D2>, column_height: f64) -> Result<BuchnerResult> {
    let g = 9.81;
    let (time_scale, pressure_scale) = ((g / column_height).sqrt(), {
        sim.config.fluid.rho0 * g * column_height
    });
    let probes = Probes::<D2>::from_scene(&sim.config);
    let steps_per_sample = ((sim.config.output.every / sim.dt()).round() as u64).max(1);
    let total = crate::scene::steps_for(sim.config.time.end, sim.dt());
    let mut p1 = vec![(0.0, probes.sample(sim)[0] / pressure_scale)];
    let mut stopped = None;
    while sim.step < total {
        if let Err(e) = sim.step() {
            stopped = Some((sim.time * time_scale, e.to_string()));
            break;
        }
        if sim.step.is_multiple_of(steps_per_sample) {
            p1.push((
                sim.time * time_scale,
                probes.sample(sim)[0] / pressure_scale,
            ));
        }
    }
    let record = buchner_p1();
    let reached: Vec<&(f64, f64)> = record
        .iter()
        .filter(|r| r.0 <= p1.last().map_or(0.0, |s| s.0))
        .collect();
    let sum2: f64 = reached
        .iter()
        .map(|r| (interpolate(&p1, r.0) - r.1).powi(2))
        .sum();
    Ok(BuchnerResult {
        sph: Features::of(&p1),
        experiment: Features::of(&record),
        rms_difference: (sum2 / reached.len().max(1) as f64).sqrt(),
        p1,
        stopped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_record_reads_and_has_its_published_features() {
        let record = buchner_p1();
        assert_eq!(record.len(), 98);
        let f = Features::of(&record);
        assert!((f.impact_time - 2.49148).abs() < 1e-9, "{f:?}");
        assert!((f.first_peak - 0.68698).abs() < 1e-9, "{f:?}");
        assert!((f.plateau - 0.54).abs() < 0.02, "{f:?}");
    }
}
