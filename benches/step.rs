//! Criterion benchmark of one SPH step of the paper's 3D flow (surf_flow_3d) and its 2D slice,
//! at 1 and 2 threads, as point-steps per second. `surf-sim bench` adds the per-phase split.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use surf_env::{AnySimulation, SceneConfig};

fn step(c: &mut Criterion) {
    for scene in ["surf_flow_3d", "surf_flow_2d"] {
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
