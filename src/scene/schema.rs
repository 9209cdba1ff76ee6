//! The scene schema: every key a scene file may hold, with its default. Unknown keys are
//! rejected, an absent `Option` is `None`; faces and vectors are typed when the scene is read
//! ([`Face`], [`Components`]); [`SceneConfig::validate`] checks the values against each other
//! and their limits.

use super::{Components, Face, NumericsConfig, Plane, Shape};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// 2 or 3.
    pub dimension: usize,
    /// How a 2D scene sits in 3D space for output and for the board: "xy" maps (a, b) to
    /// (a, b, 0); "yz" maps (a, b) to (0, a, b), the paper's y-z slice.
    #[serde(default)]
    pub plane: Plane,
    pub fluid: FluidConfig,
    pub time: TimeConfig,
    pub domain: DomainConfig,
    /// Blocks of fluid points at the start; at least one.
    #[serde(default)]
    pub fluid_blocks: Vec<FluidBlockConfig>,
    /// Boxes of fixed wall points.
    #[serde(default)]
    pub walls: Vec<BoxConfig>,
    /// Windows on domain faces that feed fluid in.
    #[serde(default)]
    pub inflows: Vec<InflowConfig>,
    #[serde(default)]
    pub numerics: NumericsConfig,
    #[serde(default)]
    pub output: OutputConfig,
    /// Pressure probes at named points, sampled every `output.every` and written as
    /// `probes.csv` by `surf-sim run` ([`crate::output::probes`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeConfig>,
    /// The surfboard (paper Section 4); absent: no board.
    pub board: Option<BoardConfig>,
    /// The surfer's control of the board; absent: no control (equal feet).
    pub control: Option<ControlConfig>,
}

/// A named point where the fluid pressure is interpolated, or a sensor's face: the segment from
/// `position` to `to`, read as the mean of the pressure at [`SENSOR_POINTS`] points evenly along
/// it (ends included), as a pressure transducer integrates over its face.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeConfig {
    /// Unique; the probe's column in `probes.csv`.
    pub name: String,
    /// Inside the domain (a point on a wall's face is inside).
    pub position: Components,
    /// The sensor face's other end, inside the domain; none: a point probe.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<Components>,
}

/// The points a sensor face ([`ProbeConfig::to`]) is read at.
pub const SENSOR_POINTS: usize = 5;

/// The rigid board: a box of points at the lattice spacing.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoardConfig {
    /// Box size: (x width, y thickness, z length) in 3D, (y thickness, z length) in 2D.
    pub size: Components,
    /// Initial centre of mass.
    pub centre: Components,
    /// rho_b, the board's density (not the density of its SPH points, which is rho0).
    pub density: f64,
    /// The board is held still (velocity zero, not integrated) until this time: the paper's
    /// relaxation. Control starts when it is released.
    #[serde(default)]
    pub release_time: f64,
    /// What the board does before `release_time` (the paper leaves it open).
    #[serde(default)]
    pub hold: BoardHold,
    /// Omelyan's iteration (3.18): stop when the change is below this (rad/s).
    #[serde(default = "default_rigid_tolerance")]
    pub tolerance: f64,
    /// Omelyan's iteration (3.18): at most this many iterations per step.
    #[serde(default = "default_rigid_iterations")]
    pub max_iterations: u32,
    /// Fluid points of the initial blocks whose lattice cell (side one spacing, centred on the
    /// point) overlaps the board's box by more than round-off are not created, so the board
    /// does not start inside the water's points. Of the built-in scenes only
    /// `floating_board_2d_small` (a board started at its draft) has such points.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub carve_fluid: bool,
}

/// The board during the relaxation, before its release.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoardHold {
    /// Held still at its initial position and attitude.
    #[default]
    Fixed,
    /// Free to move along the up axis (y) only, under the fluid's force, its weight and the
    /// surfer standing on equal feet; z and the attitude are held. The flow that builds under
    /// a fixed board pushes on it; at the release that push launches the board.
    Heave,
}

fn default_rigid_tolerance() -> f64 {
    1e-12
}
fn default_rigid_iterations() -> u32 {
    50
}

/// Where the foot ratio T of (2.13) comes from.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ControlMode {
    /// The paper's ODE controller (2.7) with (2.13).
    Ode,
    /// No control: equal feet, T = 0.5.
    #[default]
    None,
    /// T is set from outside before each step (the RL action).
    External,
    /// The ODE controller's T plus a residual set from outside before each step (a learned
    /// correction of the paper's law; not the paper's).
    OdeResidual,
}

/// Direction of the foot forces F_c1, F_c2.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FootDirection {
    /// Along gravity: the surfer's weight.
    #[default]
    Gravity,
    /// Along minus the board's normal (into the board's top face).
    Normal,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    #[serde(default)]
    pub mode: ControlMode,
    /// W of (2.11)-(2.12) in N; per unit width in 2D.
    pub surfer_weight: f64,
    /// sigma of (2.13).
    pub sigma: f64,
    /// theta_m of (2.13).
    pub theta_max: f64,
    /// r_c1, r_c2 relative to the centre of mass in the body frame ((y, z) in 2D).
    pub contact_1: Components,
    pub contact_2: Components,
    #[serde(default)]
    pub foot_direction: FootDirection,
    /// Closed-loop poles of (2.9); the paper's -3, -4, -5 give a = 60/mu, b = 47/mu, c = -12.
    #[serde(default = "default_poles")]
    pub poles: Vec<f64>,
    /// mu of (2.8)-(2.10).
    pub mu: f64,
    /// Z~ of (2.7).
    pub target_z: f64,
    /// V~ of (2.7).
    #[serde(default)]
    pub target_v: f64,
    /// theta~ of (2.7).
    pub theta_tilde: f64,
    /// The external T before any is set (mode = "external").
    #[serde(default = "default_external_t")]
    pub external_t: f64,
}

