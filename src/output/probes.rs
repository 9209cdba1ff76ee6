//! Pressure probes at named points: the fluid pressure interpolated at a fixed position,
//!
//!   p(x) = sum_j p_j W(x - x_j) V_j / sum_j W(x - x_j) V_j,   V_j = m_j / rho_j,
//!
//! over the fluid points within the kernel support 2h (Shepard-normalised, so a probe on a wall,
//! where only half the support holds fluid, reads the fluid's pressure there rather than half of
//! it). Wall and body points are left out: the paper's walls hold rho0 and so zero pressure.
//! A probe with no fluid point within 2h reads 0 (dry). A sensor (a probe with a face, `to`)
//! reads the mean over [`SENSOR_POINTS`] points evenly along its face, each read as above.
//!
//! Brute force over the points (one pass per probe and sample): probes are sampled once per
//! output interval, which costs far less than a step, and this keeps the module independent of
//! the neighbour search.

use crate::dim::{Dim, Vector};
use crate::particles::Kind;
use crate::rigid::BodyDim;
use crate::scene::{SceneConfig, SENSOR_POINTS};
use crate::sim::Simulation;

/// The probes of a scene, their positions as simulation vectors.
#[derive(Clone, Debug)]
pub struct Probes<D: Dim> {
    names: Vec<String>,
    /// The points read, probe by probe: probe k reads the mean of `positions[first[k]..first[k + 1]]`.
    positions: Vec<D::V>,
    first: Vec<usize>,
    /// Domain length of each periodic axis (0: not periodic), for the minimum image.
    periods: Vec<f64>,
}

impl<D: BodyDim> Probes<D> {
    /// The scene's `[[probes]]` (validated with the scene: unique names, positions inside).
    pub fn from_scene(config: &SceneConfig) -> Self {
        let mut probes = Self::at(config, &[]);
        for p in &config.probes {
            probes.names.push(p.name.clone());
            let from = D::V::from_slice(&p.position);
            match &p.to {
                None => probes.positions.push(from),
                Some(to) => {
                    let along = D::V::from_slice(to) - from;
                    let last = (SENSOR_POINTS - 1) as f64;
                    probes
                        .positions
                        .extend((0..SENSOR_POINTS).map(|k| from + along * (k as f64 / last)));
                }
            }
            probes.first.push(probes.positions.len());
        }
        probes
    }

