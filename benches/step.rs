//! Criterion benchmark of one SPH step of the paper's board scene (surf_board_3d, 45,550
//! points), its flow without the board (surf_flow_3d) and the default 2D slice (surf_board_2d),
//! at 1 and 2 threads, as point-steps per second. `surf-sim bench` (`surf_env::tools::bench`)
//! adds the per-phase split, pairs per point and bytes and flops per pair.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use surf_env::{AnySimulation, SceneConfig};

fn step(c: &mut Criterion) {
    for scene in ["surf_board_3d", "surf_flow_3d", "surf_board_2d"] {
        let mut group = c.benchmark_group(scene);
        group.sample_size(20);
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut sim = AnySimulation::new(SceneConfig::load(scene).unwrap()).unwrap();
            for _ in 0..10 {
                pool.install(|| sim.step()).unwrap();
            }
            group.throughput(Throughput::Elements(sim.point_count() as u64));
            group.bench_function(format!("step/{threads}_threads"), |b| {
                b.iter(|| pool.install(|| sim.step()).unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, step);
criterion_main!(benches);
