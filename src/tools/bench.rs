//! The step benchmark behind `surf-sim bench`: per scene and thread count, point-steps per
//! second, ms per step and its split by phase, pairs per point, and the bytes and floating-point
//! operations per pair the pair loops do, set against what this machine's cores measurably do
//! ([`MachineLimits`]).
//!
//! Bytes and flops per pair are a model of the loops, counted from their code (one directed
//! pair i -> j, dimension n): what they touch, most of it in cache (the arrays are sorted by
//! cell, so neighbours lie close in memory), set against the streaming bandwidth, an upper
//! bound on the rate from memory.

use crate::any_sim::AnySimulation;
use crate::dim::{D2, D3};
use crate::error::{Result, SimError};
use crate::scene::SceneConfig;
use crate::sim::PhaseTimings;
use crate::simd::{has_avx2, with_avx2};
use std::fmt::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Warm-up steps before timing: the first steps start the leapfrog and fill the buffers.
const WARM_UP: u64 = 10;

/// One scene at one thread count.
#[derive(Clone, Debug)]
pub struct BenchRow {
    pub scene: String,
    pub threads: usize,
    /// Points, averaged over the timed steps (inflow and outflow change the count).
    pub points: f64,
    pub point_steps_per_s: f64,
    pub ms_per_step: f64,
    /// ms per step in: neighbours, density, forces, bodies, integration, boundaries.
    pub phase_ms: [f64; 6],
    /// Directed pairs listed per point (each pair counted from both sides), at the last step.
    pub pairs_per_point: f64,
    /// Candidates the list build tests per listed pair, at the last step.
    pub candidates_per_pair: f64,
    pub cost: PairCost,
}

/// Model of the work per directed pair of a step (build, momentum, continuity).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairCost {
    pub bytes: f64,
    pub flops: f64,
}

impl PairCost {
    /// Per listed pair, with `candidates` tested per pair by the build, in dimension `n`.
    pub fn model(n: usize, candidates: f64, viscosity: bool) -> Self {
        let n = n as f64;
        // Build: per candidate n coordinates and a kind byte read; n subtractions, n seam
        // additions, n squares and n - 1 sums, one comparison. Per kept pair: j and f_ij
        // written (12 B), |r|^2 through the scratch (16 B); sqrt, q, the two branches (7) and
        // two scalings.
        let build_bytes = candidates * (8.0 * n + 1.0) + 28.0;
        let build_flops = candidates * (4.0 * n) + 11.0;
        // Momentum (3.11): j, f_ij (12 B), x_j, m_j, p_j / rho_j^2; r (n), grad (n), the
        // scalar (2), its product (n) and the sum (n).
        let mut momentum_bytes = 12.0 + 8.0 * n + 16.0;
        let mut momentum_flops = 4.0 * n + 2.0;
        if viscosity {
            // u_j, rho_j; u_ij (n), u.r (2n - 1), |r|^2 (2n - 1), the quotient (7), grad (n), sum.
            momentum_bytes += 8.0 * n + 8.0;
            momentum_flops += 7.0 * n + 5.0;
        }
        // Continuity (3.9): j, f_ij, x_j, u_j, V_j; r, grad, u_ij (3n), the dot (2n - 1), 2.
        let density_bytes = 12.0 + 16.0 * n + 8.0;
        let density_flops = 5.0 * n + 1.0;
        Self {
            bytes: build_bytes + momentum_bytes + density_bytes,
            flops: build_flops + momentum_flops + density_flops,
        }
    }
}

/// What the cores measurably sustain, for comparison with the pair loops.
#[derive(Clone, Copy, Debug)]
pub struct MachineLimits {
    /// Streaming read bandwidth of one thread, GB/s (a sum over 64 MB).
    pub stream_gb_s: f64,
    /// Independent f64 multiply-adds (no fused FMA) of one core, GFLOP/s, vectorised as far
    /// as the processor allows (AVX2 if it has it).
    pub peak_gflops: f64,
}

