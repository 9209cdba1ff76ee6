//! The dam break of Buchner (2002) as used by Colagrossi & Landrini (2003) and Marrone et al.
//! (2011): a column H = 0.6 m high and 2H wide in a tank 5.366 H long; the pressure on the far
//! wall at Buchner's sensors P1 and P2 against his records (tests/data/buchner2002_p*_via_
//! trixiparticles.csv, digitised figures: see their headers for the source).
//!
//! The sensors are read where the record's geometry puts them: 9 mm faces whose tops sit
//! 0.160 m (P1) and 0.584 m (P2) above the floor, each the mean over its face (the scene's
//! `P1` and `P2` probes). The scene's `P1_6mm`, a point 6 mm above the floor (a later
//! experiment's sensor, with which TrixiParticles compares the P1 record), is compared with
//! the P1 record too, under its own name.
//!
//! Compared in the record's units, t sqrt(g / H) and p / (rho0 g H): the impact time (the
//! first time the sensor reads more than 0.1), the peak (over the sensor's peak window), the
//! plateau (the mean over the sensor's plateau window) and the RMS difference over the record.
//! The impact is also read at the record's resolution ([`Features::impact_time_smoothed`],
//! reported beside the verdict's first crossing): the record, digitised from a figure with
//! samples 0.04-0.12 apart, cannot show a burst shorter than that, while an SPH probe reads
//! acoustic noise sample to sample (+-0.5-3.7 rho g H on P1 after the impact at H/40) whose
//! first spike need not be where the mean pressure rises.

use super::resolution::{interpolate, read_series};
use crate::dim::D2;
use crate::error::{Result, SimError};
use crate::output::Probes;
use crate::sim::Simulation;

/// One of Buchner's sensors: its record and the windows its features are read over.
#[derive(Clone, Copy, Debug)]
pub struct Sensor {
    /// The scene probe read.
    pub probe: &'static str,
    /// The record it is compared with.
    pub record: &'static str,
    /// The peak is the largest pressure before this time.
    pub peak_before: f64,
    /// The plateau is the mean pressure over this window.
    pub plateau: (f64, f64),
}

/// The digitised records, by name.
const RECORDS: [(&str, &str); 2] = [
    (
        "P1",
        include_str!("../../../tests/data/buchner2002_p1_via_trixiparticles.csv"),
    ),
    (
        "P2",
        include_str!("../../../tests/data/buchner2002_p2_via_trixiparticles.csv"),
    ),
];

/// P1 (the first impact's peak before t sqrt(g/H) = 3.5, the plateau 3.5-5.3 before the
/// second impact), P2 (hit by the run-up only: its whole record, the plateau over 4.9-5.9,
/// where the record stands above 0.1), and the 6 mm point against P1's record.
pub const SENSORS: [Sensor; 3] = [
    Sensor {
        probe: "P1",
        record: "P1",
        peak_before: 3.5,
        plateau: (3.5, 5.3),
    },
    Sensor {
        probe: "P2",
        record: "P2",
        peak_before: f64::INFINITY,
        plateau: (4.9, 5.9),
    },
    Sensor {
        probe: "P1_6mm",
        record: "P1",
        peak_before: 3.5,
        plateau: (3.5, 5.3),
    },
];

/// A Buchner record: (t sqrt(g/H), p / (rho g H)).
pub fn record(name: &str) -> Vec<(f64, f64)> {
    let text = RECORDS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, text)| text);
    read_series(text)
}

/// A sensor is hit once it reads more than this, in rho g H (both impact readings).
pub const IMPACT_LEVEL: f64 = 0.1;

/// The window of the trailing mean the smoothed impact is read through, in t sqrt(g/H): about
/// the spacing of the digitised records' samples.
pub const SMOOTHING_WINDOW: f64 = 0.1;

/// The features of one pressure signal, in the record's units.
#[derive(Clone, Copy, Debug)]
pub struct Features {
    /// The first time the pressure exceeds 0.1 rho g H (NaN: never, the sensor stayed dry).
    pub impact_time: f64,
    /// The first time the mean of the signal over the trailing [`SMOOTHING_WINDOW`] exceeds
    /// 0.1 rho g H (NaN: never). Read alike from a record and a run (the mean of the linear
    /// interpolant), so a run's zero-mean noise does not count as an impact.
    pub impact_time_smoothed: f64,
    /// The largest pressure over the sensor's peak window.
    pub peak: f64,
    /// The mean pressure over the sensor's plateau window.
    pub plateau: f64,
}

