//! Per-output-step diagnostics, written as CSV rows.

use crate::boundary::BoundaryCounters;
use crate::dim::{Dim, Vector};
use crate::particles::{Kind, Particles};
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Diagnostics {
    pub step: u64,
    pub time: f64,
    pub dt: f64,
    pub fluid: usize,
    pub wall: usize,
    pub inflow_ghost: usize,
    pub outflow_ghost: usize,
    pub rigid: usize,
    pub counters: BoundaryCounters,
    pub fluid_mass: f64,
    pub kinetic_energy: f64,
    pub max_density_error: f64,
    pub max_speed: f64,
}

impl Diagnostics {
    /// Sums are sequential in point order, so they are the same on any thread count.
    pub fn measure<D: Dim>(
        p: &Particles<D>,
        rho0: f64,
        step: u64,
        time: f64,
        dt: f64,
        counters: BoundaryCounters,
    ) -> Self {
        let mut counts = [0usize; 5];
        let (mut mass, mut ke, mut max_err, mut max_speed) = (0.0, 0.0, 0.0f64, 0.0f64);
        for i in 0..p.len() {
            counts[p.kind[i] as usize] += 1;
            if p.kind[i] == Kind::Fluid {
                let u2 = p.vel[i].length_squared();
                mass += p.mass[i];
                ke += 0.5 * p.mass[i] * u2;
                max_err = max_err.max((p.rho[i] / rho0 - 1.0).abs());
                max_speed = max_speed.max(u2.sqrt());
            }
        }
        Self {
            step,
            time,
            dt,
            fluid: counts[Kind::Fluid as usize],
            wall: counts[Kind::Wall as usize],
            inflow_ghost: counts[Kind::InflowGhost as usize],
            outflow_ghost: counts[Kind::OutflowGhost as usize],
            rigid: counts[Kind::Rigid as usize],
            counters,
            fluid_mass: mass,
            kinetic_energy: ke,
            max_density_error: max_err,
            max_speed,
        }
    }

    pub const CSV_HEADER: &'static str = "step,time,dt,fluid,wall,inflow_ghost,outflow_ghost,rigid,inflow_to_fluid,inflow_refilled,fluid_to_ghost,ghost_to_fluid,removed,fluid_mass,kinetic_energy,max_density_error,max_speed";

    pub fn csv_row(&self) -> String {
        let c = &self.counters;
        format!(
            "{},{:.6},{:e},{},{},{},{},{},{},{},{},{},{},{:.9e},{:.9e},{:.6e},{:.6e}",
            self.step,
            self.time,
            self.dt,
            self.fluid,
            self.wall,
            self.inflow_ghost,
            self.outflow_ghost,
            self.rigid,
            c.inflow_to_fluid,
            c.inflow_refilled,
            c.fluid_to_ghost,
            c.ghost_to_fluid,
            c.removed,
            self.fluid_mass,
            self.kinetic_energy,
            self.max_density_error,
            self.max_speed
        )
    }
}