impl MachineLimits {
    /// Measures both in about a tenth of a second.
    pub fn measure() -> Self {
        let data = vec![1.0f64; 8 << 20];
        let mut best = f64::INFINITY;
        let mut sink = 0.0;
        for _ in 0..3 {
            let t = Instant::now();
            sink += data.iter().sum::<f64>();
            best = best.min(t.elapsed().as_secs_f64());
        }
        let stream_gb_s = (data.len() * 8) as f64 / best / 1e9;
        // 64 independent chains of a = a * b + c over 2^20 rounds, 2 flops each: enough chains
        // to hide the latency of a vector multiply and add, so this is a throughput.
        let mut acc = [1.0f64; 64];
        let (b, c) = (std::hint::black_box(0.999_999), std::hint::black_box(1e-9));
        let rounds = 1 << 20;
        let t = Instant::now();
        with_avx2(has_avx2(), || {
            for _ in 0..rounds {
                for a in acc.iter_mut() {
                    *a = *a * b + c;
                }
            }
        });
        let secs = t.elapsed().as_secs_f64();
        sink += acc.iter().sum::<f64>();
        std::hint::black_box(sink);
        Self {
            stream_gb_s,
            peak_gflops: (rounds * acc.len() * 2) as f64 / secs / 1e9,
        }
    }
}

/// Where the timed steps start.
#[derive(Clone, Debug, Default)]
pub enum Start {
    /// The scene's initial state.
    #[default]
    Initial,
    /// A board scene's relaxed flow at the release (relaxed once and cached in this folder, as
    /// `surf-sim baseline` does): the state a controlled run starts from.
    Relaxed(PathBuf),
}

/// Times `steps` steps of `scene` (with `overrides`) from `start` at each thread count.
pub fn run(
    scene: &str,
    steps: u64,
    threads: &[usize],
    overrides: &[String],
    start: &Start,
) -> Result<Vec<BenchRow>> {
    if steps == 0 {
        return Err(SimError::argument("--steps", "must be >= 1"));
    }
    let mut rows = Vec::new();
    for &n in threads {
        if n == 0 {
            return Err(SimError::argument(
                "--threads",
                format!("thread counts must be >= 1, got {n}"),
            ));
        }
        let config = SceneConfig::load_with(scene, overrides)?;
        if matches!(start, Start::Relaxed(_)) && config.board.is_none() {
            return Err(SimError::argument(
                "--relaxed",
                format!("scene `{scene}` has no [board], so no relaxation before a release"),
            ));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| SimError::argument("--threads", e.to_string()))?;
        let row = pool.install(|| time_scene(config, steps, n, start))?;
        rows.push(row);
    }
    Ok(rows)
}

fn time_scene(config: SceneConfig, steps: u64, threads: usize, start: &Start) -> Result<BenchRow> {
    let viscosity = config.numerics.artificial_viscosity > 0.0;
    let scene = config.name.clone();
    let mut sim = match start {
        Start::Initial => AnySimulation::new(config)?,
        Start::Relaxed(dir) => match config.dimension {
            2 => AnySimulation::D2(crate::relax::relaxed::<D2>(config, dir, |_, _| {})?.0),
            _ => AnySimulation::D3(crate::relax::relaxed::<D3>(config, dir, |_, _| {})?.0),
        },
    };
    for _ in 0..WARM_UP {
        sim.step()?;
    }
    let before = sim.timings();
    let mut point_steps = 0usize;
    // The steps back to back, as a run takes them: the pair count, which walks every pair on
    // one thread, is taken after the last (between timed steps it let the other threads fall
    // asleep, and each step then paid their wake-up).
    let started = Instant::now();
    for _ in 0..steps {
        point_steps += sim.point_count();
        sim.step()?;
    }
    let elapsed = started.elapsed().as_secs_f64();
    let (pairs, candidates) = pair_counts(&sim);
    let last_points = sim.point_count();
    let after = sim.timings();
    let per_step = |f: fn(&PhaseTimings) -> Duration| {
        (f(&after) - f(&before)).as_secs_f64() * 1e3 / steps as f64
    };
    let candidates_per_pair = candidates as f64 / pairs.max(1) as f64;
    let pairs_per_point = pairs as f64 / last_points.max(1) as f64;
    let dimension = sim.config().dimension;
    Ok(BenchRow {
        scene,
        threads,
        points: point_steps as f64 / steps as f64,
        point_steps_per_s: point_steps as f64 / elapsed,
        ms_per_step: elapsed * 1e3 / steps as f64,
        phase_ms: [
            per_step(|t| t.neighbours),
            per_step(|t| t.density),
            per_step(|t| t.forces),
            per_step(|t| t.bodies),
            per_step(|t| t.integrate),
            per_step(|t| t.boundaries),
        ],
        pairs_per_point,
        candidates_per_pair,
        cost: PairCost::model(dimension, candidates_per_pair, viscosity),
    })
}

/// (listed pairs, tested candidates) of the last step.
fn pair_counts(sim: &AnySimulation) -> (usize, usize) {
    match sim {
        AnySimulation::D2(s) => (s.pair_count(), s.candidate_count()),
        AnySimulation::D3(s) => (s.pair_count(), s.candidate_count()),
    }
}

