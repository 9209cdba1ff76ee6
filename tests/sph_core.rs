//! Conservation, periodicity, determinism and bookkeeping of the SPH core.

mod common;

use common::{scene, with_threads, Lcg};
use glam::{DVec2, DVec3};
use surf_env::sph::SplitPolicy;
use surf_env::Vector;
use surf_env::{BodyDim, Kind, SimError, Simulation, D2, D3};

const PERIODIC_2D: &str = r#"
name = "periodic_box_2d"
dimension = 2
[fluid]
rho0 = 1000.0
speed_of_sound = 10.0
h = 0.013
spacing = 0.01
[time]
dt = 2.0e-4
end = 0.1
gravity = [0.0, 0.0]
[domain]
min = [0.0, 0.0]
max = [0.2, 0.2]
periodic = [true, true]
[[fluid_blocks]]
min = [0.0, 0.0]
max = [0.2, 0.2]
"#;

const PERIODIC_3D: &str = r#"
name = "periodic_box_3d"
dimension = 3
[fluid]
rho0 = 1000.0
speed_of_sound = 10.0
h = 0.011
spacing = 0.01
[time]
dt = 2.0e-4
end = 0.1
gravity = [0.0, 0.0, 0.0]
[domain]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
periodic = [true, true, true]
[[fluid_blocks]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
"#;

fn perturbed<D: BodyDim>(toml: &str, amplitude: f64) -> Simulation<D> {
    let mut sim = Simulation::<D>::new(surf_env::SceneConfig::from_toml(toml).unwrap()).unwrap();
    let mut rng = Lcg(7);
    for v in sim.particles.vel.iter_mut() {
        let mut u = D::V::ZERO;
        for a in 0..D::N {
            u.set_comp(a, amplitude * rng.next());
        }
        *v = u;
    }
    sim
}

fn momentum<D: BodyDim>(sim: &Simulation<D>) -> (D::V, f64) {
    let p = &sim.particles;
    let mut total = D::V::ZERO;
    let mut scale = 0.0;
    for i in 0..p.len() {
        total += p.vel_half[i] * p.mass[i];
        scale += p.mass[i] * p.vel_half[i].length();
    }
    (total, scale)
}

fn check_momentum<D: BodyDim>(toml: &str) {
    let mut sim = perturbed::<D>(toml, 0.2);
    sim.step().unwrap(); // the half-step start (3.16) defines u(t - tau/2)
    let (p0, scale) = momentum(&sim);
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let (p1, _) = momentum(&sim);
    let drift = (p1 - p0).length() / scale;
    assert!(
        drift < 1e-12,
        "{}: relative momentum drift {drift:e}",
        D::NAME
    );
    assert!(
        sim.diagnostics().max_density_error > 1e-4,
        "the perturbation must stir the fluid"
    );
}

#[test]
fn linear_momentum_is_conserved_in_a_periodic_box_2d() {
    check_momentum::<D2>(PERIODIC_2D);
}

#[test]
fn linear_momentum_is_conserved_in_a_periodic_box_3d() {
    check_momentum::<D3>(PERIODIC_3D);
}

fn kinetic_energy<D: BodyDim>(sim: &Simulation<D>) -> f64 {
    let p = &sim.particles;
    (0..p.len())
        .map(|i| 0.5 * p.mass[i] * p.vel_half[i].length_squared())
        .sum()
}

/// Monaghan's viscosity (not the paper's, optional) acts between pairs: momentum is kept to
/// round-off, and the stirred box loses kinetic energy faster than the inviscid one.
fn check_viscosity<D: BodyDim>(toml: &str) {
    let viscous = format!("{toml}\n[numerics]\nartificial_viscosity = 0.1\n");
    check_momentum::<D>(&viscous);
    let energy_after = |text: &str| {
        let mut sim = perturbed::<D>(text, 0.2);
        for _ in 0..200 {
            sim.step().unwrap();
        }
        kinetic_energy(&sim)
    };
    let (inviscid, damped) = (energy_after(toml), energy_after(&viscous));
    assert!(
        damped < 0.9 * inviscid,
        "{}: kinetic energy {damped:e} with viscosity against {inviscid:e} without",
        D::NAME
    );
}

#[test]
fn artificial_viscosity_keeps_momentum_and_dissipates_energy_2d() {
    check_viscosity::<D2>(PERIODIC_2D);
}

#[test]
fn artificial_viscosity_keeps_momentum_and_dissipates_energy_3d() {
    check_viscosity::<D3>(PERIODIC_3D);
}

#[test]
fn every_point_of_a_periodic_lattice_has_a_full_neighbourhood() {
    // Points on the seams must see their wrapped neighbours: at h = 1.1 spacing the support
    // 2.2 spacing holds the 32 lattice points with |r|^2 <= 4 spacing^2 and none on its edge.
    let mut sim =
        Simulation::<D3>::new(surf_env::SceneConfig::from_toml(PERIODIC_3D).unwrap()).unwrap();
    sim.step().unwrap();
    let counts: Vec<usize> = (0..sim.particles.len())
        .map(|i| sim.neighbour_count(i))
        .collect();
    assert!(
        counts.iter().all(|&c| c == 32),
        "min {:?} max {:?}",
        counts.iter().min(),
        counts.iter().max()
    );
    let mut sim =
        Simulation::<D2>::new(surf_env::SceneConfig::from_toml(PERIODIC_2D).unwrap()).unwrap();
    sim.step().unwrap();
    let first = sim.neighbour_count(0);
    assert!(first >= 20);
    assert!((0..sim.particles.len()).all(|i| sim.neighbour_count(i) == first));
}

#[test]
fn total_mass_is_conserved_exactly_in_a_closed_tank() {
    let mut sim = Simulation::<D2>::new(scene("dam_break_2d", &[])).unwrap();
    let before = sim.diagnostics();
    for _ in 0..1500 {
        sim.step().unwrap();
    }
    let after = sim.diagnostics();
    assert_eq!(before.fluid, after.fluid);
    assert_eq!(before.fluid_mass.to_bits(), after.fluid_mass.to_bits());
    assert_eq!(
        after.counters,
        Default::default(),
        "no point may change kind in a closed tank"
    );
    assert!(after.kinetic_energy > 0.1, "the column must be collapsing");
}

fn fingerprint<D: BodyDim>(sim: &Simulation<D>) -> Vec<u64> {
    let p = &sim.particles;
    let mut out = Vec::new();
    for i in 0..p.len() {
        for a in 0..D::N {
            out.push(p.pos[i].comp(a).to_bits());
            out.push(p.vel_half[i].comp(a).to_bits());
        }
        out.push(p.rho[i].to_bits());
        out.push(p.kind[i] as u64);
    }
    out
}

fn run_steps<D: BodyDim>(cfg: surf_env::SceneConfig, steps: usize) -> Vec<u64> {
    let mut sim = Simulation::<D>::new(cfg).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    fingerprint(&sim)
}

#[test]
fn trajectories_are_bitwise_identical_on_one_and_two_threads() {
    let cfg = scene("surf_flow_2d", &[]);
    let one = with_threads(1, || run_steps::<D2>(cfg.clone(), 300));
    let two = with_threads(2, || run_steps::<D2>(cfg.clone(), 300));
    assert!(one == two, "2D surf flow differs between 1 and 2 threads");
    let cfg = scene("dam_break_3d", &[]);
    let one = with_threads(1, || run_steps::<D3>(cfg.clone(), 200));
    let two = with_threads(2, || run_steps::<D3>(cfg.clone(), 200));
    assert!(
        one == two,
        "3D periodic dam break differs between 1 and 2 threads"
    );
}

#[test]
fn a_small_scene_steps_bitwise_alike_split_inline_or_choosing_as_it_goes() {
    // 878-924 points: two chunks, so the step may split or not (SplitChoice).
    let cfg = scene("surf_flow_2d", &[]);
    let run = |policy: SplitPolicy| {
        with_threads(2, || {
            let mut sim = Simulation::<D2>::new(cfg.clone()).unwrap();
            sim.set_split_policy(policy);
            for _ in 0..300 {
                sim.step().unwrap();
            }
            fingerprint(&sim)
        })
    };
    let inline = run(SplitPolicy::Never);
    assert!(
        inline == run(SplitPolicy::Always),
        "split differs from inline"
    );
    // The measured choice changes its way at least at the trial steps of each period.
    assert!(
        inline == run(SplitPolicy::Measured),
        "measured differs from inline"
    );
}

#[test]
fn pair_sums_split_across_tasks_are_bitwise_identical_on_one_two_and_three_threads() {
    // 6,199 points: a dozen chunks, so each pair sum runs as many tasks whose partial sums
    // meet in shared points (the board's among them).
    let cfg = scene("surf_board_3d_coarse", &[]);
    let one = with_threads(1, || run_steps::<D3>(cfg.clone(), 40));
    let two = with_threads(2, || run_steps::<D3>(cfg.clone(), 40));
    let three = with_threads(3, || run_steps::<D3>(cfg.clone(), 40));
    assert!(
        one == two,
        "coarse 3D board differs between 1 and 2 threads"
    );
    assert!(
        one == three,
        "coarse 3D board differs between 1 and 3 threads"
    );
}

#[test]
fn reordering_for_locality_does_not_change_the_physics() {
    // The neighbour sums run in cell order either way, so the two layouts agree to round-off.
    let sorted = {
        let mut sim = Simulation::<D2>::new(scene("dam_break_2d", &[])).unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        sim.diagnostics()
    };
    let unsorted = {
        let mut sim =
            Simulation::<D2>::new(scene("dam_break_2d", &["numerics.reorder=false"])).unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        sim.diagnostics()
    };
    let rel = (sorted.kinetic_energy - unsorted.kinetic_energy).abs() / sorted.kinetic_energy;
    assert!(rel < 1e-9, "kinetic energy differs by {rel:e}");
}

#[test]
fn inflow_and_free_boundary_account_for_every_point() {
    check_bookkeeping(&[]);
    // Removing leaving points at once (no ghosts) keeps the books as well.
    check_bookkeeping(&["numerics.ghost_removal_distance=0.0"]);
}

fn check_bookkeeping(overrides: &[&str]) {
    let mut sim = Simulation::<D2>::new(scene("surf_flow_2d", overrides)).unwrap();
    let start = sim.diagnostics();
    for _ in 0..800 {
        sim.step().unwrap();
        let d = sim.diagnostics();
        let c = d.counters;
        assert_eq!(
            d.inflow_ghost, start.inflow_ghost,
            "the inflow buffer is refilled"
        );
        assert_eq!(c.inflow_refilled, c.inflow_to_fluid);
        // Every fluid or outflow-ghost point came from the start or the inflow, or was removed.
        assert_eq!(
            (d.fluid + d.outflow_ghost) as u64 + c.removed,
            start.fluid as u64 + c.inflow_to_fluid,
            "step {}",
            d.step
        );
        assert_eq!(d.wall, start.wall);
    }
    let c = sim.diagnostics().counters;
    assert!(c.inflow_to_fluid > 300, "the inflow must feed water: {c:?}");
    assert!(
        c.removed > 100 && c.fluid_to_ghost > 100,
        "water must leave: {c:?}"
    );
}

#[test]
fn surf_flow_2d_relaxes_to_the_papers_time_without_blow_up() {
    let mut sim = Simulation::<D2>::new(scene("surf_flow_2d", &[])).unwrap();
    sim.run_until(1.5, |_| Ok(())).unwrap();
    let d = sim.diagnostics();
    assert_eq!(d.step, 3000);
    assert!(d.max_density_error < 0.1, "{d:?}");
    assert!(d.fluid > 500, "the channel must stay full: {d:?}");
}

#[test]
fn blow_up_is_reported_with_the_step_and_the_cause() {
    let cfg = scene(
        "hydrostatic_2d",
        &[
            "time.dt=3e-3",
            "time.allow_dt_above_cfl=true",
            "time.gravity_ramp=0.0",
        ],
    );
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    let err = sim.run_until(1.0, |_| Ok(())).unwrap_err();
    match err {
        SimError::BlowUp {
            step,
            time,
            ref cause,
        } => {
            assert!(step > 0 && time > 0.0);
            assert!(cause.contains("fluid point"), "{cause}");
            let text = err.to_string();
            assert!(text.contains(&format!("step {step}")), "{text}");
        }
        other => panic!("expected a blow-up, got {other}"),
    }
}

#[test]
fn walls_and_inflow_ghosts_are_never_integrated_as_fluid() {
    let mut sim = Simulation::<D3>::new(scene("surf_flow_3d", &[])).unwrap();
    let walls: Vec<DVec3> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Wall)
        .map(|i| sim.particles.pos[i])
        .collect();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    let mut after: Vec<DVec3> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Wall)
        .map(|i| sim.particles.pos[i])
        .collect();
    let mut before = walls;
    let key = |v: &DVec3| (v.x.to_bits(), v.y.to_bits(), v.z.to_bits());
    before.sort_by_key(key);
    after.sort_by_key(key);
    assert_eq!(before, after, "wall points must not move");
    for i in 0..sim.particles.len() {
        if sim.particles.kind[i] != Kind::Fluid {
            assert_eq!(
                sim.particles.rho[i], 1000.0,
                "non-fluid density is held at rho0"
            );
        }
    }
    let _ = DVec2::ZERO;
}
