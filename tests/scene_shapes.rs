//! Fluid regions of shapes, the initial velocity field, the hydrostatic start, fluid carved
//! where the board stands, and a square board's defined frame.

mod common;

use common::scene;
use surf_env::{Kind, SceneConfig, SimError, Simulation, Vector, D2};

fn fluid_points(sim: &Simulation<D2>) -> Vec<(usize, [f64; 2])> {
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (i, [p.pos[i].comp(0), p.pos[i].comp(1)]))
        .collect()
}

#[test]
fn the_drop_is_the_circle_of_lattice_sites_with_the_linear_velocity_field() {
    let sim = Simulation::<D2>::new(scene("elliptical_drop_2d", &[])).unwrap();
    let points = fluid_points(&sim);
    let (r, dx) = (1.0, sim.config.fluid.spacing);
    // pi R^2 / dx^2 = 5026.5 cells; the lattice circle holds 5024.
    assert_eq!(points.len(), 5024);
    let mut outermost = 0.0f64;
    for &(i, [x, y]) in &points {
        outermost = outermost.max(x.hypot(y));
        let u = sim.particles.vel[i];
        assert_eq!([u.comp(0), u.comp(1)], [-100.0 * x, 100.0 * y]);
    }
    assert!(outermost <= r && outermost > r - dx, "{outermost}");
}

const BOX_MINUS_CIRCLE: &str = r#"
name = "box_minus_circle"
dimension = 2
[fluid]
rho0 = 1000.0
speed_of_sound = 20.0
h = 0.013
spacing = 0.01
[time]
dt = 1e-4
end = 0.01
gravity = [0.0, -9.81]
[domain]
min = [0.0, 0.0]
max = [0.4, 0.4]
[[fluid_blocks]]
min = [0.0, 0.0]
max = [0.4, 0.2]
shapes = [
  { kind = "box", min = [0.0, 0.0], max = [0.4, 0.2] },
  { kind = "circle", centre = [0.2, 0.1], radius = 0.05, op = "subtract" },
]
"#;

#[test]
fn a_difference_of_shapes_leaves_the_hole_empty() {
    let cfg = SceneConfig::from_toml(BOX_MINUS_CIRCLE).unwrap();
    assert_eq!(SceneConfig::from_toml(&cfg.to_toml()).unwrap(), cfg);
    let sim = Simulation::<D2>::new(cfg).unwrap();
    let points = fluid_points(&sim);
    let in_hole = |[x, y]: [f64; 2]| (x - 0.2).hypot(y - 0.1) <= 0.05;
    assert!(points.iter().all(|&(_, p)| !in_hole(p)));
    // The whole box has 40 x 20 sites; the hole's circle of radius 5 spacings holds 76 of them.
    let hole = (0..800)
        .filter(|k| {
            in_hole([
                (k % 40) as f64 * 0.01 + 0.005,
                (k / 40) as f64 * 0.01 + 0.005,
            ])
        })
        .count();
    assert_eq!(points.len(), 800 - hole);
    assert!(hole > 70, "{hole}");
}

/// The largest kinetic energy of the tank in its first 0.3 s (three sloshing periods of a
/// start at rho0), without gravity ramp.
fn peak_kinetic_energy(hydrostatic: bool, walls: &str) -> f64 {
    let mut cfg = scene(
        "hydrostatic_2d",
        &[
            "time.gravity_ramp=0",
            &format!("numerics.boundary_density=\"{walls}\""),
        ],
    );
    cfg.fluid_blocks[0].hydrostatic = hydrostatic;
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    let mut peak = 0.0f64;
    sim.run_until(0.3, |s| {
        peak = peak.max(s.diagnostics().kinetic_energy);
        Ok(())
    })
    .unwrap();
    peak
}

#[test]
fn a_hydrostatic_start_has_the_hydrostatic_pressure() {
    let mut cfg = scene("hydrostatic_2d", &["time.gravity_ramp=0"]);
    cfg.fluid_blocks[0].hydrostatic = true;
    let sim = Simulation::<D2>::new(cfg).unwrap();
    let (rho0, g, surface) = (1000.0, 9.81, 0.3);
    for (i, [_, y]) in fluid_points(&sim) {
        let expected = rho0 * g * (surface - y);
        let p = sim.pressure(i);
        assert!((p - expected).abs() < 1e-9 * expected, "{p} vs {expected}");
    }
}

#[test]
fn a_hydrostatic_start_stays_near_rest() {
    for (walls, bound) in [("reference", 0.5), ("dynamic", 0.1)] {
        let (warm, cold) = (
            peak_kinetic_energy(true, walls),
            peak_kinetic_energy(false, walls),
        );
        println!("{walls} walls: peak kinetic energy {warm:.4} J/m from the hydrostatic start, {cold:.4} J/m from rho0");
        // What is left moves near the wall points (at rho0, zero pressure, with "reference") and
        // the free surface.
        assert!(warm < bound * cold, "{walls}: {warm} vs {cold}");
    }
}