/// The table `surf-sim bench` prints: one line per row, then the machine's limits and what the
/// pair loops reach against them.
pub fn report(rows: &[BenchRow], limits: &MachineLimits) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<20} {:>3} {:>7} {:>10} {:>8} | {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} | {:>6} {:>5} {:>6} {:>6} {:>7} {:>7} {:>6}",
        "scene", "thr", "points", "pt-step/s", "ms/step", "neigh", "dens", "force", "body", "integ", "bound",
        "pair/pt", "cand", "B/pair", "F/pair", "GB/s", "GFLOP/s", "%flop"
    );
    for r in rows {
        let pairs_per_s = r.pairs_per_point * r.point_steps_per_s;
        let p = r.phase_ms;
        let _ = writeln!(
            out,
            "{:<20} {:>3} {:>7.0} {:>10.3e} {:>8.3} | {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} | {:>6.1} {:>5.2} {:>6.0} {:>6.0} {:>7.1} {:>7.2} {:>6.1}",
            r.scene, r.threads, r.points, r.point_steps_per_s, r.ms_per_step,
            p[0], p[1], p[2], p[3], p[4], p[5],
            r.pairs_per_point, r.candidates_per_pair, r.cost.bytes, r.cost.flops,
            pairs_per_s * r.cost.bytes / 1e9, pairs_per_s * r.cost.flops / 1e9,
            100.0 * pairs_per_s * r.cost.flops / 1e9 / (limits.peak_gflops * r.threads as f64)
        );
    }
    let _ = writeln!(
        out,
        "machine: {:.1} GB/s streaming read and {:.1} GFLOP/s (f64 multiply-add chains) per core; \
         B/pair and F/pair model one directed pair over the list build and both pair sums; \
         %flop is of the peak of the threads used; list build: {} (SURF_SIM_AVX512=0 turns \
         AVX-512 off; the lists are the same)",
        limits.stream_gb_s,
        limits.peak_gflops,
        list_build_isa()
    );
    out
}

/// The widest instructions the list build runs with on this processor.
fn list_build_isa() -> &'static str {
    use crate::simd::{has_avx2, has_avx512};
    match (has_avx512(), has_avx2()) {
        (true, _) => "AVX-512",
        (false, true) => "AVX2",
        (false, false) => "portable",
    }
}

#[cfg(test)]
mod tests {
    use super::{report, run, MachineLimits, PairCost, Start};

    /// `cargo test --release --lib bench -- --ignored --nocapture` prints the report.
    #[test]
    #[ignore]
    fn print_report() {
        let scenes = std::env::var("BENCH_SCENES").unwrap_or("surf_board_2d".into());
        let limits = MachineLimits::measure();
        let mut rows = Vec::new();
        for scene in scenes.split(',') {
            rows.extend(run(scene, 20, &[1, 2], &[], &Start::Initial).unwrap());
        }
        print!("{}", report(&rows, &limits));
    }

    #[test]
    fn a_relaxed_start_times_the_flow_at_the_release() {
        let cache = std::env::temp_dir().join(format!("surf_bench_relaxed_{}", std::process::id()));
        let relaxed = Start::Relaxed(cache.clone());
        let from_rest = run("surf_board_2d", 3, &[1], &[], &Start::Initial).unwrap();
        let released = run("surf_board_2d", 3, &[1], &[], &relaxed).unwrap();
        // The relaxed flow has filled the slope: more points than the scene starts with.
        assert!(
            released[0].points > 1.1 * from_rest[0].points,
            "{} against {} points",
            released[0].points,
            from_rest[0].points
        );
        // The second run reads the cached relaxation.
        assert!(std::fs::read_dir(&cache).unwrap().count() == 1);
        let again = run("surf_board_2d", 3, &[1], &[], &relaxed).unwrap();
        assert_eq!(again[0].points, released[0].points);
        let err = run("dam_break_2d", 3, &[1], &[], &relaxed)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("--relaxed") && err.contains("[board]"),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(cache);
    }

    #[test]
    fn the_pair_model_counts_more_for_viscosity_and_candidates() {
        let plain = PairCost::model(3, 3.0, false);
        assert!(PairCost::model(3, 3.0, true).flops > plain.flops);
        assert!(PairCost::model(3, 6.0, false).bytes > plain.bytes);
        assert!(PairCost::model(2, 3.0, false).flops < plain.flops);
    }
}
