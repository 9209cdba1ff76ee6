//! The scene schema. Unknown keys are rejected; [`SceneConfig::validate`] checks every value and
//! names the offending key and its limit.

use crate::error::{Result, SimError};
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
    #[serde(default)]
    pub fluid_blocks: Vec<FluidBlockConfig>,
    #[serde(default)]
    pub walls: Vec<BoxConfig>,
    #[serde(default)]
    pub inflows: Vec<InflowConfig>,
    #[serde(default)]
    pub numerics: NumericsConfig,
    #[serde(default)]
    pub output: OutputConfig,
    /// The surfboard (paper Section 4); absent: no board.
    #[serde(default)]
    pub board: Option<BoardConfig>,
    /// The surfer's control of the board; absent: no control (equal feet).
    #[serde(default)]
    pub control: Option<ControlConfig>,
}

/// The rigid board: a box of points at the lattice spacing.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoardConfig {
    /// Box size: (x width, y thickness, z length) in 3D, (y thickness, z length) in 2D.
    pub size: Vec<f64>,
    /// Initial centre of mass.
    pub centre: Vec<f64>,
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

/// How wall and board points get their density.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryDensity {
    /// The paper: rho0, so zero pressure.
    #[default]
    Reference,
    /// Integrated by (3.9), at least rho0.
    Dynamic,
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
    pub contact_1: Vec<f64>,
    pub contact_2: Vec<f64>,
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
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    #[default]
    Xy,
    Yz,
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
    #[serde(default)]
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
    pub gravity: Vec<f64>,
    /// Gravity rises smoothly from 0 to its full value over this time (0: on from the start).
    #[serde(default)]
    pub gravity_ramp: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainConfig {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Axes with periodic boundaries.
    #[serde(default)]
    pub periodic: Vec<bool>,
    /// Faces with the paper's free boundary ("x_min", "y_max", ...): a fluid point crossing one
    /// becomes a ghost. Crossing any other non-periodic face by more than h is a leak: an error.
    #[serde(default)]
    pub open_faces: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidBlockConfig {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Initial velocity u_i(0); zero if absent.
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
}

/// A box filled with fixed wall points.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxConfig {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// The velocity the points carry in (3.9) while their positions stay fixed: the paper's
    /// "non-zero Dirichlet boundary by non-moving boundary points" (its sea bed moves with the
    /// water in the wave frame). Zero if absent: a wall at rest.
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InflowConfig {
    /// The domain face the flow enters through, e.g. "z_min".
    pub face: String,
    /// The inflow window on that face: min and max on the face axis must both equal the face's
    /// coordinate; the other axes give the window's extent.
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Velocity of the ghost buffer and of the fluid it feeds; must point into the domain.
    pub velocity: Vec<f64>,
    /// Ghost layers behind the face; default ceil(2h / spacing), the kernel support.
    #[serde(default)]
    pub layers: Option<usize>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NumericsConfig {
    /// A fluid point with |rho / rho0 - 1| above this stops the run as a blow-up.
    #[serde(default = "default_max_density_error")]
    pub max_density_error: f64,
    /// Density of wall and board points: "reference" (the paper: held at rho0, zero pressure)
    /// or "dynamic" (integrated by (3.9) from their fluid neighbours, kept >= rho0, so that they
    /// push back: the dynamic boundary condition of Crespo et al. 2007, DualSPHysics' default).
    #[serde(default)]
    pub boundary_density: BoundaryDensity,
    /// A free-boundary ghost is removed once farther than this outside the domain, in units of
    /// h. The paper: 1 (farther than h). 0 removes a leaving point at once.
    #[serde(default = "default_ghost_removal")]
    pub ghost_removal_distance: f64,
    /// Points with fewer neighbours (spray, isolated droplets) are exempt from the density
    /// bound; they are still checked for non-finite values and for outrunning the kernel.
    #[serde(default = "default_min_neighbours")]
    pub density_check_min_neighbours: usize,
    /// Reorder the point arrays by grid cell every step for memory locality.
    #[serde(default = "default_true")]
    pub reorder: bool,
    /// Which velocity the continuity equation (3.9) sees within a step: "staggered" (u(t+tau/2),
    /// stable) or "explicit" (u(t) of (3.15), unstable without dissipation).
    #[serde(default)]
    pub density_update: crate::leapfrog::DensityUpdate,
    /// Monaghan's artificial viscosity alpha. Not in the paper (inviscid): 0 = off, the paper's
    /// scheme. A scene that sets it departs from the paper and says why.
    #[serde(default)]
    pub artificial_viscosity: f64,
}

fn default_max_density_error() -> f64 {
    0.25
}
fn default_ghost_removal() -> f64 {
    1.0
}
fn default_min_neighbours() -> usize {
    4
}
fn default_true() -> bool {
    true
}

impl Default for NumericsConfig {
    fn default() -> Self {
        Self {
            max_density_error: default_max_density_error(),
            density_check_min_neighbours: default_min_neighbours(),
            ghost_removal_distance: default_ghost_removal(),
            boundary_density: BoundaryDensity::Reference,
            reorder: true,
            density_update: Default::default(),
            artificial_viscosity: 0.0,
        }
    }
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

/// One face of the domain box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Face {
    pub axis: usize,
    /// false: the min face, true: the max face.
    pub upper: bool,
}

/// Names of the axes of a scene: "x", "y" (and "z"); a 2D scene in the "yz" plane has "y", "z".
pub fn axis_names(dimension: usize, plane: Plane) -> &'static [&'static str] {
    match (dimension, plane) {
        (2, Plane::Yz) => &["y", "z"],
        (2, _) => &["x", "y"],
        _ => &["x", "y", "z"],
    }
}

impl Face {
    pub fn parse(name: &str, dimension: usize, plane: Plane) -> Option<Face> {
        let (axis, side) = name.split_once('_')?;
        let axis = axis_names(dimension, plane)
            .iter()
            .position(|a| *a == axis)?;
        let upper = match side {
            "min" => false,
            "max" => true,
            _ => return None,
        };
        Some(Face { axis, upper })
    }

    /// +1 if the inward normal points along +axis.
    pub fn inward_sign(self) -> f64 {
        if self.upper {
            -1.0
        } else {
            1.0
        }
    }
}

fn check_vec(key: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(SimError::scene(
            key,
            format!(
                "expected {n} components (the scene's dimension), got {}",
                v.len()
            ),
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(SimError::scene(
            key,
            format!("components must be finite, got {x}"),
        ));
    }
    Ok(())
}

fn check_positive(key: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(SimError::scene(
            key,
            format!("must be a finite number > 0, got {v}"),
        ));
    }
    Ok(())
}

fn check_box(key: &str, min: &[f64], max: &[f64], n: usize) -> Result<()> {
    check_vec(&format!("{key}.min"), min, n)?;
    check_vec(&format!("{key}.max"), max, n)?;
    for a in 0..n {
        if min[a] > max[a] {
            return Err(SimError::scene(
                format!("{key}.max"),
                format!("axis {a}: max {} must be >= min {}", max[a], min[a]),
            ));
        }
    }
    Ok(())
}

impl SceneConfig {
    pub fn is_periodic(&self, axis: usize) -> bool {
        self.domain.periodic.get(axis).copied().unwrap_or(false)
    }

    pub fn particle_mass(&self) -> f64 {
        self.fluid
            .mass
            .unwrap_or_else(|| self.fluid.rho0 * self.fluid.spacing.powi(self.dimension as i32))
    }

    pub fn inflow_layers(&self, inflow: &InflowConfig) -> usize {
        inflow
            .layers
            .unwrap_or_else(|| ((2.0 * self.fluid.h / self.fluid.spacing) - 1e-9).ceil() as usize)
    }

    /// The largest speed the scene starts with or feeds in.
    pub fn max_initial_speed(&self) -> f64 {
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let blocks = self
            .fluid_blocks
            .iter()
            .filter_map(|b| b.velocity.as_deref())
            .map(norm);
        let inflows = self.inflows.iter().map(|i| norm(&i.velocity));
        blocks.chain(inflows).fold(0.0, f64::max)
    }

    /// The time-step limit 0.25 h / (c + |u|max).
    pub fn cfl_dt(&self) -> f64 {
        0.25 * self.fluid.h / (self.fluid.speed_of_sound + self.max_initial_speed())
    }

    pub fn open_faces(&self) -> Vec<Face> {
        self.domain
            .open_faces
            .iter()
            .filter_map(|f| Face::parse(f, self.dimension, self.plane))
            .collect()
    }

    /// Checks every value; the error names the key and the limit.
    pub fn validate(&self) -> Result<()> {
        let n = self.dimension;
        if n != 2 && n != 3 {
            return Err(SimError::scene(
                "dimension",
                format!("must be 2 or 3, got {n}"),
            ));
        }
        if self.name.trim().is_empty() {
            return Err(SimError::scene("name", "must not be empty"));
        }
        if n == 3 && self.plane != Plane::Xy {
            return Err(SimError::scene("plane", "only 2D scenes choose a plane"));
        }
        let f = &self.fluid;
        check_positive("fluid.rho0", f.rho0)?;
        check_positive("fluid.speed_of_sound", f.speed_of_sound)?;
        check_positive("fluid.h", f.h)?;
        check_positive("fluid.spacing", f.spacing)?;
        if !(f.gamma.is_finite() && f.gamma >= 1.0) {
            return Err(SimError::scene(
                "fluid.gamma",
                format!("must be >= 1, got {}", f.gamma),
            ));
        }
        if let Some(m) = f.mass {
            check_positive("fluid.mass", m)?;
        }
        if f.h < 0.5 * f.spacing || f.h > 4.0 * f.spacing {
            return Err(SimError::scene(
                "fluid.h",
                format!(
                    "must lie in [0.5, 4] x spacing ({}); got h = {}",
                    f.spacing, f.h
                ),
            ));
        }

        let t = &self.time;
        check_positive("time.dt", t.dt)?;
        if !(t.end.is_finite() && t.end >= 0.0) {
            return Err(SimError::scene(
                "time.end",
                format!("must be finite and >= 0, got {}", t.end),
            ));
        }
        check_vec("time.gravity", &t.gravity, n)?;
        if !(t.gravity_ramp.is_finite() && t.gravity_ramp >= 0.0) {
            return Err(SimError::scene(
                "time.gravity_ramp",
                format!("must be >= 0, got {}", t.gravity_ramp),
            ));
        }

        let d = &self.domain;
        check_box("domain", &d.min, &d.max, n)?;
        for a in 0..n {
            if d.max[a] <= d.min[a] {
                return Err(SimError::scene(
                    "domain.max",
                    format!("axis {a}: max must be > min"),
                ));
            }
        }
        if !d.periodic.is_empty() && d.periodic.len() != n {
            return Err(SimError::scene(
                "domain.periodic",
                format!(
                    "expected {n} flags (one per axis), got {}",
                    d.periodic.len()
                ),
            ));
        }
        for a in 0..n {
            if self.is_periodic(a) {
                let len = d.max[a] - d.min[a];
                if len < 6.0 * f.h {
                    return Err(SimError::scene(
                        "domain.periodic",
                        format!(
                            "periodic axis {a} is {len} long; it must be at least 6h = {}",
                            6.0 * f.h
                        ),
                    ));
                }
                let cells = len / f.spacing;
                if (cells - cells.round()).abs() > 1e-6 {
                    return Err(SimError::scene(
                        "domain.periodic",
                        format!("periodic axis {a} length {len} must be a whole number of spacings ({})", f.spacing),
                    ));
                }
            }
        }
        for (k, name) in d.open_faces.iter().enumerate() {
            let key = format!("domain.open_faces[{k}]");
            let face = Face::parse(name, n, self.plane).ok_or_else(|| {
                let faces: Vec<String> = axis_names(n, self.plane)
                    .iter()
                    .flat_map(|a| [format!("{a}_min"), format!("{a}_max")])
                    .collect();
                SimError::scene(
                    &key,
                    format!("unknown face `{name}`; faces are {}", faces.join(", ")),
                )
            })?;
            if self.is_periodic(face.axis) {
                return Err(SimError::scene(
                    key,
                    format!("face `{name}` is on a periodic axis"),
                ));
            }
        }

        if self.fluid_blocks.is_empty() {
            return Err(SimError::scene(
                "fluid_blocks",
                "the scene has no fluid: give at least one [[fluid_blocks]]",
            ));
        }
        let mut fluid_points = 0usize;
        for (k, b) in self.fluid_blocks.iter().enumerate() {
            let key = format!("fluid_blocks[{k}]");
            check_box(&key, &b.min, &b.max, n)?;
            if let Some(v) = &b.velocity {
                check_vec(&format!("{key}.velocity"), v, n)?;
            }
            for a in 0..n {
                let tol = 1e-9 * (d.max[a] - d.min[a]);
                if b.min[a] < d.min[a] - tol || b.max[a] > d.max[a] + tol {
                    return Err(SimError::scene(
                        format!("{key}.min"),
                        format!(
                            "fluid points must start inside the domain: axis {a} spans [{}, {}] but the domain is [{}, {}]",
                            b.min[a], b.max[a], d.min[a], d.max[a]
                        ),
                    ));
                }
            }
            fluid_points += super::lattice_points(&b.min, &b.max, f.spacing).len();
        }
        if fluid_points == 0 {
            return Err(SimError::scene(
                "fluid_blocks",
                format!(
                    "the fluid blocks hold no lattice point at spacing {}",
                    f.spacing
                ),
            ));
        }
        for (k, w) in self.walls.iter().enumerate() {
            check_box(&format!("walls[{k}]"), &w.min, &w.max, n)?;
            if let Some(v) = &w.velocity {
                check_vec(&format!("walls[{k}].velocity"), v, n)?;
            }
        }
        for (k, inflow) in self.inflows.iter().enumerate() {
            let key = format!("inflows[{k}]");
            let face = Face::parse(&inflow.face, n, self.plane).ok_or_else(|| {
                SimError::scene(
                    format!("{key}.face"),
                    format!("unknown face `{}`", inflow.face),
                )
            })?;
            if self.is_periodic(face.axis) {
                return Err(SimError::scene(
                    format!("{key}.face"),
                    "an inflow cannot sit on a periodic axis",
                ));
            }
            check_box(&key, &inflow.min, &inflow.max, n)?;
            check_vec(&format!("{key}.velocity"), &inflow.velocity, n)?;
            let plane = if face.upper {
                d.max[face.axis]
            } else {
                d.min[face.axis]
            };
            if (inflow.min[face.axis] - plane).abs() > 1e-9
                || (inflow.max[face.axis] - plane).abs() > 1e-9
            {
                return Err(SimError::scene(
                    format!("{key}.min"),
                    format!(
                        "min and max on the face axis must both equal the face coordinate {plane}"
                    ),
                ));
            }
            if inflow.velocity[face.axis] * face.inward_sign() <= 0.0 {
                return Err(SimError::scene(
                    format!("{key}.velocity"),
                    "must point into the domain",
                ));
            }
            if let Some(l) = inflow.layers {
                let needed = ((2.0 * f.h / f.spacing) - 1e-9).ceil() as usize;
                if l < needed {
                    return Err(SimError::scene(
                        format!("{key}.layers"),
                        format!("must cover the kernel support 2h: at least {needed}, got {l}"),
                    ));
                }
            }
        }

        let nm = &self.numerics;
        check_positive("numerics.max_density_error", nm.max_density_error)?;
        if !(nm.artificial_viscosity.is_finite() && (0.0..=1.0).contains(&nm.artificial_viscosity))
        {
            return Err(SimError::scene(
                "numerics.artificial_viscosity",
                format!(
                    "must lie in [0, 1] (0: off, the paper's inviscid scheme), got {}",
                    nm.artificial_viscosity
                ),
            ));
        }
        if !(nm.ghost_removal_distance.is_finite() && nm.ghost_removal_distance >= 0.0) {
            return Err(SimError::scene(
                "numerics.ghost_removal_distance",
                format!(
                    "must be finite and >= 0 (in units of h), got {}",
                    nm.ghost_removal_distance
                ),
            ));
        }
        check_positive("output.every", self.output.every)?;

        if let Some(b) = &self.board {
            if n == 2 && self.plane != Plane::Yz {
                return Err(SimError::scene("plane", "a 2D scene with a board must lie in the \"yz\" plane (the board rotates about x)"));
            }
            check_vec("board.size", &b.size, n)?;
            check_vec("board.centre", &b.centre, n)?;
            for (a, &s) in b.size.iter().enumerate() {
                if s < f.spacing {
                    return Err(SimError::scene(
                        "board.size",
                        format!(
                            "axis {a}: must be at least one spacing ({}), got {s}",
                            f.spacing
                        ),
                    ));
                }
            }
            check_positive("board.density", b.density)?;
            check_positive("board.tolerance", b.tolerance)?;
            if b.max_iterations == 0 {
                return Err(SimError::scene("board.max_iterations", "must be >= 1"));
            }
            if !(b.release_time.is_finite() && b.release_time >= 0.0) {
                return Err(SimError::scene(
                    "board.release_time",
                    format!("must be finite and >= 0, got {}", b.release_time),
                ));
            }
        }
        if let Some(c) = &self.control {
            if self.board.is_none() {
                return Err(SimError::scene(
                    "control",
                    "a [control] section needs a [board]",
                ));
            }
            if !(c.surfer_weight.is_finite() && c.surfer_weight >= 0.0) {
                return Err(SimError::scene(
                    "control.surfer_weight",
                    format!("must be finite and >= 0, got {}", c.surfer_weight),
                ));
            }
            if !(c.sigma.is_finite() && c.sigma >= 0.0) {
                return Err(SimError::scene(
                    "control.sigma",
                    format!("must be finite and >= 0, got {}", c.sigma),
                ));
            }
            for (key, v) in [
                ("control.theta_max", c.theta_max),
                ("control.target_z", c.target_z),
                ("control.target_v", c.target_v),
                ("control.theta_tilde", c.theta_tilde),
                ("control.external_t", c.external_t),
            ] {
                if !v.is_finite() {
                    return Err(SimError::scene(key, format!("must be finite, got {v}")));
                }
            }
            check_vec("control.contact_1", &c.contact_1, n)?;
            check_vec("control.contact_2", &c.contact_2, n)?;
            if c.poles.len() != 3 {
                return Err(SimError::scene(
                    "control.poles",
                    format!("expected 3 poles, got {}", c.poles.len()),
                ));
            }
            if let Some(p) = c.poles.iter().find(|p| !(p.is_finite() && **p < 0.0)) {
                return Err(SimError::scene(
                    "control.poles",
                    format!("every pole must be finite and < 0 for a stable controller, got {p}"),
                ));
            }
            if !(c.mu.is_finite() && c.mu != 0.0) {
                return Err(SimError::scene(
                    "control.mu",
                    format!("must be finite and non-zero, got {}", c.mu),
                ));
            }
        }

        let limit = self.cfl_dt();
        if t.dt > limit && !t.allow_dt_above_cfl {
            return Err(SimError::scene(
                "time.dt",
                format!(
                    "dt = {} exceeds the CFL limit 0.25 h / (c + |u|max) = {limit:.3e}; lower it or set time.allow_dt_above_cfl = true",
                    t.dt
                ),
            ));
        }
        Ok(())
    }
}
