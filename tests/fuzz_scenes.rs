//! Scene files and overrides fuzzed by property-based tests: every case ends in a clear error
//! or a valid scene (and, where the scene stays small, a few good steps or a named error),
//! never a panic. `PROPTEST_CASES` sets the number of cases (the defaults below run in seconds).

use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use surf_env::{AnySimulation, SceneConfig};

/// Keys of the 2D board scene, numeric or vector, that overrides may hit.
const SCALAR_KEYS: &[&str] = &[
    "fluid.rho0",
    "fluid.speed_of_sound",
    "fluid.gamma",
    "fluid.h",
    "fluid.spacing",
    "time.dt",
    "time.end",
    "time.gravity_ramp",
    "numerics.max_density_error",
    "numerics.ghost_removal_distance",
    "numerics.density_check_min_neighbours",
    "numerics.artificial_viscosity",
    "output.every",
    "board.density",
    "board.release_time",
    "board.tolerance",
    "board.max_iterations",
    "control.surfer_weight",
    "control.sigma",
    "control.theta_max",
    "control.mu",
    "control.target_z",
    "control.theta_tilde",
    "control.external_t",
];
const VECTOR_KEYS: &[&str] = &[
    "time.gravity",
    "domain.min",
    "domain.max",
    "board.size",
    "board.centre",
    "control.contact_1",
    "control.contact_2",
    "control.poles",
];
const WORD_KEYS: &[&str] = &[
    "plane",
    "numerics.boundary_density",
    "numerics.density_update",
    "board.hold",
    "control.mode",
    "control.foot_direction",
    "domain.open_faces",
];

/// A TOML value: mostly plausible numbers, often hostile ones, sometimes the wrong type.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-2.0f64..2.0).prop_map(|x| format!("{x:e}")),
        2 => prop::sample::select(vec![
            "0.0", "-0.0", "1e-300", "-1e300", "1e300", "nan", "inf", "-inf", "0", "-1",
            "4294967296", "1.0e-9",
        ])
        .prop_map(str::to_string),
        1 => prop::sample::select(vec![
            "\"ode\"", "\"z_min\"", "\"\"", "true", "[]", "[1.0]", "[nan, 0.0]",
            "[0.1, 0.2, 0.3, 0.4]", "{ a = 1 }", "\"fixed\"", "[\"y_min\", \"top\"]",
        ])
        .prop_map(str::to_string),
    ]
}

fn vector() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop_oneof![4 => (-1.5f64..1.5).prop_map(|x| format!("{x:e}")), 1 => value()],
        0..4,
    )
    .prop_map(|v| format!("[{}]", v.join(", ")))
}

/// The board scene's value at `key` times `factor` (a plausible change), as TOML.
fn scaled(key: &str, factor: f64) -> String {
    let scene = SceneConfig::load("surf_board_2d").unwrap().to_toml();
    let table: toml::Table = toml::from_str(&scene).unwrap();
    let mut v = toml::Value::Table(table);
    for part in key.split('.') {
        v = v.get(part).cloned().unwrap_or(toml::Value::Float(1.0));
    }
    let scale = |v: &toml::Value| match v {
        toml::Value::Float(x) => format!("{:e}", x * factor),
        toml::Value::Integer(i) => format!("{}", ((*i as f64) * factor).round() as i64),
        other => other.to_string(),
    };
    match &v {
        toml::Value::Array(a) => {
            format!("[{}]", a.iter().map(scale).collect::<Vec<_>>().join(", "))
        }
        other => scale(other),
    }
}

fn override_item() -> impl Strategy<Value = String> {
    let keys: Vec<&str> = SCALAR_KEYS.iter().chain(VECTOR_KEYS).copied().collect();
    prop_oneof![
        6 => (prop::sample::select(keys), 0.3f64..3.0).prop_map(|(k, f)| format!("{k}={}", scaled(k, f))),
        3 => (prop::sample::select(SCALAR_KEYS), value()).prop_map(|(k, v)| format!("{k}={v}")),
        2 => (prop::sample::select(VECTOR_KEYS), vector()).prop_map(|(k, v)| format!("{k}={v}")),
        1 => (prop::sample::select(WORD_KEYS), value()).prop_map(|(k, v)| format!("{k}={v}")),
        1 => "[a-z_.]{1,20}=[a-z0-9\\[\\]\", .]{0,12}",
    ]
}

