//! What the agent sees: five board quantities a surfer senses, each divided by a scale read
//! from the scene, and the board's exact float64 state beside it.

use crate::dim::{flow_axis, up_axis, Vector};
use crate::rigid::BodyDim;
use crate::scene::SceneConfig;
use crate::sim::Simulation;

/// Number of observation entries.
pub const OBS_DIM: usize = 5;

/// The observation entries, in order, with what each is and what it is divided by.
pub const OBS_LAYOUT: [(&str, &str); OBS_DIM] = [
    (
        "z_error",
        "(Z - Z~) / (half the domain length along the flow)",
    ),
    ("velocity", "dZ/dt / (the inflow speed)"),
    (
        "theta_hat",
        "theta^ / (pi/2): the observed angle, negative when the nose is up",
    ),
    ("pitch_rate", "dtheta/dt / pi"),
    (
        "height",
        "(Y - Y at the episode's start) / (board thickness)",
    ),
];

/// The keys of the board's exact state ([`board_state`]), in order.
pub const BOARD_KEYS: [&str; 6] = ["t", "Z", "V", "theta_hat", "omega", "Y"];

/// An observation before scaling: Z - Z~, V, theta^, omega, Y - Y_rest.
pub type RawObs = [f64; OBS_DIM];

/// The divisors of the observation entries for a scene.
pub fn obs_scale(config: &SceneConfig) -> RawObs {
    let n = config.dimension;
    let (zmin, zmax) = (
        config.domain.min[flow_axis(n)],
        config.domain.max[flow_axis(n)],
    );
    let speed = config
        .inflows
        .first()
        .map(|i| i.velocity.iter().map(|v| v * v).sum::<f64>().sqrt())
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0);
    let thickness = config.board.as_ref().map_or(1.0, |b| b.size[up_axis(n)]);
    [
        0.5 * (zmax - zmin),
        speed,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::PI,
        thickness,
    ]
}

/// The scaled observation.
pub fn scaled(raw: &RawObs, scale: &RawObs) -> RawObs {
    let mut o = [0.0; OBS_DIM];
    for i in 0..OBS_DIM {
        o[i] = raw[i] / scale[i];
    }
    o
}

/// The raw observation of a board scene's simulation.
pub fn observe<D: BodyDim>(sim: &Simulation<D>, target_z: f64, y_rest: f64) -> RawObs {
    let b = sim.board.as_ref().expect("board scenes only");
    [
        b.z() - target_z,
        b.v(),
        b.body.inclination_angle(),
        b.body.pitch_rate(),
        b.body_position_y() - y_rest,
    ]
}

/// (t, Z, V, theta^, omega, Y): the board's float64 state now (what the ODE reads next).
pub fn board_state<D: BodyDim>(sim: &Simulation<D>) -> Option<[f64; 6]> {
    let b = sim.board.as_ref()?;
    let (x, u) = (b.body.position(), b.body.velocity());
    Some([
        sim.time,
        x.comp(D::FLOW),
        u.comp(D::FLOW),
        b.body.inclination_angle(),
        b.body.pitch_rate(),
        x.comp(D::UP),
    ])
}

/// The board's outline corners in the side view (y, z), 4 points, for rendering.
pub fn board_outline<D: BodyDim>(sim: &Simulation<D>) -> Option<[[f64; 2]; 4]> {
    let b = sim.board.as_ref()?;
    let size = &sim.config.board.as_ref()?.size;
    let (t, l) = (size[D::UP], size[D::FLOW]);
    let th = b.body.inclination_angle();
    let c = b.body.position();
    let (cy, cz) = (c.comp(D::UP), c.comp(D::FLOW));
    // Long axis direction (dy, dz) = (sin th, cos th) oriented to +z.
    let (dy, dz) = (th.sin(), th.cos());
    let (ny, nz) = (dz, -dy);
    let mut out = [[0.0; 2]; 4];
    for (k, (a, bb)) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
        .into_iter()
        .enumerate()
    {
        out[k] = [cy + a * l * dy + bb * t * ny, cz + a * l * dz + bb * t * nz];
    }
    Some(out)
}

/// Every point in the side view: (y, z, speed) as float32 and its kind code, for rendering.
pub fn side_view<D: BodyDim>(sim: &Simulation<D>) -> (Vec<[f32; 3]>, Vec<u8>) {
    let p = &sim.particles;
    let xyz = (0..p.len())
        .map(|i| {
            let r = p.pos[i];
            [
                r.comp(D::UP) as f32,
                r.comp(D::FLOW) as f32,
                p.vel[i].length() as f32,
            ]
        })
        .collect();
    let kinds = p.kind.iter().map(|k| *k as u8).collect();
    (xyz, kinds)
}