impl Features {
    pub fn of(signal: &[(f64, f64)], sensor: &Sensor) -> Self {
        let impact_time = signal
            .iter()
            .find(|s| s.1 > IMPACT_LEVEL)
            .map_or(f64::NAN, |s| s.0);
        let peak = signal
            .iter()
            .filter(|s| s.0 < sensor.peak_before)
            .map(|s| s.1)
            .fold(f64::NAN, f64::max);
        let (from, to) = sensor.plateau;
        let plateau: Vec<f64> = signal
            .iter()
            .filter(|s| (from..=to).contains(&s.0))
            .map(|s| s.1)
            .collect();
        Features {
            impact_time,
            impact_time_smoothed: smoothed_crossing(signal, SMOOTHING_WINDOW, IMPACT_LEVEL),
            peak,
            plateau: plateau.iter().sum::<f64>() / plateau.len() as f64,
        }
    }

    /// Whether the sensor was hit (read more than 0.1 rho g H).
    pub fn wet(&self) -> bool {
        self.impact_time.is_finite()
    }
}

/// The first time the trailing mean of `signal` (its linear interpolant) over `window`
/// exceeds `level`, checked every window / 20 from the signal's start + `window` on.
fn smoothed_crossing(signal: &[(f64, f64)], window: f64, level: f64) -> f64 {
    const PARTS: usize = 20;
    if signal.len() < 2 {
        return f64::NAN;
    }
    let (first, last) = (signal[0].0, signal[signal.len() - 1].0);
    let step = window / PARTS as f64;
    let mut t = first + window;
    while t <= last {
        // The trapezoidal mean over [t - window, t] of the interpolant.
        let at = |k: usize| interpolate(signal, t - window + k as f64 * step);
        let inner: f64 = (1..PARTS).map(at).sum();
        let mean = (inner + 0.5 * (at(0) + at(PARTS))) / PARTS as f64;
        if mean > level {
            return t;
        }
        t += step;
    }
    f64::NAN
}

/// One sensor of a run against its record.
#[derive(Clone, Debug)]
pub struct SensorResult {
    pub sensor: Sensor,
    /// (t sqrt(g/H), p / (rho g H)) every output interval.
    pub signal: Vec<(f64, f64)>,
    pub sph: Features,
    pub experiment: Features,
    /// RMS of p_sph - p_exp over the record's times the run reached, in rho g H.
    pub rms_difference: f64,
}

impl SensorResult {
    fn of(sensor: Sensor, signal: Vec<(f64, f64)>) -> Self {
        let record = record(sensor.record);
        let reached_until = signal.last().map_or(0.0, |s| s.0);
        let reached: Vec<&(f64, f64)> = record.iter().filter(|r| r.0 <= reached_until).collect();
        let sum2: f64 = reached
            .iter()
            .map(|r| (interpolate(&signal, r.0) - r.1).powi(2))
            .sum();
        SensorResult {
            sph: Features::of(&signal, &sensor),
            experiment: Features::of(&record, &sensor),
            rms_difference: (sum2 / reached.len().max(1) as f64).sqrt(),
            sensor,
            signal,
        }
    }
}

/// A run against the records.
#[derive(Clone, Debug)]
pub struct BuchnerResult {
    /// Each of [`SENSORS`], in that order.
    pub sensors: Vec<SensorResult>,
    /// The time the run stopped early and why (a blow-up or a leak), if it did.
    pub stopped: Option<(f64, String)>,
}

impl BuchnerResult {
    /// The result of the sensor read from scene probe `probe`.
    pub fn sensor(&self, probe: &str) -> &SensorResult {
        self.sensors
            .iter()
            .find(|s| s.sensor.probe == probe)
            .expect("one of SENSORS")
    }
}

