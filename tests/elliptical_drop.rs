//! Monaghan's (1994) elliptical drop against the incompressible solution
//! (`validation::elliptical_drop`), at the end of the run and as the largest error over it;
//! the figures: `cargo test --release --test elliptical_drop -- --nocapture`.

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
        "{label}: {points} points, t = {:.5}: a = {:.4} (exact {:.4}, {:+.2} %), b = {:.4} (exact {:.4}, {:+.2} %); largest error over the run {:.2} % at t = {:.5}, {seconds:.1} s",
        r.time,
        r.measured.a,
        r.exact.a,
        100.0 * (r.measured.a / r.exact.a - 1.0),
        r.measured.b,
        r.exact.b,
        100.0 * (r.measured.b / r.exact.b - 1.0),
        100.0 * r.max_error,
        r.max_error_time,
    );
}

#[test]
fn the_coarse_drop_follows_the_exact_semi_axes() {
    let out = drop_at(20, &[]);
    print("R/20", &out);
    let r = out.0;
    // The semi-axes change by -49 % and +94 %; a drop that stayed round, or moved ballistically
    // (a = 1 - A0 t = 0.24), would be off by far more than this.
    let error = r.end_error();
    assert!(
        error < 0.02,
        "semi-axes {:?} vs exact {:?}",
        r.measured,
        r.exact
    );
}

/// The largest error over the run at R/20, R/40 (the scene's spacing) and R/80: the scene's
/// within 1 %, and falling when refined from it (about 40 s in all with `--release`). Not
/// monotone from R/20: the minor axis's error oscillates (the outermost points of the drop's
/// flat side take turns), and R/20's oscillation peaks lower (0.76 % against 0.91 % at R/40,
/// 0.32 % at R/80 when measured). The end's error halves from R/20 to R/40 (0.67 -> 0.31 %)
/// and then stays (0.31 % at R/80: the major axis's, not the spacing's). Setting
/// `SURF_DROP_SERIES=DIR` writes each run's errors after every step to DIR/drop_R<n>.csv.
#[test]
fn the_largest_error_over_the_run_is_under_one_percent_and_falls_when_refined() {
    let runs: Vec<_> = [20, 40, 80]
        .map(|per_radius| {
            let out = drop_at(per_radius, &[]);
            print(&format!("R/{per_radius}"), &out);
            out.0
        })
        .into();
    if let Ok(dir) = std::env::var("SURF_DROP_SERIES") {
        for (r, n) in runs.iter().zip([20, 40, 80]) {
            let rows: String = r
                .series
                .iter()
                .map(|(t, a, b)| format!("{t},{a},{b}\n"))
                .collect();
            std::fs::write(
                format!("{dir}/drop_R{n}.csv"),
                format!("t,a_error,b_error\n{rows}"),
            )
            .unwrap();
        }
    }
    let max: Vec<f64> = runs.iter().map(|r| r.max_error).collect();
    assert!(max[1] < 0.01, "R/40: largest error {:.3} %", 100.0 * max[1]);
    assert!(
        max[2] < max[1],
        "largest errors at R/20, R/40, R/80: {max:?}"
    );

    // The largest error is at least the end's: the run's every step is read.
    for r in &runs {
        assert!(r.max_error >= r.end_error(), "{r:?}");
    }
}
