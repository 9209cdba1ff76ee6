//! The phases of the step ([`super::step`]), each on the state, the scheme and the workspace.

use super::Simulation;
use crate::adaptive_step::adapted_dt;
use crate::dim::Vector;
use crate::error::{Result, SimError};
use crate::exec::fill_with;
use crate::fluid::{continuity, momentum};
use crate::leapfrog;
use crate::rigid::BodyDim;
use crate::stability;
use std::time::Instant;

impl<D: BodyDim> Simulation<D> {
    /// Sorts points into cells (reordering the arrays if the scene asks) and builds the lists.
    pub(super) fn update_neighbours(&mut self) -> Result<()> {
        let support = self.scheme.kernel.support();
        let dynamic = self.settings.walls_see_fluid;
        let w = &mut self.work;
        w.grid.sort::<D>(
            &self.particles.pos,
            &self.bounds.grid_axes,
            support,
            &mut w.order,
        )?;
        let order = if self.settings.reorder {
            // No point changed cell (a calm or small scene): the arrays are sorted already.
            if !w.order.iter().enumerate().all(|(k, &o)| o as usize == k) {
                self.particles.permute(&w.order, &mut w.permute);
            }
            None
        } else {
            Some(&w.order[..])
        };
        w.lists.build(
            &w.grid,
            order,
            &self.particles.pos,
            &self.particles.kind,
            &self.scheme.kernel,
            dynamic,
        );
        Ok(())
    }

    /// Pressure (3.12) and acceleration (3.11) at the current time.
    pub(super) fn compute_accelerations(&mut self) {
        let t0 = Instant::now();
        let b = self.body_force(self.time);
        let (s, w) = (&mut self.scheme, &mut self.work);
        if let Some(adami) = &mut s.adami {
            let p = &mut self.particles;
            adami.extrapolate_densities(&w.lists, &s.kernel, &s.eos, &p.kind, b, &mut p.rho);
        }
        let n = self.particles.len();
        let p = &self.particles;
        let eos = s.eos;
        fill_with(&mut w.p_over_rho2, n, |i| {
            let rho = p.rho[i];
            eos.pressure(rho) / (rho * rho)
        });
        w.acc.resize(n, D::V::ZERO);
        // u(t): the (3.15) extrapolation for fluid; walls, ghosts and the board carry theirs.
        let viscous = s.viscosity.as_ref().map(|visc| visc.state(&p.vel, &p.rho));
        momentum::accelerations(
            &w.lists,
            &p.kind,
            &p.mass,
            &w.p_over_rho2,
            b,
            viscous.as_ref(),
            &mut w.acc_windows,
            &mut w.acc,
        );
        self.timings.forces += t0.elapsed();
    }

    /// Density rate (3.9) with the velocities the density update chose.
    pub(super) fn compute_density_rates(&mut self, use_half_step: bool) {
        let t0 = Instant::now();
        let p = &self.particles;
        let w = &mut self.work;
        w.drho.resize(p.len(), 0.0);
        let vel = if use_half_step { &p.vel_half } else { &p.vel };
        let dynamic = self.settings.dynamic_boundaries;
        let b = self.scheme.body_force(self.time);
        if let Some(diffusion) = &self.scheme.diffusion {
            // delta-SPH summed with (3.9) in one pass over the pairs (the same bits as two).
            let term = diffusion.term::<D>(&p.kind, &p.rho, &p.mass, b);
            continuity::density_rates_with(
                &w.lists,
                &p.kind,
                vel,
                &p.rho,
                &p.mass,
                dynamic,
                &term,
                |i, sum| diffusion.rate(p.kind[i], sum),
                &mut w.drho_pair_windows,
                &mut w.drho_pairs,
                &mut w.drho,
            );
        } else {
            continuity::density_rates(
                &w.lists,
                &p.kind,
                vel,
                &p.rho,
                &p.mass,
                dynamic,
                &mut w.drho_windows,
                &mut w.drho,
            );
        }
        self.timings.density += t0.elapsed();
    }

