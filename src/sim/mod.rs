//! The simulation: its state, the scene it was built from, and the step in the paper's order
//! (Figure 3): neighbours, density and pressure, accelerations, bodies, leapfrog, boundaries.
//!
//! `Simulation` holds the state (time, points, board, counters) beside what is built once
//! from the scene (`scheme`: the scheme and the boundaries; `settings`: the step's
//! parameters), what the step computes into (`workspace`) and how it runs (`stepper`: the
//! measured choices of the execution policy). `step.rs` is the step, `phases.rs` its phases.

mod phases;
mod scheme;
mod settings;
mod step;
mod stepper;
#[cfg(test)]
mod tests;
mod workspace;

pub use settings::StepSettings;

use crate::boundary::BoundaryCounters;
use crate::coupling::Board;
use crate::diagnostics::Diagnostics;
use crate::error::{Result, SimError};
use crate::exec::SplitPolicy;
use crate::fluid::Tait;
use crate::kernel::Kernel;
#[cfg(test)]
use crate::neighbours::NeighbourLists;
use crate::particles::Particles;
use crate::rigid::BodyDim;
use crate::scene::SceneConfig;
use crate::sim_build::{initial_points, InitialPoints};
use scheme::{Boundaries, Scheme};
use std::time::Duration;
use stepper::Stepper;
use workspace::Workspace;

/// Wall-clock time spent in each phase of the step, summed over steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct PhaseTimings {
    pub neighbours: Duration,
    pub density: Duration,
    pub forces: Duration,
    /// The board: (3.22) sums, control and the body step.
    pub bodies: Duration,
    pub integrate: Duration,
    pub boundaries: Duration,
    pub steps: u64,
}

impl<D: BodyDim> std::fmt::Debug for Simulation<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("scene", &self.config.name)
            .field("dimension", &D::N)
            .field("time", &self.time)
            .field("step", &self.step)
            .field("points", &self.particles.len())
            .finish()
    }
}

pub struct Simulation<D: BodyDim> {
    pub config: SceneConfig,
    pub particles: Particles<D>,
    pub time: f64,
    pub step: u64,
    pub counters: BoundaryCounters,
    pub timings: PhaseTimings,
    /// The surfboard, if the scene has one.
    pub board: Option<Board<D>>,
    /// Whether the half-step start (3.16) has been done.
    pub(crate) started: bool,
    /// The step tau taken last (the scene's dt unless `[time.adaptive]`).
    pub(crate) dt_last: f64,
    scheme: Scheme<D>,
    bounds: Boundaries<D>,
    settings: StepSettings,
    work: Workspace<D>,
    stepper: Stepper,
}

impl<D: BodyDim> Simulation<D> {
    /// Builds the initial state of a validated scene.
    pub fn new(config: SceneConfig) -> Result<Self> {
        config.validate()?;
        if config.dimension != D::N {
            return Err(SimError::scene(
                "dimension",
                format!(
                    "scene is {}D but a {} simulation was requested",
                    config.dimension,
                    D::NAME
                ),
            ));
        }
        let InitialPoints {
            mut particles,
            inflows,
            board,
        } = initial_points::<D>(&config)?;
        let bounds = Boundaries::of_scene(&config, inflows)?;
        bounds
            .periodic
            .wrap::<D>(&mut particles.pos, &particles.kind);
        Ok(Self {
            scheme: Scheme::of_scene(&config),
            bounds,
            settings: StepSettings::of_scene(&config)?,
            work: Workspace::new(),
            stepper: Stepper::default(),
            particles,
            time: 0.0,
            step: 0,
            counters: BoundaryCounters::default(),
            timings: PhaseTimings::default(),
            board,
            started: false,
            dt_last: config.time.dt,
            config,
        })
    }

    /// The time step: the scene's, or with `[time.adaptive]` the one taken last.
    pub fn dt(&self) -> f64 {
        self.dt_last
    }

    pub fn kernel(&self) -> &Kernel<D> {
        &self.scheme.kernel
    }

    pub fn eos(&self) -> &Tait {
        &self.scheme.eos
    }

    /// The step's parameters, resolved from the scene.
    pub fn settings(&self) -> &StepSettings {
        &self.settings
    }

    /// Whether walls and board points integrate their density (`numerics.boundary_density`).
    pub fn dynamic_boundaries(&self) -> bool {
        self.settings.dynamic_boundaries
    }

    /// Body force b(t): gravity, raised smoothly over `time.gravity_ramp` if set.
    pub fn body_force(&self, t: f64) -> D::V {
        self.scheme.body_force(t)
    }

    /// Pressure of point `i` by (3.12).
    pub fn pressure(&self, i: usize) -> f64 {
        self.scheme.eos.pressure(self.particles.rho[i])
    }

    pub fn diagnostics(&self) -> Diagnostics {
        Diagnostics::measure(
            &self.particles,
            self.scheme.eos.rho0,
            self.step,
            self.time,
            self.dt(),
            self.counters,
        )
    }

    /// Starts the list build's choice of storing every group on the way that pays for a flow
    /// that has moved (a restored snapshot) rather than for a lattice.
    pub(crate) fn expect_moved_flow(&mut self) {
        self.stepper.expect_moved_flow();
    }

    /// How a small scene chooses whether its step splits ([`crate::exec::SplitChoice`]);
    /// measured by default.
    pub fn set_split_policy(&mut self, policy: SplitPolicy) {
        self.stepper.set_split_policy(policy);
    }

    /// Steps until `time` reaches `end` (within half a step), calling `each` after every step.
    pub fn run_until(&mut self, end: f64, mut each: impl FnMut(&Self) -> Result<()>) -> Result<()> {
        while self.time < end - 0.5 * self.dt() {
            self.step()?;
            each(self)?;
        }
        Ok(())
    }

    /// Whether the board's centre of mass has left the domain (non-periodic axes).
    pub fn board_outside(&self) -> bool {
        self.board
            .as_ref()
            .is_some_and(|b| self.bounds.free.outside(b.body.position()).0 > 0.0)
    }

    /// Neighbours listed for point `i` in the last step (points are reordered by then).
    pub fn neighbour_count(&self, i: usize) -> usize {
        self.work.lists.count(i)
    }

    /// The neighbour lists of the last step.
    #[cfg(test)]
    pub(crate) fn lists(&self) -> &NeighbourLists<D> {
        &self.work.lists
    }

    /// Neighbour pairs listed in the last step (for benchmarks).
    pub fn pair_count(&self) -> usize {
        self.work.lists.pair_count()
    }

    /// Candidates the last list build tested (for benchmarks).
    pub fn candidate_count(&self) -> usize {
        self.work.lists.candidate_count()
    }
}
