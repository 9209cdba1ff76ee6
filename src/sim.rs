//! The simulation: state, the scene it was built from, and the step in the paper's order
//! (Figure 3): neighbours, density and pressure, accelerations, bodies, leapfrog, boundaries.

use crate::adaptive_step::adapted_dt;
use crate::boundary::adami_walls::AdamiWalls;
use crate::boundary::{BoundaryCounters, FreeBoundary, Inflow, Periodic};
use crate::coupling::Board;
use crate::diagnostics::Diagnostics;
use crate::dim::{Dim, Vector};
use crate::error::{Result, SimError};
use crate::fluid::artificial_viscosity::ArtificialViscosity;
use crate::fluid::density_diffusion::DensityDiffusion;
use crate::fluid::shifting::Shifting;
use crate::fluid::{continuity, momentum, Tait};
use crate::kernel::Kernel;
use crate::leapfrog::{self, DensityUpdate};
use crate::neighbours::{
    fill_with, has_avx2, CellGrid, GridAxis, NeighbourLists, SplitChoice, SplitPolicy, SumWindows,
};
use crate::particles::{Particles, PermuteScratch};
use crate::scene::{initial_points, BoundaryDensity, InitialPoints, Precision, SceneConfig};
use crate::stability;
use std::time::{Duration, Instant};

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

impl<D: Dim> std::fmt::Debug for Simulation<D> {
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

pub struct Simulation<D: Dim> {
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
    kernel: Kernel<D>,
    eos: Tait,
    /// Not the paper's (inviscid) scheme: only if a scene sets `numerics.artificial_viscosity`.
    viscosity: Option<ArtificialViscosity>,
    /// Not the paper's: only if a scene sets `numerics.density_diffusion`.
    diffusion: Option<DensityDiffusion>,
    /// Not the paper's: only if a scene sets `numerics.boundary_density = "adami"`.
    adami: Option<AdamiWalls<D::V>>,
    /// Not the paper's: only if a scene sets `numerics.shifting`.
    shifting: Option<Shifting<D>>,
    gravity: D::V,
    periodic: Periodic,
    free: FreeBoundary<D>,
    inflows: Vec<Inflow<D>>,
    grid_axes: Vec<GridAxis>,
    grid: CellGrid,
    lists: NeighbourLists<D>,
    order: Vec<u32>,
    permute: PermuteScratch<D>,
    /// Whether a small scene's step splits its loops (measured as the run goes).
    split: SplitChoice,
    /// Whether a 3D AVX2 or AVX-512 list build stores every group of candidates (measured as
    /// the run goes, on the neighbour phase's time). A scene's lattice starts branching on empty
    /// groups, a flow restored from a snapshot storing every group ([`Self::expect_moved_flow`]).
    every_group: SplitChoice,
    acc: Vec<D::V>,
    drho: Vec<f64>,
    /// The per-chunk partial sums of (3.11) and (3.9).
    acc_windows: SumWindows<D::V>,
    drho_windows: SumWindows<f64>,
    p_over_rho2: Vec<f64>,
    remove: Vec<bool>,
    /// The f32 columns of the pair sums under `numerics.precision = "f32"`, else None.
    single: Option<Box<SingleColumns>>,
}

/// What the single-precision pair sums read, kept from step to step.
#[derive(Debug, Default)]
struct SingleColumns {
    momentum: momentum::MomentumColumns32,
    continuity: continuity::ContinuityColumns32,
}

fn vector<D: Dim>(v: &[f64]) -> D::V {
    D::V::from_slice(v)
}

impl<D: Dim> Simulation<D> {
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
        if config.numerics.precision == Precision::F32 && !has_avx2() {
            return Err(SimError::scene(
                "numerics.precision",
                "\"f32\" needs a processor with AVX2 (x86-64), which this one lacks: use \"f64\"",
            ));
        }
        let f = &config.fluid;
        let rho0 = f.rho0;
        let InitialPoints {
            mut particles,
            inflows,
            board,
        } = initial_points::<D>(&config)?;

