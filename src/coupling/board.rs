//! The surfboard coupled to the flow: its points are SPH points of kind `Rigid` (density rho0,
//! fluid neighbours only); each step their fluid forces (3.22) and the foot forces (2.11)-(2.12)
//! move the body (3.23)-(3.24), which then places its points (3.25)-(3.26).

use crate::control::{FootForceParams, FootLoads, OdeController, OdeGains, TSource};
use crate::dim::Vector;
use crate::error::{Result, SimError};
use crate::particles::{Kind, Particles};
use crate::rigid::{AngVector, Angular, BodyDim, RigidBody, StepInfo, StepParams};
use crate::scene::{lattice_points, BoardHold, ControlMode, FootDirection, SceneConfig};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How far (1e-12 s) before `release_time` the board counts as released: a fixed step's time
/// is `step * dt`, which can land a rounding below a release time that is a whole number of
/// steps.
pub const RELEASE_TOLERANCE: f64 = 1e-12;

/// What the board did in the last step: the per-step output row.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct BoardRecord<D: BodyDim> {
    /// Time at the start of the step the forces were taken at.
    pub time: f64,
    pub position: D::V,
    pub velocity: D::V,
    pub theta_hat: f64,
    pub pitch_rate: f64,
    /// theta of the ODE controller (2.7), if it runs.
    pub ode_theta: Option<f64>,
    /// T of (2.13).
    pub ratio: f64,
    /// |F_c1|, |F_c2| (2.11)-(2.12).
    pub foot_1: f64,
    pub foot_2: f64,
    /// sum_i f_i of (3.22): the fluid's force on the board.
    pub fluid_force: D::V,
    /// The fluid's torque about X (first sum of (3.24)).
    pub fluid_torque: AngVector<D>,
    /// Omelyan iterations (3.18) of the step.
    pub iterations: u32,
    pub released: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Board<D: BodyDim> {
    pub body: RigidBody<D>,
    /// Body-frame offset of each board point; a rigid point's `tag` indexes it.
    pub r_hat: Vec<D::V>,
    pub feet: FootForceParams,
    pub source: TSource,
    pub foot_direction: FootDirection,
    pub release_time: f64,
    pub hold: BoardHold,
    /// Omelyan's iteration (3.18): until the max-norm change of omega_hat is below this
    /// (rad/s), at most `max_iterations` times (the scene's `[board]`; a step takes them as
    /// its `StepParams`, built once).
    pub tolerance: f64,
    pub max_iterations: u32,
    pub record: BoardRecord<D>,
    /// Whether the ODE controller's theta(0) has been set at the release.
    controller_armed: bool,
    /// A T that replaces the source's while set (an env's warm-up: equal feet); the controller
    /// neither acts nor advances then. Transient: never in a snapshot.
    #[serde(skip)]
    held_ratio: Option<f64>,
}

fn vec3_from(v: &[f64]) -> DVec3 {
    match v.len() {
        2 => DVec3::new(0.0, v[0], v[1]),
        _ => DVec3::new(v[0], v[1], v[2]),
    }
}

/// The foot forces' parameters, the T source and the foot direction of the scene's
/// `[control]`, as a new board starts with them.
fn control_of(config: &SceneConfig) -> Result<(FootForceParams, TSource, FootDirection)> {
    Ok(match &config.control {
        None => (
            FootForceParams::new(0.0, 0.0, 0.0, DVec3::ZERO, DVec3::ZERO)?,
            TSource::NoControl,
            FootDirection::Gravity,
        ),
        Some(c) => {
            let feet = FootForceParams::new(
                c.surfer_weight,
                c.sigma,
                c.theta_max,
                vec3_from(&c.contact_1),
                vec3_from(&c.contact_2),
            )?;
            let source = match c.mode {
                ControlMode::None => TSource::NoControl,
                ControlMode::External => TSource::external(c.external_t)?,
                ControlMode::Ode | ControlMode::OdeResidual => {
                    let gains = OdeGains::from_poles([c.poles[0], c.poles[1], c.poles[2]], c.mu)?;
                    // theta(0) is set to theta_hat at the release (see `step`).
                    let controller = OdeController::new(gains, c.target_z, c.theta_tilde, 0.0)?
                        .with_target_v(c.target_v)?;
                    if c.mode == ControlMode::Ode {
                        TSource::Ode(controller)
                    } else {
                        TSource::OdeResidual {
                            controller,
                            residual: 0.0,
                        }
                    }
                }
            };
            (feet, source, c.foot_direction)
        }
    })
}

