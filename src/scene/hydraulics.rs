//! Whether an inflow climbs its slope: the frictionless, hydrostatic 1D estimate of open-channel
//! hydraulics along the bed (Henderson, *Open Channel Flow*, 1966, ch. 2), which says why the
//! paper's flow piles up and spills back and how a sheet wave is chosen to pass its crest.
//!
//! Depth d normal to the bed, speed V, discharge per width q = V d and g' = g cos(phi) for a
//! bed inclined by phi: specific energy E = V^2/2 + g' d, critical depth d_c = (q^2 / g')^(1/3),
//! the least energy that carries q, E_c = 1.5 g' d_c. Climbing a length L of the bed costs
//! g L sin(phi). The sheet passes the crest if E - g L sin(phi) >= E_c; otherwise it chokes
//! (E - E_c) / (g sin(phi)) up the slope, where a jump forms and the water spills back.

use super::SceneConfig;
use crate::dim::{flow_axis, up_axis};

/// The estimate for a scene's first inflow and the bed under it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrestEstimate {
    /// V (m/s) and d (m) of the inflow.
    pub speed: f64,
    pub depth: f64,
    /// phi (rad): the slope of the bed against gravity.
    pub slope: f64,
    /// L (m): from the inflow face to the end of the bed (the crest).
    pub climb_length: f64,
    /// E, E_c and g L sin(phi) (J/kg).
    pub energy: f64,
    pub critical_energy: f64,
    pub climb_cost: f64,
}

impl CrestEstimate {
    /// E - g L sin(phi) - E_c (J/kg): positive when the sheet passes the crest.
    pub fn margin(&self) -> f64 {
        self.energy - self.climb_cost - self.critical_energy
    }

    /// How far up the slope the flow chokes (m), None if it passes the crest.
    pub fn choke_distance(&self) -> Option<f64> {
        (self.margin() < 0.0).then(|| {
            let per_metre = self.climb_cost / self.climb_length;
            ((self.energy - self.critical_energy) / per_metre).max(0.0)
        })
    }

    /// One line for `surf-sim check`.
    pub fn summary(&self) -> String {
        let verdict = match self.choke_distance() {
            None => "passes the crest".to_string(),
            Some(x) => format!("chokes {x:.2} m up the slope"),
        };
        format!(
            "hydraulics (1D estimate): V = {} m/s, d = {:.3} m, slope {:.4} rad, L = {:.3} m: E = {:.3}, E_c = {:.3}, climb {:.3} J/kg, margin {:+.3} J/kg ({:+.0} % of E_c): {verdict}",
            self.speed,
            self.depth,
            self.slope,
            self.climb_length,
            self.energy,
            self.critical_energy,
            self.climb_cost,
            self.margin(),
            100.0 * self.margin() / self.critical_energy
        )
    }
}

/// The estimate for the first inflow of `config` over the walls below it (the bed), if the
/// scene has an inflow on a face across the flow axis, a bed under it and gravity with a
/// component against the flow.
pub fn crest_estimate(config: &SceneConfig) -> Option<CrestEstimate> {
    let n = config.dimension;
    let (up, flow) = (up_axis(n), flow_axis(n));
    let inflow = config.inflows.first()?;
    let face = *config.inflow_faces().ok()?.first()?;
    if face.axis != flow || face.upper {
        return None;
    }
    let speed = inflow.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
    let depth = inflow.max[up] - inflow.min[up];
    let entry = inflow.min[flow];
    // The bed: walls whose top is at the inflow's bottom, reaching downstream of the entry.
    let crest = config
        .walls
        .iter()
        .filter(|w| (w.max[up] - inflow.min[up]).abs() <= 1e-9 && w.max[flow] > entry)
        .map(|w| w.max[flow])
        .fold(f64::NEG_INFINITY, f64::max);
    let g = &config.time.gravity;
    let (g_up, g_flow) = (-g[up], -g[flow]);
    if !(crest.is_finite() && speed > 0.0 && depth > 0.0 && g_up > 0.0 && g_flow > 0.0) {
        return None;
    }
    let g_abs = g_up.hypot(g_flow);
    let slope = g_flow.atan2(g_up);
    let climb_length = crest - entry;
    let q = speed * depth;
    let critical_depth = (q * q / g_up).cbrt();
    Some(CrestEstimate {
        speed,
        depth,
        slope,
        climb_length,
        energy: 0.5 * speed * speed + g_up * depth,
        critical_energy: 1.5 * g_up * critical_depth,
        climb_cost: g_abs * climb_length * slope.sin(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(scene: &str) -> CrestEstimate {
        crest_estimate(&SceneConfig::load(scene).unwrap()).unwrap()
    }

    #[test]
    fn the_papers_flow_chokes_and_the_sheet_wave_passes() {
        // By hand, g' = 9.81 cos(pi/18) = 9.6610: V = 2.5, d = 0.18: E = 3.125 + 1.7390 = 4.864,
        // d_c = (0.45^2 / g')^(1/3) = 0.27573, E_c = 3.9957, climb 9.81 x 1.36 x sin(pi/18) =
        // 2.3168; it chokes (4.864 - 3.9957) / (9.81 sin(pi/18)) = 0.510 m up.
        let paper = estimate("surf_board_2d");
        assert!((paper.energy - 4.8640).abs() < 1e-3, "{paper:?}");
        assert!((paper.critical_energy - 3.9957).abs() < 1e-3, "{paper:?}");
        assert!((paper.climb_cost - 2.3168).abs() < 1e-3, "{paper:?}");
        assert!((paper.choke_distance().unwrap() - 0.510).abs() < 2e-3);
        // V = 3.5: E = 6.125 + 1.7390 = 7.864, d_c = 0.34514, E_c = 5.0016: margin +0.547.
        let sheet = estimate("sheet_wave_2d");
        assert!((sheet.margin() - 0.547).abs() < 2e-3, "{sheet:?}");
        assert_eq!(sheet.choke_distance(), None);
        assert!(estimate("sheet_wave_3d_coarse").margin() > 0.5);
        // 15 degrees, g' = 9.81 cos(pi/12) = 9.4757: V = 4, d = 0.16: E = 8 + 1.5161 = 9.5161,
        // d_c = (0.64^2 / g')^(1/3) = 0.35095, E_c = 4.9882, climb 9.81 x 1.36 x sin(pi/12) =
        // 3.4531: margin +1.075.
        let steep = estimate("sheet_wave_3d_steep");
        assert!((steep.climb_cost - 3.4531).abs() < 1e-3, "{steep:?}");
        assert!((steep.margin() - 1.075).abs() < 2e-3, "{steep:?}");
        assert!(estimate("surf_board_3d").choke_distance().is_some());
        // no inflow, no estimate
        assert!(crest_estimate(&SceneConfig::load("dam_break_2d").unwrap()).is_none());
    }
}
