//! The step: its phases in the order of the paper's Figure 3 (ARCHITECTURE.md, "One SPH
//! step"), run where the execution policy ([`super::stepper`]) says.

use super::Simulation;
use crate::error::Result;
use crate::rigid::BodyDim;
use std::time::Instant;

impl<D: BodyDim> Simulation<D> {
    /// One step t -> t + tau, in the order of the paper's Figure 3.
    ///
    /// A step whose loops split into rayon tasks runs on a thread of the pool: called from
    /// outside it (a plain loop of steps, Python), each of the step's dozen parallel loops would
    /// otherwise be sent to the pool and waited for on its own, which on two threads cost the 2D
    /// scene most of what splitting gains. Where the step runs changes none of its results.
    ///
    /// A small scene splits its loops or not as its [`crate::exec::SplitChoice`] measures pays.
    pub fn step(&mut self) -> Result<()> {
        let n = self.particles.len();
        let plan = self
            .stepper
            .plan(&mut self.work.lists, n, self.timings.neighbours);
        let done = if plan.splits && rayon::current_thread_index().is_none() {
            rayon::scope(|_| self.step_here())
        } else {
            self.step_here()
        };
        self.stepper.record(&plan, self.timings.neighbours);
        done
    }

    /// [`Self::step`] on the calling thread.
    fn step_here(&mut self) -> Result<()> {
        // neighbours: sort into cells, reorder, the half lists
        let t0 = Instant::now();
        self.update_neighbours()?;
        self.timings.neighbours += t0.elapsed();
        // density (3.9) with u(t), unless the scene takes it with u(t + tau/2) below
        if !self.settings.staggered {
            self.compute_density_rates(false);
        }
        // forces: [walls' densities], (3.12), (3.11)
        self.compute_accelerations();
        // tau: the scene's, or the adaptive step's
        let (dt, kick_dt) = self.next_dt();
        // bodies: (3.22)-(3.26)
        self.step_board(dt)?;
        // integrate: (3.16) on the first step, the kick (3.13)
        self.kick(dt, kick_dt);
        if self.settings.staggered {
            self.compute_density_rates(true);
        }
        // integrate: [shifting], the drift (3.14), (3.15), the density update
        self.drift(dt);
        // boundaries: the clock, the blow-up check, periodic, inflow, outflow
        self.finish_step(dt)
    }
}