impl<D: BodyDim> Board<D> {
    /// Builds the board of a scene and appends its points to `particles` (none if the scene
    /// has no board).
    pub fn from_scene(config: &SceneConfig, particles: &mut Particles<D>) -> Result<Option<Self>> {
        let Some(b) = &config.board else {
            return Ok(None);
        };
        let dx = config.fluid.spacing;
        let min: Vec<f64> = b
            .centre
            .iter()
            .zip(&b.size)
            .map(|(c, s)| c - 0.5 * s)
            .collect();
        let max: Vec<f64> = b
            .centre
            .iter()
            .zip(&b.size)
            .map(|(c, s)| c + 0.5 * s)
            .collect();
        let points: Vec<D::V> = lattice_points(&min, &max, dx)
            .iter()
            .map(|p| D::V::from_slice(p))
            .collect();
        let (body, r_hat) = RigidBody::from_lattice(&points, dx, b.density)?;
        let rho0 = config.fluid.rho0;
        let mass = config.particle_mass();
        for (k, &p) in points.iter().enumerate() {
            particles.push(Kind::Rigid, p, D::V::ZERO, rho0, mass, k as u32);
        }
        let (feet, source, foot_direction) = control_of(config)?;
        Ok(Some(Self {
            record: BoardRecord {
                time: 0.0,
                position: body.position(),
                velocity: D::V::ZERO,
                theta_hat: body.inclination_angle(),
                pitch_rate: 0.0,
                ode_theta: None,
                ratio: 0.5,
                foot_1: 0.0,
                foot_2: 0.0,
                fluid_force: D::V::ZERO,
                fluid_torque: Default::default(),
                iterations: 0,
                released: false,
            },
            body,
            r_hat,
            feet,
            source,
            foot_direction,
            release_time: b.release_time,
            hold: b.hold,
            tolerance: b.tolerance,
            max_iterations: b.max_iterations,
            controller_armed: false,
            held_ratio: None,
        }))
    }

    /// Takes the body and its last record from `saved`, keeping this board's control (a
    /// snapshot restored under another `[control]`). The new controller is armed at the next
    /// released step.
    pub fn adopt_body_state(&mut self, saved: &Board<D>) {
        self.body.clone_from(&saved.body);
        self.r_hat.clone_from(&saved.r_hat);
        self.record.clone_from(&saved.record);
        self.controller_armed = false;
    }

    /// The control of `config` as a new board of that scene starts with it: its T source in
    /// its initial state, no held T, the controller not armed.
    pub fn reset_control(&mut self, config: &SceneConfig) -> Result<()> {
        (self.feet, self.source, self.foot_direction) = control_of(config)?;
        self.held_ratio = None;
        self.controller_armed = false;
        Ok(())
    }

    /// The height of the centre of mass (the y coordinate).
    pub fn body_position_y(&self) -> f64 {
        self.body.position().comp(D::UP)
    }

    /// The coordinate along the flow (z), the paper's Z.
    pub fn z(&self) -> f64 {
        self.body.position().comp(D::FLOW)
    }

    /// V, the velocity along the flow.
    pub fn v(&self) -> f64 {
        self.body.velocity().comp(D::FLOW)
    }

    /// Whether the board is free at `time`: at or after its release, less `RELEASE_TOLERANCE`.
    pub fn is_released(&self, time: f64) -> bool {
        time >= self.release_time - RELEASE_TOLERANCE
    }

    /// Holds T at `t` instead of the source's until called with None (the start perturbation of
    /// an env's warm-up, the same for every control mode). Clearing it re-arms the controller:
    /// its theta(0) is theta^ at the first step after, as at the release.
    pub fn hold_ratio(&mut self, t: Option<f64>) {
        self.held_ratio = t;
        if t.is_none() {
            self.controller_armed = false;
        }
    }

    /// Sets the external T for the next step.
    pub fn set_external_ratio(&mut self, t: f64) -> Result<()> {
        self.source.set_external(t)?;
        Ok(())
    }