        let n = D::N;
        let d = &config.domain;
        let mut periodic_flags = [false; 3];
        let mut periodic_axes = Vec::new();
        let mut grid_axes = Vec::new();
        for (axis, flag) in periodic_flags.iter_mut().enumerate().take(n) {
            if config.is_periodic(axis) {
                *flag = true;
                periodic_axes.push((axis, d.min[axis], d.max[axis] - d.min[axis]));
                grid_axes.push(GridAxis::Periodic {
                    min: d.min[axis],
                    length: d.max[axis] - d.min[axis],
                });
            } else {
                grid_axes.push(GridAxis::Open);
            }
        }
        let mut open = [[false; 2]; 3];
        for face in config.open_faces()? {
            open[face.axis][face.upper as usize] = true;
        }
        let free = FreeBoundary {
            min: vector::<D>(&d.min),
            max: vector::<D>(&d.max),
            open,
            periodic: periodic_flags,
            h: f.h,
            removal_distance: config.numerics.ghost_removal_distance * f.h,
        };
        let periodic = Periodic {
            axes: periodic_axes,
        };
        periodic.wrap::<D>(&mut particles.pos, &particles.kind);

        let kernel = Kernel::new(config.numerics.kernel, f.h);
        Ok(Self {
            shifting: (config.numerics.shifting > 0.0)
                .then(|| Shifting::new(config.numerics.shifting, &kernel, f.spacing)),
            kernel,
            eos: Tait::new(rho0, f.speed_of_sound, f.gamma),
            viscosity: (config.numerics.artificial_viscosity > 0.0).then(|| {
                ArtificialViscosity::new(
                    config.numerics.artificial_viscosity,
                    f.speed_of_sound,
                    f.h,
                )
            }),
            diffusion: (config.numerics.density_diffusion > 0.0).then(|| {
                DensityDiffusion::new(
                    config.numerics.density_diffusion,
                    f.h,
                    f.speed_of_sound,
                    rho0,
                )
            }),
            adami: (config.numerics.boundary_density == BoundaryDensity::Adami)
                .then(AdamiWalls::default),
            gravity: vector::<D>(&config.time.gravity),
            periodic,
            free,
            inflows,
            grid_axes,
            grid: CellGrid::default(),
            lists: NeighbourLists::default(),
            order: Vec::new(),
            permute: PermuteScratch::default(),
            split: SplitChoice::default(),
            every_group: SplitChoice::starting_with(false),
            acc: Vec::new(),
            drho: Vec::new(),
            acc_windows: SumWindows::default(),
            drho_windows: SumWindows::default(),
            p_over_rho2: Vec::new(),
            remove: Vec::new(),
            single: (config.numerics.precision == Precision::F32).then(Box::default),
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
        &self.kernel
    }

    pub fn eos(&self) -> &Tait {
        &self.eos
    }

    /// Whether walls and board points integrate their density (`numerics.boundary_density`).
    pub fn dynamic_boundaries(&self) -> bool {
        self.config.numerics.boundary_density == BoundaryDensity::Dynamic
    }

    /// Body force b(t): gravity, raised smoothly over `time.gravity_ramp` if set.
    pub fn body_force(&self, t: f64) -> D::V {
        let ramp = self.config.time.gravity_ramp;
        if ramp > 0.0 && t < ramp {
            self.gravity * (0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()))
        } else {
            self.gravity
        }
    }

    /// Pressure of point `i` by (3.12).
    pub fn pressure(&self, i: usize) -> f64 {
        self.eos.pressure(self.particles.rho[i])
    }

    pub fn diagnostics(&self) -> Diagnostics {
        Diagnostics::measure(
            &self.particles,
            self.eos.rho0,
            self.step,
            self.time,
            self.dt(),
            self.counters,
        )
    }

    /// Sorts points into cells (reordering the arrays if the scene asks) and builds the lists.
    fn update_neighbours(&mut self) -> Result<()> {
        let support = self.kernel.support();
        let dynamic = self.config.numerics.walls_see_fluid();
        self.grid.sort::<D>(
            &self.particles.pos,
            &self.grid_axes,
            support,
            &mut self.order,
        )?;
        if self.config.numerics.reorder {
            // No point changed cell (a calm or small scene): the arrays are sorted already.
            if !self.order.iter().enumerate().all(|(k, &o)| o as usize == k) {
                self.particles.permute(&self.order, &mut self.permute);
            }
            self.lists.build(
                &self.grid,
                None,
                &self.particles.pos,
                &self.particles.kind,
                &self.kernel,
                dynamic,
            );
        } else {
            self.lists.build(
                &self.grid,
                Some(&self.order),
                &self.particles.pos,
                &self.particles.kind,
                &self.kernel,
                dynamic,
            );
        }
        Ok(())
    }

