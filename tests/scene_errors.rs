//! Every invalid scene value is refused with a message that names its key and limit.

mod common;

use surf_env::{SceneConfig, SimError};

fn error_of(name: &str, overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match SceneConfig::load_with(name, &o) {
        Ok(_) => panic!("{overrides:?} must be refused"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(msg: &str, key: &str, also: &str) {
    assert!(msg.contains(key), "message must name `{key}`: {msg}");
    assert!(msg.contains(also), "message must say `{also}`: {msg}");
}

#[test]
fn every_built_in_scene_is_valid() {
    for name in surf_env::scene::builtin_names() {
        let scene = SceneConfig::load(name).unwrap();
        // Round trip through TOML keeps every value.
        assert_eq!(
            SceneConfig::from_toml(&scene.to_toml()).unwrap(),
            scene,
            "{name}"
        );
    }
}

#[test]
fn a_precision_other_than_f64_is_refused() {
    let msg = error_of("dam_break_2d", &["numerics.precision=\"f32\""]);
    assert_names(&msg, "numerics.precision", "only \"f64\" is supported");
    // The one precision is still accepted by name.
    SceneConfig::load_with("dam_break_2d", &["numerics.precision=\"f64\"".to_string()]).unwrap();
}

#[test]
fn non_positive_h_is_refused() {
    assert_names(
        &error_of("dam_break_2d", &["fluid.h=0.0"]),
        "fluid.h",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.h=-0.01"]),
        "fluid.h",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.h=nan"]),
        "fluid.h",
        "finite",
    );
}

#[test]
fn other_non_positive_parameters_are_refused() {
    assert_names(
        &error_of("dam_break_2d", &["fluid.spacing=0.0"]),
        "fluid.spacing",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.rho0=-1.0"]),
        "fluid.rho0",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.speed_of_sound=0.0"]),
        "fluid.speed_of_sound",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["time.dt=0.0"]),
        "time.dt",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.gamma=0.5"]),
        "fluid.gamma",
        ">= 1",
    );
    assert_names(
        &error_of("dam_break_2d", &["fluid.mass=0.0"]),
        "fluid.mass",
        "> 0",
    );
    assert_names(
        &error_of("dam_break_2d", &["time.end=-1.0"]),
        "time.end",
        ">= 0",
    );
}

#[test]
fn empty_fluid_is_refused() {
    assert_names(
        &error_of("dam_break_2d", &["fluid_blocks=[]"]),
        "fluid_blocks",
        "no fluid",
    );
    let msg = error_of(
        "dam_break_2d",
        &["fluid_blocks=[{min=[0.0,0.0],max=[0.001,0.001]}]"],
    );
    assert_names(&msg, "fluid_blocks", "no lattice point");
}

#[test]
fn fluid_outside_the_domain_is_refused() {
    let msg = error_of(
        "dam_break_2d",
        &["fluid_blocks=[{min=[-0.1,0.0],max=[0.1,0.2]}]"],
    );
    assert_names(&msg, "fluid_blocks[0]", "inside the domain");
}

#[test]
fn dt_above_the_cfl_limit_is_refused_unless_overridden() {
    let msg = error_of("dam_break_2d", &["time.dt=1e-3"]);
    assert_names(&msg, "time.dt", "CFL limit");
    assert!(msg.contains("allow_dt_above_cfl"), "{msg}");
    let o = vec![
        "time.dt=1e-3".to_string(),
        "time.allow_dt_above_cfl=true".to_string(),
    ];
    assert!(SceneConfig::load_with("dam_break_2d", &o).is_ok());
    // The paper's own scene runs above the limit and says so.
    let paper = SceneConfig::load("surf_flow_3d").unwrap();
    assert!(paper.time.dt > paper.cfl_dt() && paper.time.allow_dt_above_cfl);
}

#[test]
fn unknown_keys_are_refused() {
    let msg = error_of("dam_break_2d", &["fluid.viscosity=0.001"]);
    assert!(msg.contains("viscosity"), "{msg}");
    let msg = error_of("dam_break_2d", &["numerics.kernel_type=\"wendland\""]);
    assert!(msg.contains("kernel_type"), "{msg}");
}

#[test]
fn wrong_vector_lengths_and_dimensions_are_refused() {
    assert_names(
        &error_of("dam_break_2d", &["time.gravity=[0.0, -9.81, 0.0]"]),
        "time.gravity",
        "expected 2 components",
    );
    assert_names(
        &error_of("dam_break_2d", &["dimension=4"]),
        "dimension",
        "2 or 3",
    );
    assert_names(
        &error_of("dam_break_2d", &["domain.max=[0.0, 0.4]"]),
        "domain.max",
        "max",
    );
}

#[test]
fn bad_faces_periodic_axes_and_inflows_are_refused() {
    assert_names(
        &error_of("dam_break_2d", &["domain.open_faces=[\"top\"]"]),
        "domain.open_faces[0]",
        "unknown face",
    );
    assert_names(
        &error_of("surf_flow_2d", &["domain.open_faces=[\"x_max\"]"]),
        "domain.open_faces[0]",
        "y_min",
    );
    assert_names(
        &error_of("dam_break_3d", &["domain.max=[0.6, 0.4, 0.05]"]),
        "domain.periodic",
        "6h",
    );
    assert_names(
        &error_of("dam_break_3d", &["domain.max=[0.6, 0.4, 0.065]"]),
        "domain.periodic",
        "whole number of spacings",
    );
    assert_names(
        &error_of(
            "surf_flow_2d",
            &["inflows=[{face=\"z_min\",min=[-0.3,-0.8],max=[-0.12,-0.8],velocity=[0.0,-2.5]}]"],
        ),
        "inflows[0].velocity",
        "into the domain",
    );
    assert_names(
        &error_of(
            "surf_flow_2d",
            &["inflows=[{face=\"z_min\",min=[-0.3,-0.7],max=[-0.12,-0.7],velocity=[0.0,2.5]}]"],
        ),
        "inflows[0].min",
        "face coordinate",
    );
    assert_names(&error_of("surf_flow_2d", &["inflows=[{face=\"z_min\",min=[-0.3,-0.8],max=[-0.12,-0.8],velocity=[0.0,2.5],layers=1}]"]), "inflows[0].layers", "at least 2");
}

#[test]
fn unknown_scene_lists_the_built_ins() {
    let msg = error_of("no_such_scene", &[]);
    assert!(
        msg.contains("dam_break_2d") && msg.contains("surf_flow_3d"),
        "{msg}"
    );
}

#[test]
fn a_2d_scene_cannot_build_a_3d_simulation() {
    let cfg = SceneConfig::load("dam_break_2d").unwrap();
    match surf_env::Simulation::<surf_env::D3>::new(cfg) {
        Err(SimError::Scene { key, .. }) => assert_eq!(key, "dimension"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("must be refused"),
    }
}

#[test]
fn a_board_outside_or_longer_than_the_domain_is_refused() {
    assert_names(
        &error_of("surf_board_2d", &["board.centre=[0.0, 5.0]"]),
        "board.centre",
        "outside the domain",
    );
    assert_names(
        &error_of("surf_board_3d_coarse", &["board.size=[0.2, 0.06, 9.0]"]),
        "board.size",
        "longer than the domain",
    );
}

#[test]
fn a_missing_scene_file_is_named_as_a_file() {
    let e = error_of("no/such/scene.toml", &[]);
    assert!(
        e.contains("scene file `no/such/scene.toml` does not exist"),
        "{e}"
    );
    assert!(!e.contains("unknown scene"), "{e}");
}

#[test]
fn a_spacing_that_would_exhaust_memory_is_refused_before_any_lattice() {
    assert_names(
        &error_of("dam_break_2d", &["fluid.spacing=1e-6", "fluid.h=1.3e-6"]),
        "fluid.spacing",
        "more than the limit",
    );
}