    /// One step of the board at time `time`: fluid forces from `acc` of the rigid points
    /// (3.22), control, body step (3.23)-(3.24), then new point positions and velocities
    /// (3.25)-(3.26). `gravity` is b(t); `params` the body step's tau and iteration (3.18),
    /// built once from [`Self::tolerance`] and [`Self::max_iterations`] (the simulation's
    /// `StepSettings::body`).
    pub fn step(
        &mut self,
        particles: &mut Particles<D>,
        acc: &[D::V],
        gravity: D::V,
        time: f64,
        params: &StepParams,
    ) -> Result<()> {
        let dt = params.dt();
        // (3.22): f_i = m_i c_V (-sum_j m_j p_j / rho_j^2 grad psi_ij), c_V = h^n / V(E_i) = 1
        // since V(E_i) = m_i / rho0 = h^n. Summed in point order: the same on any thread count.
        let mut force = D::V::ZERO;
        let mut torque = AngVector::<D>::default();
        for i in 0..particles.len() {
            if particles.kind[i] == Kind::Rigid {
                let f = acc[i] * particles.mass[i];
                force += f;
                let r_hat = self.r_hat[particles.tag[i] as usize];
                torque = torque + self.body.torque_of(r_hat, f);
            }
        }
        let released = self.is_released(time);
        self.record.time = time;
        self.record.fluid_force = force;
        self.record.fluid_torque = torque;
        self.record.released = released;
        if !released {
            if self.hold == BoardHold::Heave {
                self.heave(particles, force, gravity, time, params)?;
            }
            self.record.position = self.body.position();
            self.record.velocity = self.body.velocity();
            self.record.theta_hat = self.body.inclination_angle();
            return Ok(());
        }
        let theta_hat = self.body.inclination_angle();
        let ratio = match self.held_ratio {
            Some(t) => t,
            None => {
                if !self.controller_armed {
                    if let Some(c) = self.source.ode_controller_mut() {
                        c.theta = theta_hat;
                    }
                    self.controller_armed = true;
                }
                self.source
                    .ratio(&self.feet, self.z(), self.v(), theta_hat, dt)?
            }
        };
        let direction = match self.foot_direction {
            FootDirection::Gravity => gravity,
            FootDirection::Normal => -self.body.offset(Self::up_axis_body()),
        };
        let FootLoads {
            f1,
            f2,
            torque: foot_torque,
        } = self.foot_loads(ratio, direction)?;
        let total = force + gravity * self.body.mass() + f1 + f2; // (3.23), gravity at X
        let info = self.body.step(total, torque + foot_torque, params)?; // (3.24)
        self.place_points(particles);
        self.record.position = self.body.position();
        self.record.velocity = self.body.velocity();
        self.record.theta_hat = self.body.inclination_angle();
        self.record.pitch_rate = self.body.pitch_rate();
        self.record.ode_theta = self.source.ode_controller().map(|c| c.theta);
        self.record.ratio = ratio;
        let (m1, m2) = self.feet.magnitudes(ratio);
        self.record.foot_1 = m1;
        self.record.foot_2 = m2;
        self.record.iterations = info.iterations;
        self.check_converged(&info, time)
    }

    /// The surfer's foot forces (2.11)-(2.12) along `direction` and their torque; none without
    /// a surfer or a direction.
    fn foot_loads(&self, ratio: f64, direction: D::V) -> Result<FootLoads<D>> {
        if self.feet.weight > 0.0 && direction.length_squared() > 0.0 {
            Ok(self
                .feet
                .loads::<D>(ratio, direction, self.body.rotation())?)
        } else {
            Ok(FootLoads::default())
        }
    }

    /// A step whose Omelyan iteration (3.18) did not converge stops the run.
    fn check_converged(&self, info: &StepInfo, time: f64) -> Result<()> {
        if info.converged {
            return Ok(());
        }
        Err(SimError::BlowUp {
            step: 0,
            time,
            cause: format!(
                "Omelyan's iteration (3.18) did not converge in {} iterations (last change {:e})",
                self.max_iterations, info.last_change
            ),
        })
    }

    /// The relaxation's board (`hold = "heave"`): the fluid's force, the board's weight and
    /// the surfer on equal feet, projected on the up axis y; no torque, so z and the attitude
    /// stay as they were.
    fn heave(
        &mut self,
        particles: &mut Particles<D>,
        fluid_force: D::V,
        gravity: D::V,
        time: f64,
        params: &StepParams,
    ) -> Result<()> {
        let FootLoads { f1, f2, .. } = self.foot_loads(0.5, gravity)?;
        let total = fluid_force + gravity * self.body.mass() + f1 + f2;
        let mut vertical = D::V::ZERO;
        vertical.set_comp(D::UP, total.comp(D::UP));
        let info = self.body.step(vertical, Default::default(), params)?;
        self.check_converged(&info, time)?;
        self.place_points(particles);
        Ok(())
    }