    /// Pressure (3.12) and acceleration (3.11) at the current time.
    fn compute_accelerations(&mut self) {
        let t0 = Instant::now();
        let b = self.body_force(self.time);
        if let Some(adami) = &mut self.adami {
            let p = &mut self.particles;
            adami.extrapolate_densities(
                &self.lists,
                &self.kernel,
                &self.eos,
                &p.kind,
                b,
                &mut p.rho,
            );
        }
        let n = self.particles.len();
        let p = &self.particles;
        let eos = self.eos;
        fill_with(&mut self.p_over_rho2, n, |i| {
            let rho = p.rho[i];
            eos.pressure(rho) / (rho * rho)
        });
        self.acc.resize(n, D::V::ZERO);
        // u(t): the (3.15) extrapolation for fluid; walls, ghosts and the board carry theirs.
        let viscous = self
            .viscosity
            .as_ref()
            .map(|visc| visc.state(&p.vel, &p.rho));
        momentum::accelerations(
            &self.lists,
            &p.kind,
            &p.mass,
            &self.p_over_rho2,
            b,
            viscous.as_ref(),
            self.single.as_deref_mut().map(|s| &mut s.momentum),
            &mut self.acc_windows,
            &mut self.acc,
        );
        self.timings.forces += t0.elapsed();
    }

    /// Density rate (3.9) with the velocities the density update chose.
    fn compute_density_rates(&mut self, use_half_step: bool) {
        let t0 = Instant::now();
        let p = &self.particles;
        self.drho.resize(p.len(), 0.0);
        let vel = if use_half_step { &p.vel_half } else { &p.vel };
        let dynamic = self.dynamic_boundaries();
        continuity::density_rates(
            &self.lists,
            &p.kind,
            vel,
            &p.rho,
            &p.mass,
            dynamic,
            self.single.as_deref_mut().map(|s| &mut s.continuity),
            &mut self.drho_windows,
            &mut self.drho,
        );
        let b = self.body_force(self.time);
        if let Some(diffusion) = &mut self.diffusion {
            let p = &self.particles;
            diffusion.add_rates(&self.lists, &p.kind, &p.rho, &p.mass, b, &mut self.drho);
        }
        self.timings.density += t0.elapsed();
    }

    /// One step t -> t + tau, in the order of the paper's Figure 3.
    ///
    /// A step whose loops split into rayon tasks runs on a thread of the pool: called from
    /// outside it (a plain loop of steps, Python), each of the step's dozen parallel loops would
    /// otherwise be sent to the pool and waited for on its own, which on two threads cost the 2D
    /// scene most of what splitting gains. Where the step runs changes none of its results.
    ///
    /// A small scene splits its loops or not as its [`SplitChoice`] measures pays.
    pub fn step(&mut self) -> Result<()> {
        let n = self.particles.len();
        let parallel = rayon::current_num_threads() > 1 && !crate::neighbours::serial_mode();
        let choosing = parallel && self.lists.is_small(n);
        self.lists.split_small = choosing && self.split.next();
        // The same lists either way; which is faster depends on how the flow has mixed.
        let choosing_scan = D::N == 3 && has_avx2();
        self.lists.every_group = choosing_scan && self.every_group.next();
        let neighbours_before = self.timings.neighbours;
        let splits = parallel && !self.lists.inline_below(n);
        let started = Instant::now();
        let done = if splits && rayon::current_thread_index().is_none() {
            rayon::scope(|_| self.step_here())
        } else {
            self.step_here()
        };
        if choosing {
            self.split.record(started.elapsed().as_secs_f64());
        }
        if choosing_scan {
            let neighbours = self.timings.neighbours - neighbours_before;
            self.every_group.record(neighbours.as_secs_f64());
        }
        done
    }

    /// Starts the list build's choice (`every_group`) on the way that pays for a flow
    /// that has moved (a restored snapshot) rather than for a lattice.
    pub(crate) fn expect_moved_flow(&mut self) {
        self.every_group = SplitChoice::starting_with(true);
    }

    /// How a small scene chooses whether its step splits ([`SplitChoice`]); measured by default.
    pub fn set_split_policy(&mut self, policy: SplitPolicy) {
        self.split = SplitChoice::with_policy(policy);
    }

