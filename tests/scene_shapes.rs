//! Fluid regions of shapes, the initial velocity field, the hydrostatic start, fluid carved
//! where the board stands, and a square board's defined frame.

mod common;

use common::scene;
use glam::DVec3;
use surf_env::{Kind, SceneConfig, SimError, Simulation, Vector, D2, D3};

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

/// `fluid_blocks` for `hydrostatic_2d`: its 0.4 x 0.2 box less a circle, with `extra` keys.
fn box_minus_circle(circle: &str, extra: &str) -> String {
    format!(
        "fluid_blocks=[{{min=[0.0,0.0],max=[0.4,0.2]{extra},shapes=[\
         {{kind=\"box\",min=[0.0,0.0],max=[0.4,0.2]}},\
         {{kind=\"circle\",centre=[0.2,0.1],radius=0.05,op=\"subtract\"{circle}}}]}}]"
    )
}

#[test]
fn a_difference_of_shapes_leaves_the_hole_empty() {
    let cfg = scene("hydrostatic_2d", &[&box_minus_circle("", "")]);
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

#[test]
fn a_union_of_two_spheres_in_3d() {
    // Two spheres of radius 4 spacings whose centres lie 6 spacings apart, in the 3D tank.
    let spheres = "fluid_blocks=[{min=[0.0,0.0,0.0],max=[0.1,0.15,0.1],shapes=[\
        {kind=\"sphere\",centre=[0.05,0.05,0.05],radius=0.04},\
        {kind=\"sphere\",centre=[0.05,0.11,0.05],radius=0.04}]}]";
    let sim = Simulation::<D3>::new(scene("hydrostatic_3d", &[spheres])).unwrap();
    let p = &sim.particles;
    let fluid: Vec<DVec3> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| p.pos[i])
        .collect();
    let inside = |q: DVec3, y: f64| (q - DVec3::new(0.05, y, 0.05)).length() <= 0.04 + 1e-12;
    assert!(fluid.iter().all(|&q| inside(q, 0.05) || inside(q, 0.11)));
    let (lower, both) = (
        fluid.iter().filter(|&&q| inside(q, 0.05)).count(),
        fluid
            .iter()
            .filter(|&&q| inside(q, 0.05) && inside(q, 0.11))
            .count(),
    );
    // The two equal lattice spheres share a lens: union = 2 x sphere - lens.
    assert_eq!(fluid.len(), 2 * lower - both);
    assert!(both > 0 && lower > 200, "{lower} {both}");
    let msg = SceneConfig::load_with("hydrostatic_3d", &[spheres.replace("sphere", "circle")])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("shapes[0].kind") && msg.contains("sphere"),
        "{msg}"
    );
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

/// The one built-in scene that starts its board in the water (at its draft) and so carves.
const CARVING_SCENES: &[&str] = &["floating_board_2d_small"];

#[test]
fn no_built_in_scene_but_the_carving_one_has_fluid_points_to_carve() {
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
        let (carved, kept) = (a.diagnostics().fluid, b.diagnostics().fluid);
        if CARVING_SCENES.contains(&name) {
            assert!(
                carved < kept,
                "{name}: {carved} fluid points carved, {kept} kept"
            );
        } else {
            assert_eq!(carved, kept, "{name}");
        }
    }
}

#[test]
fn a_square_board_at_rest_reads_angle_zero() {
    let sim =
        Simulation::<D2>::new(scene("floating_board_2d", &["board.size=[0.1, 0.1]"])).unwrap();
    let body = &sim.board.as_ref().unwrap().body;
    assert_eq!(body.inclination_angle(), 0.0);
}

/// `hydrostatic_2d` with `overrides` must be refused naming `key` and saying `also`.
fn assert_refused(overrides: &[&str], key: &str, also: &str) {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match SceneConfig::load_with("hydrostatic_2d", &o) {
        Err(SimError::Scene { key: k, message }) => {
            assert_eq!(k, key, "{message}");
            assert!(message.contains(also), "`{also}` not in: {message}");
        }
        other => panic!("{overrides:?} must be refused naming {key}, got {other:?}"),
    }
}

#[test]
fn bad_shapes_and_fields_name_their_key() {
    let negative = box_minus_circle("", "").replace("radius=0.05", "radius=-0.05");
    assert_refused(&[&negative], "fluid_blocks[0].shapes[1].radius", "> 0");
    let sphere = box_minus_circle("", "").replace("\"circle\"", "\"sphere\"");
    assert_refused(&[&sphere], "fluid_blocks[0].shapes[1].kind", "circle");
    let centre = box_minus_circle("", "").replace("[0.2,0.1]", "[0.2,0.1,0.0]");
    assert_refused(
        &[&centre],
        "fluid_blocks[0].shapes[1].centre",
        "2 components",
    );
    let gradient = box_minus_circle("", ",velocity_gradient=[[1.0,0.0]]");
    assert_refused(&[&gradient], "fluid_blocks[0].velocity_gradient", "2 rows");
    let hydrostatic = box_minus_circle("", ",hydrostatic=true");
    assert_refused(
        &[&hydrostatic],
        "fluid_blocks[0].hydrostatic",
        "gravity_ramp = 0",
    );
    let upward = [
        "time.gravity=[0.0, 9.81]",
        "time.gravity_ramp=0",
        &hydrostatic,
    ];
    assert_refused(&upward, "fluid_blocks[0].hydrostatic", "down");
}