    /// The step tau and the step across which u(t + tau/2) is kicked: the scene's tau for
    /// both, or with an adaptive step the new tau and the mean of the last and the new one
    /// (the variable-step leapfrog).
    pub(super) fn next_dt(&self) -> (f64, f64) {
        let settings = &self.settings;
        let Some(criteria) = settings.adaptive else {
            return (settings.dt, settings.dt);
        };
        let f = &self.config.fluid;
        let mut dt = adapted_dt(
            &self.particles,
            &self.work.acc,
            criteria,
            f.h,
            f.speed_of_sound,
            settings.dt,
        );
        // land on the scene's end rather than step past it
        let left = settings.end - self.time;
        if left > settings.end_tolerance * settings.end {
            dt = dt.min(left);
        }
        let kick_dt = if self.started {
            0.5 * (self.dt_last + dt)
        } else {
            dt
        };
        (dt, kick_dt)
    }

    /// The board's step over `dt` (3.22)-(3.26), if the scene has one.
    pub(super) fn step_board(&mut self, dt: f64) -> Result<()> {
        let b = self.body_force(self.time);
        let t1 = Instant::now();
        if let (Some(board), Some(body)) = (&mut self.board, self.settings.body) {
            let params = body.with_dt(dt)?;
            board
                .step(&mut self.particles, &self.work.acc, b, self.time, &params)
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
        Ok(())
    }

    /// The half-step start (3.16) on the first step, then the kick (3.13) over `kick_dt`.
    pub(super) fn kick(&mut self, dt: f64, kick_dt: f64) {
        let t2 = Instant::now();
        if !self.started {
            leapfrog::half_step_start(&mut self.particles, &self.work.acc, dt); // (3.16)
            self.started = true;
        }
        leapfrog::kick(&mut self.particles, &self.work.acc, kick_dt);
        self.timings.integrate += t2.elapsed();
    }

    /// [Shifting computed], the drift (3.14), (3.15) and the density update, [shifting
    /// applied].
    pub(super) fn drift(&mut self, dt: f64) {
        let t3 = Instant::now();
        let s = &mut self.scheme;
        let dynamic = self.settings.dynamic_boundaries.then_some(s.eos.rho0);
        if let Some(shifting) = &mut s.shifting {
            let p = &self.particles;
            shifting.compute(
                &self.work.lists,
                &s.kernel,
                &p.kind,
                &p.vel_half,
                &p.rho,
                &p.mass,
                dt,
            );
        }
        let w = &self.work;
        leapfrog::drift(&mut self.particles, &w.acc, &w.drho, dt, dynamic);
        if let Some(shifting) = &s.shifting {
            shifting.apply(&mut self.particles.pos);
        }
        self.timings.integrate += t3.elapsed();
    }

    /// Advances the clock by `dt`, fails the step on a blow-up, then applies the boundaries.
    pub(super) fn finish_step(&mut self, dt: f64) -> Result<()> {
        let t4 = Instant::now();
        self.step += 1;
        self.dt_last = dt;
        self.time = if self.settings.adaptive.is_some() {
            self.time + dt
        } else {
            self.step as f64 * dt
        };
        let lists = &self.work.lists;
        let check = stability::find_problem(
            &self.particles,
            self.scheme.eos.rho0,
            self.settings.max_density_error,
            self.settings.density_check_min_neighbours,
            &|i| lists.count(i),
            dt,
            self.scheme.kernel.h(),
            &self.bounds.free,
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
        let rho0 = self.scheme.eos.rho0;
        let (bounds, p) = (&mut self.bounds, &mut self.particles);
        if bounds.periodic.is_active() {
            bounds.periodic.wrap::<D>(&mut p.pos, &p.kind);
        }
        for inflow in &bounds.inflows {
            inflow.update(p, rho0, &mut self.counters);
        }
        if bounds.free.has_open_face() {
            bounds
                .free
                .update(p, rho0, &mut self.counters, &mut self.work.remove);
        }
    }
}