    /// Probes at `positions`, named by their index, in the scene's domain.
    pub fn at(config: &SceneConfig, positions: &[D::V]) -> Self {
        let periods = (0..D::N)
            .map(|a| match config.is_periodic(a) {
                true => config.domain.max[a] - config.domain.min[a],
                false => 0.0,
            })
            .collect();
        Self {
            names: (0..positions.len()).map(|k| format!("probe_{k}")).collect(),
            positions: positions.to_vec(),
            first: (0..=positions.len()).collect(),
            periods,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// `time,<name>,...`: the header of `probes.csv`.
    pub fn csv_header(&self) -> String {
        std::iter::once("time")
            .chain(self.names.iter().map(String::as_str))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// One `probes.csv` row: the time and each probe's pressure.
    pub fn csv_row(&self, sim: &Simulation<D>) -> String {
        std::iter::once(sim.time)
            .chain(self.sample(sim))
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The names, in the order of the scene.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The interpolated pressure at each probe (a sensor's mean over its face), in the order of
    /// the scene.
    pub fn sample(&self, sim: &Simulation<D>) -> Vec<f64> {
        let (kernel, p) = (sim.kernel(), &sim.particles);
        let support2 = kernel.support() * kernel.support();
        let mut sums = vec![(0.0f64, 0.0f64); self.positions.len()];
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
            let volume = p.mass[i] / p.rho[i];
            let pressure = sim.pressure(i);
            for (sum, &x) in sums.iter_mut().zip(&self.positions) {
                let dist2 = self.separation(x, p.pos[i]).length_squared();
                if dist2 < support2 {
                    let w = kernel.value(dist2.sqrt()) * volume;
                    sum.0 += pressure * w;
                    sum.1 += w;
                }
            }
        }
        let at_points: Vec<f64> = sums
            .into_iter()
            .map(|(pw, w)| if w > 0.0 { pw / w } else { 0.0 })
            .collect();
        self.first
            .windows(2)
            .map(|k| {
                let points = &at_points[k[0]..k[1]];
                points.iter().sum::<f64>() / points.len() as f64
            })
            .collect()
    }

    /// x - y, the minimum image along periodic axes.
    fn separation(&self, x: D::V, y: D::V) -> D::V {
        let mut r = x - y;
        for (a, &period) in self.periods.iter().enumerate() {
            if period > 0.0 {
                let c = r.comp(a);
                r.set_comp(a, c - period * (c / period).round());
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use glam::DVec2;

    #[test]
    fn a_probe_in_still_uniform_fluid_reads_its_pressure_and_a_dry_one_zero() {
        let mut cfg =
            SceneConfig::load_with("hydrostatic_2d", &["time.gravity=[0.0, 0.0]".into()]).unwrap();
        cfg.time.gravity_ramp = 0.0;
        let mut sim = Simulation::<D2>::new(cfg.clone()).unwrap();
        let rho = 1.001 * cfg.fluid.rho0;
        for i in 0..sim.particles.len() {
            if sim.particles.kind[i] == Kind::Fluid {
                sim.particles.rho[i] = rho;
            }
        }
        let expected = sim.eos().pressure(rho);
        // Mid-depth, on the periodic seam (x = 0), and above the water.
        let at = [
            DVec2::new(0.2, 0.15),
            DVec2::new(0.0, 0.15),
            DVec2::new(0.2, 0.45),
        ];
        let read = Probes::<D2>::at(&cfg, &at).sample(&sim);
        assert!((read[0] / expected - 1.0).abs() < 1e-12, "{read:?}");
        assert!((read[1] / expected - 1.0).abs() < 1e-12, "{read:?}");
        assert_eq!(read[2], 0.0);
    }

    #[test]
    fn a_sensor_reads_the_mean_over_its_face() {
        let mut cfg =
            SceneConfig::load_with("hydrostatic_2d", &["time.gravity=[0.0, 0.0]".into()]).unwrap();
        cfg.time.gravity_ramp = 0.0;
        cfg.probes = vec![crate::scene::ProbeConfig {
            name: "face".into(),
            position: vec![0.2, 0.05].try_into().unwrap(),
            to: Some(vec![0.2, 0.25].try_into().unwrap()),
        }];
        let mut sim = Simulation::<D2>::new(cfg.clone()).unwrap();
        // A density rising with height: the pressure differs along the face.
        for i in 0..sim.particles.len() {
            if sim.particles.kind[i] == Kind::Fluid {
                sim.particles.rho[i] = cfg.fluid.rho0 * (1.0 + 0.01 * sim.particles.pos[i].y);
            }
        }
        let face = Probes::<D2>::from_scene(&cfg).sample(&sim);
        let along: Vec<DVec2> = (0..SENSOR_POINTS)
            .map(|k| DVec2::new(0.2, 0.05 + 0.05 * k as f64))
            .collect();
        let points = Probes::<D2>::at(&cfg, &along).sample(&sim);
        let mean = points.iter().sum::<f64>() / points.len() as f64;
        assert_eq!(face.len(), 1);
        assert!((face[0] / mean - 1.0).abs() < 1e-12, "{face:?} vs {mean}");
        // Not any one point's reading: the face's ends differ by far more.
        assert!((points[4] / points[0] - 1.0).abs() > 0.1, "{points:?}");
    }

    #[test]
    fn bad_probes_are_refused_naming_their_key() {
        let refused = |edit: &dyn Fn(&mut SceneConfig)| {
            let mut cfg = SceneConfig::load("buchner_dam_break_2d").unwrap();
            edit(&mut cfg);
            match cfg.validate() {
                Err(crate::SimError::Scene { key, message }) => format!("{key}: {message}"),
                other => panic!("must be refused, got {other:?}"),
            }
        };
        let e = refused(&|c| c.probes[1].name = "P1".into());
        assert!(
            e.starts_with("probes[1].name") && e.contains("unique"),
            "{e}"
        );
        let e = refused(&|c| c.probes[0].name = "a,b".into());
        assert!(e.starts_with("probes[0].name"), "{e}");
        let e = refused(&|c| c.probes[0].position = vec![4.0, 0.1].try_into().unwrap());
        assert!(
            e.starts_with("probes[0].position") && e.contains("outside"),
            "{e}"
        );
        let e = refused(&|c| c.probes[0].to = Some(vec![3.2196, 2.0].try_into().unwrap()));
        assert!(
            e.starts_with("probes[0].to") && e.contains("outside"),
            "{e}"
        );
        let e = refused(&|c| c.probes[0].position = vec![1.0].try_into().unwrap());
        assert!(
            e.starts_with("probes[0].position") && e.contains("2 components"),
            "{e}"
        );
        assert!(crate::scene::Components::try_from(vec![f64::NAN, 0.0]).is_err());
    }

    #[test]
    fn the_csv_row_has_the_time_and_one_column_per_probe() {
        let cfg = SceneConfig::load("buchner_dam_break_2d").unwrap();
        let probes = Probes::<D2>::from_scene(&cfg);
        assert_eq!(probes.csv_header(), "time,P1,P2,P1_6mm");
        let sim = Simulation::<D2>::new(cfg).unwrap();
        let row = probes.csv_row(&sim);
        assert_eq!(row.split(',').count(), 4, "{row}");
    }
}