/// How many cases loaded a valid scene, and how many of those were built and stepped.
static LOADED: AtomicUsize = AtomicUsize::new(0);
static STEPPED: AtomicUsize = AtomicUsize::new(0);

/// Loads `scene` with `overrides`; a scene that loads and stays small is built and stepped.
fn load_and_maybe_run(scene: &str, overrides: &[String], base_spacing: f64) -> Result<(), String> {
    let config = match SceneConfig::load_with(scene, overrides) {
        Ok(c) => c,
        Err(e) => {
            if e.to_string().trim().is_empty() {
                return Err("an error must say something".into());
            }
            return Ok(());
        }
    };
    LOADED.fetch_add(1, Ordering::Relaxed);
    let small = config.fluid.spacing >= 0.9 * base_spacing
        && !overrides
            .iter()
            .any(|o| o.starts_with("domain.") || o.starts_with("board.size"));
    if small {
        if let Ok(mut sim) = AnySimulation::new(config) {
            STEPPED.fetch_add(1, Ordering::Relaxed);
            for _ in 0..3 {
                if sim.step().is_err() {
                    break;
                }
            }
        }
    }
    Ok(())
}

fn no_panic(scene: &str, overrides: Vec<String>, base_spacing: f64) -> Result<(), TestCaseError> {
    match catch_unwind(AssertUnwindSafe(|| {
        load_and_maybe_run(scene, &overrides, base_spacing)
    })) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(TestCaseError::fail(e)),
        Err(_) => Err(TestCaseError::fail(format!(
            "panic for {scene} with {overrides:?}"
        ))),
    }
}

#[test]
fn overridden_board_scenes_never_panic_and_reach_the_solver() {
    let cases = 4000;
    let mut runner = TestRunner::new(ProptestConfig {
        cases,
        ..ProptestConfig::default()
    });
    runner
        .run(&prop::collection::vec(override_item(), 1..4), |o| {
            no_panic("surf_board_2d", o, 0.02)
        })
        .unwrap();
    // The fuzzer must get past the parser: a fair share of cases are valid scenes, and many
    // of those are built and stepped.
    let (loaded, stepped) = (
        LOADED.load(Ordering::Relaxed),
        STEPPED.load(Ordering::Relaxed),
    );
    eprintln!("{cases} cases: {loaded} valid scenes, {stepped} built and stepped");
    assert!(loaded * 10 >= cases as usize, "{loaded} of {cases}");
    assert!(stepped * 20 >= cases as usize, "{stepped} of {cases}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn overridden_flow_and_dam_scenes_never_panic(
        scene in prop::sample::select(vec!["dam_break_2d", "hydrostatic_2d", "surf_flow_2d"]),
        overrides in prop::collection::vec(override_item(), 1..3),
    ) {
        let base = SceneConfig::load(scene).unwrap().fluid.spacing;
        no_panic(scene, overrides, base)?;
    }

    /// A fine spacing is refused by the point budget before any lattice is laid (an
    /// allocation failure would abort the test process).
    #[test]
    fn any_spacing_loads_or_is_refused(
        scene in prop::sample::select(vec!["dam_break_2d", "dam_break_3d", "surf_board_3d", "surf_board_2d"]),
        log_spacing in -7.0f64..-1.3,
    ) {
        let spacing = 10f64.powf(log_spacing); // log-uniform: fine spacings are as likely
        let sets = vec![
            format!("fluid.spacing={spacing:e}"),
            format!("fluid.h={:e}", 1.3 * spacing),
            "time.allow_dt_above_cfl=true".to_string(),
        ];
        let r = catch_unwind(|| SceneConfig::load_with(scene, &sets).map(|_| ()));
        prop_assert!(r.is_ok(), "panic for {scene} at spacing {spacing}");
    }

    #[test]
    fn arbitrary_toml_text_is_refused_cleanly(text in "[a-z_=\\[\\]{}\"., 0-9\\n]{0,200}") {
        let r = catch_unwind(|| SceneConfig::from_toml(&text).map(|_| ()));
        prop_assert!(r.is_ok(), "panic for {text:?}");
    }
}