    /// [`Self::step`] on the calling thread.
    fn step_here(&mut self) -> Result<()> {
        let mut dt = self.config.time.dt;
        let t0 = Instant::now();
        self.update_neighbours()?;
        self.timings.neighbours += t0.elapsed();

        let staggered = self.config.numerics.density_update == DensityUpdate::Staggered;
        if !staggered {
            self.compute_density_rates(false);
        }
        self.compute_accelerations();
        // The step across which u(t + tau/2) is kicked: tau, or with an adaptive step the mean
        // of the last and the new one (the variable-step leapfrog).
        let mut kick_dt = dt;
        if let Some(criteria) = self.config.time.adaptive {
            let f = &self.config.fluid;
            dt = adapted_dt(
                &self.particles,
                &self.acc,
                criteria,
                f.h,
                f.speed_of_sound,
                dt,
            );
            // land on the scene's end rather than step past it
            let left = self.config.time.end - self.time;
            if left > 1e-12 * self.config.time.end {
                dt = dt.min(left);
            }
            kick_dt = if self.started {
                0.5 * (self.dt_last + dt)
            } else {
                dt
            };
        }
        let b = self.body_force(self.time);
        let t1 = Instant::now();
        if let Some(board) = &mut self.board {
            board
                .step(&mut self.particles, &self.acc, b, self.time, dt)
                .map_err(|e| match e {
                    SimError::BlowUp { time, cause, .. } => SimError::BlowUp {
                        step: self.step + 1,
                        time,
                        cause,
                    },
                    other => other,
                })?;
        }

        self.timings.bodies += t1.elapsed();

        let t2 = Instant::now();
        if !self.started {
            leapfrog::half_step_start(&mut self.particles, &self.acc, dt); // (3.16)
            self.started = true;
        }
        leapfrog::kick(&mut self.particles, &self.acc, kick_dt);
        self.timings.integrate += t2.elapsed();
        if staggered {
            self.compute_density_rates(true);
        }
        let t3 = Instant::now();
        let dynamic = self.dynamic_boundaries().then_some(self.eos.rho0);
        if let Some(shifting) = &mut self.shifting {
            let p = &self.particles;
            shifting.compute(
                &self.lists,
                &self.kernel,
                &p.kind,
                &p.vel_half,
                &p.rho,
                &p.mass,
                dt,
            );
        }
        leapfrog::drift(&mut self.particles, &self.acc, &self.drho, dt, dynamic);
        if let Some(shifting) = &self.shifting {
            shifting.apply(&mut self.particles.pos);
        }
        self.timings.integrate += t3.elapsed();

        let t4 = Instant::now();
        self.step += 1;
        self.dt_last = dt;
        self.time = if self.config.time.adaptive.is_some() {
            self.time + dt
        } else {
            self.step as f64 * dt
        };
        let lists = &self.lists;
        let check = stability::find_problem(
            &self.particles,
            self.eos.rho0,
            self.config.numerics.max_density_error,
            self.config.numerics.density_check_min_neighbours,
            &|i| lists.count(i),
            dt,
            self.kernel.h(),
            &self.free,
        );
        if let Some((_, cause)) = check {
            return Err(SimError::BlowUp {
                step: self.step,
                time: self.time,
                cause,
            });
        }
        self.apply_boundaries();
        self.timings.boundaries += t4.elapsed();
        self.timings.steps += 1;
        Ok(())
    }

    fn apply_boundaries(&mut self) {
        let rho0 = self.eos.rho0;
        if self.periodic.is_active() {
            self.periodic
                .wrap::<D>(&mut self.particles.pos, &self.particles.kind);
        }
        for inflow in &self.inflows {
            inflow.update(&mut self.particles, rho0, &mut self.counters);
        }
        if self.free.has_open_face() {
            self.free.update(
                &mut self.particles,
                rho0,
                &mut self.counters,
                &mut self.remove,
            );
        }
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
            .is_some_and(|b| self.free.outside(b.body.position()).0 > 0.0)
    }

    /// Neighbours listed for point `i` in the last step (points are reordered by then).
    pub fn neighbour_count(&self, i: usize) -> usize {
        self.lists.count(i)
    }

    /// The neighbour lists of the last step.
    #[cfg(test)]
    pub(crate) fn lists(&self) -> &NeighbourLists<D> {
        &self.lists
    }

    /// Neighbour pairs listed in the last step (for benchmarks).
    pub fn pair_count(&self) -> usize {
        self.lists.pair_count()
    }