#[test]
fn fluid_is_carved_where_the_board_stands() {
    // The board sunk 5 cm into the 0.2 m deep water.
    let sunk = ["board.centre=[0.2, 0.0]"];
    let carved = Simulation::<D2>::new(scene("floating_board_2d", &sunk)).unwrap();
    let b = carved.config.board.clone().unwrap();
    let dx = carved.config.fluid.spacing;
    let overlaps = |[y, z]: [f64; 2]| {
        (y - b.centre[0]).abs() < 0.5 * (b.size[0] + dx) - 1e-9
            && (z - b.centre[1]).abs() < 0.5 * (b.size[1] + dx) - 1e-9
    };
    assert!(fluid_points(&carved).iter().all(|&(_, p)| !overlaps(p)));
    let kept = scene("floating_board_2d", &[sunk[0], "board.carve_fluid=false"]);
    let kept = Simulation::<D2>::new(kept).unwrap();
    let overlapping = fluid_points(&kept)
        .iter()
        .filter(|&&(_, p)| overlaps(p))
        .count();
    // 5 cm of the 0.4 m board: 5 x 40 sites.
    assert_eq!(overlapping, 200);
    assert_eq!(fluid_points(&kept).len() - fluid_points(&carved).len(), 200);
}

#[test]
fn no_built_in_scene_has_fluid_points_to_carve() {
    for name in surf_env::scene::builtin_names() {
        let cfg = SceneConfig::load(name).unwrap();
        if cfg.board.is_none() {
            continue;
        }
        let mut kept = cfg.clone();
        kept.board.as_mut().unwrap().carve_fluid = false;
        let (a, b) = (
            surf_env::AnySimulation::new(cfg).unwrap(),
            surf_env::AnySimulation::new(kept).unwrap(),
        );
        assert_eq!(a.diagnostics().fluid, b.diagnostics().fluid, "{name}");
    }
}

#[test]
fn a_square_board_at_rest_reads_angle_zero() {
    let sim =
        Simulation::<D2>::new(scene("floating_board_2d", &["board.size=[0.1, 0.1]"])).unwrap();
    let body = &sim.board.as_ref().unwrap().body;
    assert_eq!(body.inclination_angle(), 0.0);
}

fn refused(toml: &str) -> String {
    match SceneConfig::from_toml(toml) {
        Ok(_) => panic!("must be refused:\n{toml}"),
        Err(SimError::Scene { key, message }) => format!("{key}: {message}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_shapes_and_fields_name_their_key() {
    let swap = |from: &str, to: &str| {
        assert!(BOX_MINUS_CIRCLE.contains(from));
        BOX_MINUS_CIRCLE.replace(from, to)
    };
    let msg = refused(&swap("radius = 0.05", "radius = -0.05"));
    assert!(
        msg.starts_with("fluid_blocks[0].shapes[1].radius") && msg.contains("> 0"),
        "{msg}"
    );
    let msg = refused(&swap("kind = \"circle\"", "kind = \"sphere\""));
    assert!(
        msg.starts_with("fluid_blocks[0].shapes[1].kind") && msg.contains("circle"),
        "{msg}"
    );
    let msg = refused(&swap("centre = [0.2, 0.1]", "centre = [0.2, 0.1, 0.0]"));
    assert!(msg.starts_with("fluid_blocks[0].shapes[1].centre"), "{msg}");
    let gradient = "max = [0.4, 0.2]\nvelocity_gradient = [[1.0, 0.0]]";
    let msg = refused(&swap(
        "max = [0.4, 0.2]\nshapes",
        &format!("{gradient}\nshapes"),
    ));
    assert!(
        msg.starts_with("fluid_blocks[0].velocity_gradient") && msg.contains("2 rows"),
        "{msg}"
    );
    let ramped = swap(
        "gravity = [0.0, -9.81]",
        "gravity = [0.0, -9.81]\ngravity_ramp = 0.1",
    );
    let msg = refused(&ramped.replace(
        "max = [0.4, 0.2]\nshapes",
        "max = [0.4, 0.2]\nhydrostatic = true\nshapes",
    ));
    assert!(
        msg.starts_with("fluid_blocks[0].hydrostatic") && msg.contains("gravity_ramp"),
        "{msg}"
    );
    let upward = swap("gravity = [0.0, -9.81]", "gravity = [0.0, 9.81]");
    let msg = refused(&upward.replace(
        "max = [0.4, 0.2]\nshapes",
        "max = [0.4, 0.2]\nhydrostatic = true\nshapes",
    ));
    assert!(
        msg.starts_with("fluid_blocks[0].hydrostatic") && msg.contains("down"),
        "{msg}"
    );
}
