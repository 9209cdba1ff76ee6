//! Helpers shared by the integration tests.
#![allow(dead_code)]

use surf_env::SceneConfig;

/// A built-in scene with `key=value` overrides.
pub fn scene(name: &str, overrides: &[&str]) -> SceneConfig {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    SceneConfig::load_with(name, &o).unwrap_or_else(|e| panic!("scene {name}: {e}"))
}

/// Runs `f` on a rayon pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

/// A small deterministic pseudo-random sequence in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}