    /// A start perturbation: the board moved by `offset` (m) along the flow axis and tilted
    /// by `pitch` (rad) added to its observed angle theta_hat, about its centre of mass, then
    /// `velocity` (m/s) added to its dZ/dt and `pitch_rate` (rad/s) to its angular velocity
    /// about x; the points take the new pose (3.25) and velocities (3.26). A zero pose leaves
    /// the body's state untouched, bit for bit.
    pub fn perturb(
        &mut self,
        particles: &mut Particles<D>,
        offset: f64,
        pitch: f64,
        velocity: f64,
        pitch_rate: f64,
    ) -> Result<()> {
        let along_flow = |x: f64| {
            let mut v = D::V::ZERO;
            v.set_comp(D::FLOW, x);
            v
        };
        if offset != 0.0 || pitch != 0.0 {
            // theta_hat = atan2(d_y, d_z) falls as the body turns about +x (y-z plane).
            self.body.displace(along_flow(offset), -pitch)?;
        }
        self.body.kick(along_flow(velocity), pitch_rate)?;
        self.place_points(particles);
        Ok(())
    }

    /// Rigid points at the body's pose: positions (3.25) and velocities (3.26).
    fn place_points(&self, particles: &mut Particles<D>) {
        for i in 0..particles.len() {
            if particles.kind[i] == Kind::Rigid {
                let r_hat = self.r_hat[particles.tag[i] as usize];
                particles.pos[i] = self.body.point_position(r_hat); // (3.25)
                let u = self.body.point_velocity(r_hat); // (3.26)
                particles.vel[i] = u;
                particles.vel_half[i] = u;
            }
        }
    }

    /// The body-frame "up" axis (thickness direction): y.
    fn up_axis_body() -> D::V {
        let mut v = D::V::ZERO;
        v.set_comp(D::UP, 1.0);
        v
    }

    pub const CSV_HEADER_2D: &'static str = "t,y,z,u_y,u_z,theta_hat,omega_x,ode_theta,T,F_c1,F_c2,fluid_f_y,fluid_f_z,fluid_torque_x,iterations";
    pub const CSV_HEADER_3D: &'static str = "t,x,y,z,u_x,u_y,u_z,theta_hat,omega_x,ode_theta,T,F_c1,F_c2,fluid_f_x,fluid_f_y,fluid_f_z,fluid_torque_x,fluid_torque_y,fluid_torque_z,iterations";

    pub fn csv_header() -> &'static str {
        if D::N == 2 {
            Self::CSV_HEADER_2D
        } else {
            Self::CSV_HEADER_3D
        }
    }

    /// [`Self::csv_header`], for a caller that has a board but not its dimension's type.
    pub fn header(&self) -> &'static str {
        Self::csv_header()
    }

    /// The record as a CSV row, `t` given in the caller's clock (e.g. time since release).
    /// Position, velocity, theta_hat and omega are at the end of the step; T, the foot forces,
    /// the fluid force and torque are those the step was taken with (its start).
    pub fn csv_row(&self, t: f64) -> String {
        let r = &self.record;
        let mut cols: Vec<String> = vec![format!("{t:.6}")];
        cols.extend(r.position.to_vec().iter().map(|x| format!("{x:.9e}")));
        cols.extend(r.velocity.to_vec().iter().map(|x| format!("{x:.9e}")));
        cols.push(format!("{:.9e}", r.theta_hat));
        cols.push(format!("{:.9e}", r.pitch_rate));
        cols.push(r.ode_theta.map(|x| format!("{x:.9e}")).unwrap_or_default());
        cols.push(format!("{:.9e}", r.ratio));
        cols.push(format!("{:.9e}", r.foot_1));
        cols.push(format!("{:.9e}", r.foot_2));
        cols.extend(r.fluid_force.to_vec().iter().map(|x| format!("{x:.9e}")));
        cols.extend(r.fluid_torque.to_vec().iter().map(|x| format!("{x:.9e}")));
        cols.push(r.iterations.to_string());
        cols.join(",")
    }
}