/// Runs `sim` (the Buchner scene, with the probes [`SENSORS`] reads) to its end, sampling
/// every `output.every`. A run that fails keeps what it measured and says where it stopped.
pub fn run(sim: &mut Simulation<D2>, column_height: f64) -> Result<BuchnerResult> {
    let g = 9.81;
    let (time_scale, pressure_scale) = ((g / column_height).sqrt(), {
        sim.config.fluid.rho0 * g * column_height
    });
    let probes = Probes::<D2>::from_scene(&sim.config);
    let columns = SENSORS
        .iter()
        .map(|s| {
            probes
                .names()
                .iter()
                .position(|n| n == s.probe)
                .ok_or_else(|| {
                    SimError::scene(
                        "probes",
                        format!(
                            "the Buchner comparison reads probe `{}`, which the scene lacks",
                            s.probe
                        ),
                    )
                })
        })
        .collect::<Result<Vec<usize>>>()?;
    let steps_per_sample = ((sim.config.output.every / sim.dt()).round() as u64).max(1);
    let total = crate::scene::steps_for(sim.config.time.end, sim.dt());
    let mut signals = vec![Vec::new(); SENSORS.len()];
    let mut sample = |sim: &Simulation<D2>| {
        let read = probes.sample(sim);
        for (signal, &c) in signals.iter_mut().zip(&columns) {
            signal.push((sim.time * time_scale, read[c] / pressure_scale));
        }
    };
    sample(sim);
    let mut stopped = None;
    while sim.step < total {
        if let Err(e) = sim.step() {
            stopped = Some((sim.time * time_scale, e.to_string()));
            break;
        }
        if sim.step.is_multiple_of(steps_per_sample) {
            sample(sim);
        }
    }
    Ok(BuchnerResult {
        sensors: SENSORS
            .iter()
            .zip(signals)
            .map(|(&sensor, signal)| SensorResult::of(sensor, signal))
            .collect(),
        stopped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_records_read_and_have_their_published_features() {
        let p1 = record("P1");
        assert_eq!(p1.len(), 98);
        let f = Features::of(&p1, &SENSORS[0]);
        assert!((f.impact_time - 2.49148).abs() < 1e-9, "{f:?}");
        assert!((f.peak - 0.68698).abs() < 1e-9, "{f:?}");
        assert!((f.plateau - 0.54).abs() < 0.02, "{f:?}");
        let p2 = record("P2");
        assert_eq!(p2.len(), 47);
        let f = Features::of(&p2, &SENSORS[1]);
        // Hit by the run-up only: first above 0.1 at 4.87, its peak 0.236 at 5.59.
        assert!((f.impact_time - 4.86676).abs() < 1e-9, "{f:?}");
        assert!((f.peak - 0.235722).abs() < 1e-9, "{f:?}");
        assert!(f.plateau > 0.15 && f.plateau < 0.22, "{f:?}");
        // Read through the trailing mean the smooth records cross later by under the window.
        for (r, sensor) in [(&p1, &SENSORS[0]), (&p2, &SENSORS[1])] {
            let f = Features::of(r, sensor);
            let lag = f.impact_time_smoothed - f.impact_time;
            assert!(lag > 0.0 && lag < SMOOTHING_WINDOW, "{f:?}");
        }
    }

    #[test]
    fn zero_mean_noise_is_no_smoothed_impact_but_a_sustained_rise_is() {
        let sensor = &SENSORS[1];
        // Spikes of +-1 every other sample (0.016 apart), then 0.3 from t = 4.
        let signal: Vec<(f64, f64)> = (0..400)
            .map(|k| {
                let t = 0.016 * k as f64;
                let spike = if k % 2 == 0 { 1.0 } else { -1.0 };
                let p = if t < 4.0 { spike } else { 0.3 };
                (t, p)
            })
            .collect();
        let f = Features::of(&signal, sensor);
        assert!(f.impact_time < 0.1, "{f:?}");
        assert!(
            f.impact_time_smoothed > 4.0 && f.impact_time_smoothed < 4.1,
            "{f:?}"
        );
    }

    #[test]
    fn a_dry_sensor_has_no_impact_and_a_shifted_record_a_late_one() {
        let sensor = &SENSORS[0];
        let dry: Vec<(f64, f64)> = (0..100).map(|k| (0.05 * k as f64, 0.01)).collect();
        assert!(!Features::of(&dry, sensor).wet());
        let p1 = record("P1");
        let late: Vec<(f64, f64)> = p1.iter().map(|&(t, p)| (t + 0.2, p)).collect();
        let (f, g) = (Features::of(&p1, sensor), Features::of(&late, sensor));
        assert!((g.impact_time - f.impact_time - 0.2).abs() < 1e-9);
        // The record against itself differs by nothing.
        let same = SensorResult::of(*sensor, p1.clone());
        assert!(same.rms_difference < 1e-12, "{}", same.rms_difference);
        assert!(SensorResult::of(*sensor, late).rms_difference > 0.05);
    }
}