    /// Candidates the last list build tested (for benchmarks).
    pub fn candidate_count(&self) -> usize {
        self.lists.candidate_count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use crate::particles::Kind;

    /// (3.11) and (3.9) summed from each point's side over the directed lists, as before the
    /// symmetric pair sums: the reference they must match to rounding.
    fn directed_sums<D: Dim>(sim: &Simulation<D>) -> (Vec<D::V>, Vec<f64>) {
        let p = &sim.particles;
        let b = sim.body_force(sim.time);
        let visc = sim.viscosity.as_ref().map(|v| v.state(&p.vel, &p.rho));
        let mut acc = vec![D::V::ZERO; p.len()];
        sim.lists.par_for_each_point(&mut acc, |i, slot, pairs| {
            let (mut sum, mut viscous) = (D::V::ZERO, D::V::ZERO);
            for pair in pairs {
                let j = pair.j;
                sum += pair.grad * (p.mass[j] * (sim.p_over_rho2[i] + sim.p_over_rho2[j]));
                if let (Some(v), Kind::Fluid) = (&visc, p.kind[i]) {
                    viscous += v.pair_term(i, &pair, p.mass[j]);
                }
            }
            *slot = match p.kind[i] {
                Kind::Fluid => (b - sum) - viscous,
                Kind::Rigid => -sum,
                _ => D::V::ZERO,
            };
        });
        let mut drho = vec![0.0; p.len()];
        let dynamic = sim.dynamic_boundaries();
        sim.lists.par_for_each_point(&mut drho, |i, slot, pairs| {
            let mut sum = 0.0;
            for pair in pairs {
                let j = pair.j;
                sum += p.mass[j] / p.rho[j] * (p.vel[i] - p.vel[j]).dot(pair.grad);
            }
            *slot = if p.kind[i].has_density_rate(dynamic) {
                p.rho[i] * sum
            } else {
                0.0
            };
        });
        (acc, drho)
    }

    /// delta-SPH (Fourtakas term) and the Adami extrapolation as pair sums equal their
    /// per-point sums over the directed lists, as they were first written, to rounding.
    #[test]
    fn delta_sph_and_adami_walls_match_their_directed_sums() {
        let robust = ["numerics.profile=\"robust\"".to_string()];
        let cfg = SceneConfig::load_with("hydrostatic_2d", &robust).unwrap();
        let mut sim = Simulation::<D2>::new(cfg).unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        sim.update_neighbours().unwrap();
        let b = sim.body_force(sim.time);
        let (kernel, eos) = (&sim.kernel, sim.eos);
        let p = &sim.particles;
        let before = p.rho.clone();
        let mut expected = before.clone();
        sim.lists
            .par_for_each_point(&mut expected, |i, slot, pairs| {
                if !matches!(p.kind[i], Kind::Wall | Kind::Rigid) {
                    return;
                }
                let (mut weight, mut pressure, mut moment) = (0.0, 0.0, glam::DVec2::ZERO);
                for pair in pairs {
                    let w = kernel.value(pair.r.length());
                    weight += w;
                    pressure += eos.pressure(before[pair.j]) * w;
                    moment += pair.r * (before[pair.j] * w);
                }
                *slot = if weight > 0.0 {
                    eos.density(((pressure + b.dot(moment)) / weight).max(0.0))
                } else {
                    eos.rho0
                };
            });
        let mut rho = before.clone();
        let walls = sim.adami.as_mut().unwrap();
        walls.extrapolate_densities(&sim.lists, kernel, &eos, &p.kind, b, &mut rho);
        let mut walls_seen = 0;
        for i in 0..rho.len() {
            let d = (rho[i] - expected[i]).abs();
            assert!(d <= 1e-12 * expected[i], "wall density of {i} off by {d:e}");
            walls_seen += usize::from(p.kind[i] == Kind::Wall && rho[i] != before[i]);
        }
        assert!(walls_seen > 50, "only {walls_seen} wall densities changed");

        let diffusion = sim.diffusion.as_mut().unwrap();
        let f = &sim.config.fluid;
        let hydrostatic = f.rho0 / (f.speed_of_sound * f.speed_of_sound);
        let (scale, eta2) = (diffusion.scale_for_tests(), 0.01 * f.h * f.h);
        let mut reference = vec![0.0; p.len()];
        sim.lists
            .par_for_each_point(&mut reference, |i, slot, pairs| {
                if p.kind[i] != Kind::Fluid {
                    return;
                }
                let mut sum = 0.0;
                for pair in pairs.filter(|pair| p.kind[pair.j] == Kind::Fluid) {
                    let (j, r) = (pair.j, pair.r);
                    let dynamic = (before[j] - before[i]) + hydrostatic * b.dot(r);
                    sum += dynamic * -r.dot(pair.grad) / (r.length_squared() + eta2)
                        * (p.mass[j] / before[j]);
                }
                *slot = scale * sum;
            });
        let mut drho = vec![0.0; p.len()];
        diffusion.add_rates(&sim.lists, &p.kind, &before, &p.mass, b, &mut drho);
        let top = reference.iter().map(|d| d.abs()).fold(0.0, f64::max);
        assert!(top > 0.0);
        for i in 0..drho.len() {
            let d = (drho[i] - reference[i]).abs();
            assert!(
                d <= 1e-11 * top,
                "diffusion of {i} off by {d:e} (largest {top:e})"
            );
        }
    }

    /// The scene after `steps` steps, its lists built for the state it is in.
    fn stepped<D: Dim>(scene: &str, overrides: &[String], steps: usize) -> Simulation<D> {
        let cfg = SceneConfig::load_with(scene, overrides).unwrap();
        let mut sim = Simulation::<D>::new(cfg).unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        sim.update_neighbours().unwrap();
        sim
    }

    fn check_against_directed<D: Dim>(scene: &str, overrides: &[String], steps: usize) {
        let mut sim = stepped::<D>(scene, overrides, steps);
        sim.compute_accelerations();
        sim.compute_density_rates(false);
        let (acc, drho) = directed_sums(&sim);
        let acc_scale = acc.iter().map(|a| a.length()).fold(1.0, f64::max);
        let drho_scale = drho.iter().map(|d| d.abs()).fold(1.0, f64::max);
        for i in 0..acc.len() {
            let da = (acc[i] - sim.acc[i]).length();
            assert!(da <= 1e-11 * acc_scale, "{scene}: acc of {i} off by {da:e}");
            let dd = (drho[i] - sim.drho[i]).abs();
            assert!(
                dd <= 1e-11 * drho_scale,
                "{scene}: drho of {i} off by {dd:e}"
            );
        }
    }

    /// The four-lane sums (AVX2) are the pair-by-pair sums bit for bit.
    #[cfg(target_arch = "x86_64")]
    fn check_lanes<D: Dim>(scene: &str, overrides: &[String], steps: usize) {
        use crate::neighbours::LANES_ENABLED;
        use std::sync::atomic::Ordering::Relaxed;
        struct Restore;
        impl Drop for Restore {
            fn drop(&mut self) {
                LANES_ENABLED.store(true, Relaxed);
            }
        }
        let mut sim = stepped::<D>(scene, overrides, steps);
        let mut sums = |lanes: bool| {
            let _restore = Restore;
            LANES_ENABLED.store(lanes, Relaxed);
            sim.compute_accelerations();
            sim.compute_density_rates(false);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let acc: Vec<f64> = sim.acc.iter().flat_map(|a| a.to_vec()).collect();
            (bits(&acc), bits(&sim.drho))
        };
        let (by_lanes, by_pairs) = (sums(true), sums(false));
        let nonzero = by_pairs.0.iter().filter(|&&b| b != 0).count();
        assert!(nonzero > 100, "{scene}: only {nonzero} non-zero components");
        assert!(by_lanes.0 == by_pairs.0, "{scene}: accelerations differ");
        assert!(by_lanes.1 == by_pairs.1, "{scene}: density rates differ");
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lanes_match_the_pair_by_pair_sums_bit_for_bit() {
        if !crate::neighbours::has_avx2() {
            return;
        }
        check_lanes::<D2>("hydrostatic_2d", &[], 20);
        check_lanes::<D2>("surf_board_2d", &[], 20);
        check_lanes::<D2>(
            "surf_board_2d",
            &["numerics.artificial_viscosity=0".into()],
            20,
        );
        check_lanes::<D3>("surf_board_3d_coarse", &[], 5);
        check_lanes::<D3>("dam_break_3d", &[], 5);
    }

    /// The list builds (portable, AVX2, AVX-512 where the processor has them) list the same
    /// half pairs in the same order with the same factors bit for bit, on periodic and open,
    /// 2D and 3D scenes with walls, ghosts and a board.
    #[test]
    fn every_list_build_lists_the_same_pairs_bit_for_bit() {
        use crate::neighbours::with_widest_build;
        fn check<D: Dim>(scene: &str, steps: usize) {
            let mut sim = stepped::<D>(scene, &[], steps);
            let mut entries = |widest: u8, every_group: bool| {
                sim.lists.every_group = every_group;
                with_widest_build(widest, || sim.update_neighbours().unwrap());
                sim.lists.half_entries()
            };
            let portable = entries(0, false);
            assert!(portable.len() > 1000, "{scene}: {} entries", portable.len());
            for (widest, build) in [(1, "AVX2"), (2, "AVX-512")] {
                for every_group in [false, true] {
                    assert!(
                        entries(widest, every_group) == portable,
                        "{scene}: the {build} build (every group: {every_group}) differs"
                    );
                }
            }
        }
        check::<D2>("surf_board_2d", 20);
        check::<D2>("hydrostatic_2d", 20);
        check::<D3>("surf_board_3d_coarse", 5);
        check::<D3>("dam_break_3d", 5);
    }

    /// The single-precision sums (`numerics.precision = "f32"`) equal the f64 ones on the same
    /// state to f32 rounding: every term (pressure, viscosity, continuity) is in them, on
    /// periodic, viscous and inviscid, 2D and 3D scenes.
    #[test]
    fn single_precision_sums_match_the_f64_sums_to_f32_rounding() {
        if !crate::neighbours::has_avx2() {
            return;
        }
        check_single::<D2>("surf_board_2d", &[], 20);
        check_single::<D2>(
            "surf_board_2d",
            &["numerics.artificial_viscosity=0".into()],
            20,
        );
        check_single::<D2>("hydrostatic_2d", &[], 20);
        check_single::<D3>("surf_board_3d_coarse", &[], 5);
        check_single::<D3>("dam_break_3d", &[], 5);
    }

    fn check_single<D: Dim>(scene: &str, overrides: &[String], steps: usize) {
        let mut sim = stepped::<D>(scene, overrides, steps);
        sim.compute_accelerations();
        sim.compute_density_rates(false);
        let (acc, drho) = (sim.acc.clone(), sim.drho.clone());
        sim.single = Some(Box::default());
        sim.compute_accelerations();
        sim.compute_density_rates(false);
        let acc_scale = acc.iter().map(|a| a.length()).fold(0.0, f64::max);
        let drho_scale = drho.iter().map(|d| d.abs()).fold(0.0, f64::max);
        let (mut worst_acc, mut worst_drho) = (0.0f64, 0.0f64);
        for i in 0..acc.len() {
            worst_acc = worst_acc.max((acc[i] - sim.acc[i]).length() / acc_scale);
            worst_drho = worst_drho.max((drho[i] - sim.drho[i]).abs() / drho_scale);
        }
        eprintln!(
            "{scene} {overrides:?}: f32 off by {worst_acc:.2e} (acc), {worst_drho:.2e} (drho)"
        );
        // f32 has 24 bits (6e-8); the differences are taken in f64, so what is left is the
        // rounding of each term, and of the cancelling terms of a point (measured 3e-8-8e-7)
        assert!(
            worst_acc < 2e-6 && worst_drho < 2e-6,
            "{scene}: f32 sums off by {worst_acc:e} (accelerations), {worst_drho:e} (density \
             rates) of the largest"
        );
        assert!(
            worst_acc > 0.0 && worst_drho > 0.0,
            "{scene}: the f32 sums did not run"
        );
    }

    /// The symmetric pair sums equal the per-point sums to rounding: periodic seams, walls,
    /// ghosts, the board, viscosity and dynamic boundaries, inline and split into tasks.
    #[test]
    fn symmetric_pair_sums_match_the_directed_sums() {
        check_against_directed::<D2>("hydrostatic_2d", &[], 20);
        check_against_directed::<D2>("surf_board_2d_stable", &[], 20);
        check_against_directed::<D2>("surf_board_2d", &["numerics.reorder=false".into()], 20);
        check_against_directed::<D3>("surf_board_3d_coarse", &[], 5);
        check_against_directed::<D3>("dam_break_3d", &[], 5);
    }
}
