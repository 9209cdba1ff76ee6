//! Monaghan's (1994) elliptical drop against the incompressible solution
//! (`validation::elliptical_drop`). The resolution study is ignored by default:
//! `cargo test --release --test elliptical_drop -- --ignored --nocapture`.

mod common;

use common::scene;
use std::time::Instant;
use surf_env::tools::validation::elliptical_drop::{run, DropResult};
use surf_env::{Simulation, D2};

/// The built-in drop at spacing R / `per_radius` (h = 2 spacings, dt 0.6 of the CFL limit, as
/// the scene).
fn drop_at(per_radius: u32, extra: &[&str]) -> (DropResult, usize, f64) {
    let dx = 1.0 / per_radius as f64;
    let settings = [
        format!("fluid.spacing={dx}"),
        format!("fluid.h={}", 2.0 * dx),
        format!("time.dt={}", 2e-4 * dx),
    ];
    let mut overrides: Vec<&str> = settings.iter().map(String::as_str).collect();
    overrides.extend_from_slice(extra);
    let mut sim = Simulation::<D2>::new(scene("elliptical_drop_2d", &overrides)).unwrap();
    let points = sim.particles.len();
    let clock = Instant::now();
    let result = run(&mut sim, 100.0, 1.0, 0.0076).unwrap();
    (result, points, clock.elapsed().as_secs_f64())
}

fn print(label: &str, (r, points, seconds): &(DropResult, usize, f64)) {
    println!(
        "{label}: {points} points, t = {:.5}: a = {:.4} (exact {:.4}, {:+.2} %), b = {:.4} (exact {:.4}, {:+.2} %), {seconds:.1} s",
        r.time,
        r.measured.a,
        r.exact.a,
        100.0 * (r.measured.a / r.exact.a - 1.0),
        r.measured.b,
        r.exact.b,
        100.0 * (r.measured.b / r.exact.b - 1.0),
    );
}

#[test]
fn the_coarse_drop_follows_the_exact_semi_axes() {
    let out = drop_at(20, &[]);
    print("R/20", &out);
    let r = out.0;
    // The semi-axes change by -49 % and +94 %; a drop that stayed round, or moved ballistically
    // (a = 1 - A0 t = 0.24), would be off by far more than this.
    let error = r.measured.relative_error(r.exact);
    assert!(
        error < 0.02,
        "semi-axes {:?} vs exact {:?}",
        r.measured,
        r.exact
    );
}

#[test]
#[ignore = "resolution study, about a minute: run with --ignored --nocapture"]
fn resolution_study() {
    for per_radius in [20, 40, 80] {
        print(&format!("R/{per_radius}"), &drop_at(per_radius, &[]));
    }
}
