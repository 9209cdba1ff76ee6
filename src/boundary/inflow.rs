//! The Dirichlet inflow: a buffer of ghost layers behind an inflow window moves at the inflow
//! velocity with density rho0; a ghost that crosses into the domain becomes fluid and a new ghost
//! takes its place at the back of the buffer, so the inflow runs as long as the simulation.

use super::BoundaryCounters;
use crate::dim::{Dim, Vector};
use crate::particles::{Kind, Particles};
use crate::scene::DomainFace;

#[derive(Clone, Debug)]
pub struct Inflow<D: Dim> {
    pub id: u32,
    pub face: DomainFace,
    /// Coordinate of the face on its axis.
    pub plane: f64,
    pub velocity: D::V,
    /// Buffer depth along the face axis: layers x spacing.
    pub depth: f64,
}

impl<D: Dim> Inflow<D> {
    /// Converts crossed ghosts to fluid and refills the buffer behind them.
    pub fn update(&self, p: &mut Particles<D>, rho0: f64, counters: &mut BoundaryCounters) {
        let sign = self.face.inward_sign();
        let axis = self.face.axis;
        // Ghosts pushed below land past `before`, so the scan sees only the points it began with
        // and the new ghosts come in the order of the ghosts they replace, with no scratch list.
        let before = p.len();
        let mut refilled = 0;
        for i in 0..before {
            if p.kind[i] != Kind::InflowGhost || p.tag[i] != self.id {
                continue;
            }
            if sign * (p.pos[i].comp(axis) - self.plane) >= 0.0 {
                p.kind[i] = Kind::Fluid;
                p.vel[i] = self.velocity;
                // The ghost moved at constant velocity, so its half-step velocity is the same.
                p.vel_half[i] = self.velocity;
                p.rho[i] = rho0;
                let mut behind = p.pos[i];
                behind.set_comp(axis, behind.comp(axis) - sign * self.depth);
                let mass = p.mass[i];
                p.push(
                    Kind::InflowGhost,
                    behind,
                    self.velocity,
                    rho0,
                    mass,
                    self.id,
                );
                refilled += 1;
            }
        }
        counters.inflow_to_fluid += refilled;
        counters.inflow_refilled += refilled;
    }
}