fn default_poles() -> Vec<f64> {
    vec![-3.0, -4.0, -5.0]
}
fn default_external_t() -> f64 {
    0.5
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidConfig {
    /// Reference density rho0 of (3.12).
    pub rho0: f64,
    /// c of (3.12).
    pub speed_of_sound: f64,
    /// gamma of (3.12); 7 for water.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Kernel parameter h of (3.3); the support is 2h.
    pub h: f64,
    /// Lattice spacing of the initial points. The paper uses spacing = h.
    pub spacing: f64,
    /// Point mass; default rho0 * spacing^n, so that V(E_i) = m / rho0 = spacing^n (3.6).
    pub mass: Option<f64>,
}

fn default_gamma() -> f64 {
    7.0
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Time step tau of (3.13)-(3.16).
    pub dt: f64,
    /// End time of a run.
    pub end: f64,
    /// The step must satisfy dt <= 0.25 h / (c + |u|max) unless this is true (the paper's own
    /// surf scene runs at 2.2 times that limit).
    #[serde(default)]
    pub allow_dt_above_cfl: bool,
    /// Body force per unit mass b of (3.11).
    pub gravity: Components,
    /// Gravity rises smoothly from 0 to its full value over this time (0: on from the start).
    #[serde(default)]
    pub gravity_ramp: f64,
    /// Not the paper's (its tau is fixed): a step adapted to the flow every step, with `dt` the
    /// first and the largest step (`[time.adaptive]`). Only for scenes without a board.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptiveStep>,
}

/// tau = min(dt, cfl h / (c + max|u|), force sqrt(h / max|du/dt|)) over the fluid points: the
/// CFL and force criteria of Monaghan (1989, 1992), as in DualSPHysics (Crespo et al. 2015).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveStep {
    #[serde(default = "default_criterion")]
    pub cfl: f64,
    #[serde(default = "default_criterion")]
    pub force: f64,
}

fn default_criterion() -> f64 {
    0.25
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainConfig {
    pub min: Components,
    pub max: Components,
    /// Axes with periodic boundaries.
    #[serde(default)]
    pub periodic: Vec<bool>,
    /// Faces with the paper's free boundary ("x_min", "y_max", ...): a fluid point crossing one
    /// becomes a ghost. Crossing any other non-periodic face by more than h is a leak: an error.
    #[serde(default)]
    pub open_faces: Vec<Face>,
}

/// A block of fluid: the lattice points of a box (min + (k + 1/2) spacing, as walls), or only
/// those of them inside the region its `shapes` make, with an initial velocity and density.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidBlockConfig {
    pub min: Components,
    pub max: Components,
    /// u0, zero if absent: the initial velocity u_i(0) (at `velocity_origin` when a gradient is
    /// given).
    pub velocity: Option<Components>,
    /// G, one row per velocity component (row i holds du_i/dx_j): u_i(0) = u0 + G (x - x_ref).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_gradient: Option<Vec<Components>>,
    /// x_ref of the gradient; default the coordinate origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_origin: Option<Components>,
    /// Start at hydrostatic pressure p = rho0 g (y_s - y) instead of rho0 everywhere: each point's
    /// density is (3.12) inverted for p, g = -time.gravity along y and y_s the top of the block's
    /// region (its highest added shape, at most `max`) taken as the free surface.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hydrostatic: bool,
    /// Keeps only the box's points inside these shapes, applied in order
    /// ([`crate::scene::region_contains`]);
    /// none: the whole box.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shapes: Vec<Shape>,
}

/// A box filled with lattice points: a wall.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxConfig {
    pub min: Components,
    pub max: Components,
    /// Zero if absent. Fluid: the initial velocity u_i(0). Wall: the velocity its points carry
    /// in (3.9) while their positions stay fixed, the paper's "non-zero Dirichlet boundary by
    /// non-moving boundary points" (its sea bed moves with the water in the wave frame).
    pub velocity: Option<Components>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InflowConfig {
    /// The domain face the flow enters through, e.g. "z_min".
    pub face: Face,
    /// The inflow window on that face: min and max on the face axis must both equal the face's
    /// coordinate; the other axes give the window's extent.
    pub min: Components,
    pub max: Components,
    /// Velocity of the ghost buffer and of the fluid it feeds; must point into the domain.
    pub velocity: Components,
    /// Ghost layers behind the face; default ceil(2h / spacing), the kernel support.
    pub layers: Option<usize>,
}

fn default_true() -> bool {
    true
}
fn is_true(b: &bool) -> bool {
    *b
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Simulated time between diagnostics rows (and frames, when frames are written).
    #[serde(default = "default_output_every")]
    pub every: f64,
}

fn default_output_every() -> f64 {
    0.01
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            every: default_output_every(),
        }
    }
}
