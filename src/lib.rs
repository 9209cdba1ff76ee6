//! surf_env: weakly compressible SPH with a rigid surfboard and the ODE foot-force controller of
//! Septiawan (2018), "An ODE control system of a rigid body on an ocean wave for a surfer
//! simulation in the SPH method". See `docs/paper-mapping.md` for equation -> code.
//!
//! The public surface is what the command line, the benches, the tests and the Python binding
//! use, in groups: [`sph`] the fluid simulation, [`board`] the surfboard, its control and the
//! paper's experiment, [`rl`] the environment, [`scene`] the scene files, [`io`] what a run
//! reads and writes besides its scene, [`tools`] the benchmark, stress and validation runs. The
//! most used names are also at the top. The modules behind the groups are the crate's own
//! (ARCHITECTURE.md lists each), but for `boundary`, `fluid` and `neighbours`, public as they
//! stand.

// Structure-of-arrays loops index several arrays with one point index.
#![allow(clippy::needless_range_loop)]

mod adaptive_step;
mod any_sim;
mod boundary;
mod cancel;
mod checks;
mod control;
mod coupling;
mod diagnostics;
mod dim;
mod episode;
mod error;
mod exec;
mod fluid;
mod kernel;
mod leapfrog;
mod metrics;
mod neighbours;
mod output;
mod particles;
mod relax;
mod rigid;
pub mod rl;
pub mod scene;
mod sim;
mod sim_build;
mod simd;
mod snapshot;
mod stability;
pub mod tools;

#[cfg(feature = "python")]
mod python;

/// The Python module's allocator. Under glibc's malloc the native vector env's resident memory
/// crept up by 2 % over 60,000 steps of resets and never levelled (fragmentation of the arenas
/// of rayon's threads: Python's heap stayed flat, one arena cut the creep 4x); under mimalloc it
/// levels within 15,000 steps, some 25 MiB higher (benchmarks/soak.py). The CLI, tests and
/// benches keep the system allocator.
#[cfg(feature = "python")]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The SPH simulation of either dimension: its points, its step and what it reports.
pub mod sph {
    pub use crate::adaptive_step::adapted_dt;
    pub use crate::any_sim::AnySimulation;
    pub use crate::cancel::Cancel;
    pub use crate::diagnostics::Diagnostics;
    pub use crate::dim::{Dim, Vector, D2, D3};
    pub use crate::exec::SplitPolicy;
    pub use crate::kernel::KernelChoice;
    pub use crate::particles::{Kind, Particles};
    pub use crate::rigid::BodyDim;
    pub use crate::sim::Simulation;
    pub use crate::simd::has_avx2;
}

/// The surfboard: the rigid body in the flow, the foot forces and the controller, and the
/// paper's experiment (one controlled run per target, its error (4.1) and mean (4.2)).
pub mod board {
    pub use crate::control::{
        ActionMap, LinearModel, LinearSample, OdeGains, OdeLaw, DEFAULT_MU_0, PAPER_POLES,
    };
    pub use crate::coupling::{Board, BoardRecord};
    pub use crate::episode::{run_controlled, EpisodeResult, Outcome};
    pub use crate::metrics::{mean_over_targets, PAPER_TARGETS};
}

/// What a run reads and writes besides its scene: the relaxed-flow snapshots it starts from and
/// the frames it writes.
pub mod io {
    pub use crate::output::write_pvd;
    pub use crate::relax::relaxed;
}

pub use error::{Result, SimError};
pub use scene::SceneConfig;
pub use sph::{AnySimulation, BodyDim, Dim, Kind, Particles, Simulation, Vector, D2, D3};
