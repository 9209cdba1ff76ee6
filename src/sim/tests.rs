//! The step against references: the symmetric pair sums against the directed sums, the lanes
//! and the list builds bit for bit, the f32 sums to f32 rounding.

use super::*;
use crate::dim::Vector;
use crate::dim::{D2, D3};
use crate::particles::Kind;
use crate::rigid::BodyDim;

/// (3.11) and (3.9) summed from each point's side over the directed lists, as before the
/// symmetric pair sums: the reference they must match to rounding.
fn directed_sums<D: BodyDim>(sim: &Simulation<D>) -> (Vec<D::V>, Vec<f64>) {
    let p = &sim.particles;
    let b = sim.body_force(sim.time);
    let visc = sim
        .scheme
        .viscosity
        .as_ref()
        .map(|v| v.state(&p.vel, &p.rho));
    let mut acc = vec![D::V::ZERO; p.len()];
    sim.work
        .lists
        .par_for_each_point(&mut acc, |i, slot, pairs| {
            let (mut sum, mut viscous) = (D::V::ZERO, D::V::ZERO);
            for pair in pairs {
                let j = pair.j;
                sum +=
                    pair.grad * (p.mass[j] * (sim.work.p_over_rho2[i] + sim.work.p_over_rho2[j]));
                if let (Some(v), Kind::Fluid) = (&visc, p.kind[i]) {
                    viscous += v.pair_term(i, &pair, p.mass[j]);
                }
            }
            *slot = match p.kind[i] {
                Kind::Fluid => (b - sum) - viscous,
                Kind::Rigid => -sum,
                _ => D::V::ZERO,
            };
        });
    let mut drho = vec![0.0; p.len()];
    let dynamic = sim.dynamic_boundaries();
    sim.work
        .lists
        .par_for_each_point(&mut drho, |i, slot, pairs| {
            let mut sum = 0.0;
            for pair in pairs {
                let j = pair.j;
                sum += p.mass[j] / p.rho[j] * (p.vel[i] - p.vel[j]).dot(pair.grad);
            }
            *slot = if p.kind[i].has_density_rate(dynamic) {
                p.rho[i] * sum
            } else {
                0.0
            };
        });
    (acc, drho)
}

/// delta-SPH (Fourtakas term) and the Adami extrapolation as pair sums equal their
/// per-point sums over the directed lists, as they were first written, to rounding.
#[test]
fn delta_sph_and_adami_walls_match_their_directed_sums() {
    let robust = ["numerics.profile=\"robust\"".to_string()];
    let cfg = SceneConfig::load_with("hydrostatic_2d", &robust).unwrap();
    let mut sim = Simulation::<D2>::new(cfg).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
    }
    sim.update_neighbours().unwrap();
    let b = sim.body_force(sim.time);
    let (kernel, eos) = (&sim.scheme.kernel, sim.scheme.eos);
    let p = &sim.particles;
    let before = p.rho.clone();
    let mut expected = before.clone();
    sim.work
        .lists
        .par_for_each_point(&mut expected, |i, slot, pairs| {
            if !matches!(p.kind[i], Kind::Wall | Kind::Rigid) {
                return;
            }
            let (mut weight, mut pressure, mut moment) = (0.0, 0.0, glam::DVec2::ZERO);
            for pair in pairs {
                let w = kernel.value(pair.r.length());
                weight += w;
                pressure += eos.pressure(before[pair.j]) * w;
                moment += pair.r * (before[pair.j] * w);
            }
            *slot = if weight > 0.0 {
                eos.density(((pressure + b.dot(moment)) / weight).max(0.0))
            } else {
                eos.rho0
            };
        });
    let mut rho = before.clone();
    let walls = sim.scheme.adami.as_mut().unwrap();
    walls.extrapolate_densities(&sim.work.lists, kernel, &eos, &p.kind, b, &mut rho);
    let mut walls_seen = 0;
    for i in 0..rho.len() {
        let d = (rho[i] - expected[i]).abs();
        assert!(d <= 1e-12 * expected[i], "wall density of {i} off by {d:e}");
        walls_seen += usize::from(p.kind[i] == Kind::Wall && rho[i] != before[i]);
    }
    assert!(walls_seen > 50, "only {walls_seen} wall densities changed");

    let diffusion = sim.scheme.diffusion.as_mut().unwrap();
    let f = &sim.config.fluid;
    let hydrostatic = f.rho0 / (f.speed_of_sound * f.speed_of_sound);
    let (scale, eta2) = (diffusion.scale_for_tests(), 0.01 * f.h * f.h);
    let mut reference = vec![0.0; p.len()];
    sim.work
        .lists
        .par_for_each_point(&mut reference, |i, slot, pairs| {
            if p.kind[i] != Kind::Fluid {
                return;
            }
            let mut sum = 0.0;
            for pair in pairs.filter(|pair| p.kind[pair.j] == Kind::Fluid) {
                let (j, r) = (pair.j, pair.r);
                let dynamic = (before[j] - before[i]) + hydrostatic * b.dot(r);
                sum += dynamic * -r.dot(pair.grad) / (r.length_squared() + eta2)
                    * (p.mass[j] / before[j]);
            }
            *slot = scale * sum;
        });
    let mut drho = vec![0.0; p.len()];
    diffusion.add_rates(&sim.work.lists, &p.kind, &before, &p.mass, b, &mut drho);
    let top = reference.iter().map(|d| d.abs()).fold(0.0, f64::max);
    assert!(top > 0.0);
    for i in 0..drho.len() {
        let d = (drho[i] - reference[i]).abs();
        assert!(
            d <= 1e-11 * top,
            "diffusion of {i} off by {d:e} (largest {top:e})"
        );
    }
}

/// The scene after `steps` steps, its lists built for the state it is in.
fn stepped<D: BodyDim>(scene: &str, overrides: &[String], steps: usize) -> Simulation<D> {
    let cfg = SceneConfig::load_with(scene, overrides).unwrap();
    let mut sim = Simulation::<D>::new(cfg).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim.update_neighbours().unwrap();
    sim
}

fn check_against_directed<D: BodyDim>(scene: &str, overrides: &[String], steps: usize) {
    let mut sim = stepped::<D>(scene, overrides, steps);
    sim.compute_accelerations();
    sim.compute_density_rates(false);
    let (acc, drho) = directed_sums(&sim);
    let acc_scale = acc.iter().map(|a| a.length()).fold(1.0, f64::max);
    let drho_scale = drho.iter().map(|d| d.abs()).fold(1.0, f64::max);
    for i in 0..acc.len() {
        let da = (acc[i] - sim.work.acc[i]).length();
        assert!(da <= 1e-11 * acc_scale, "{scene}: acc of {i} off by {da:e}");
        let dd = (drho[i] - sim.work.drho[i]).abs();
        assert!(
            dd <= 1e-11 * drho_scale,
            "{scene}: drho of {i} off by {dd:e}"
        );
    }
}

/// The four-lane sums (AVX2) are the pair-by-pair sums bit for bit.
#[cfg(target_arch = "x86_64")]
fn check_lanes<D: BodyDim>(scene: &str, overrides: &[String], steps: usize) {
    use crate::fluid::pair_sums::LANES_ENABLED;
    use std::sync::atomic::Ordering::Relaxed;
    struct Restore;
    impl Drop for Restore {
        fn drop(&mut self) {
            LANES_ENABLED.store(true, Relaxed);
        }
    }
    let mut sim = stepped::<D>(scene, overrides, steps);
    let mut sums = |lanes: bool| {
        let _restore = Restore;
        LANES_ENABLED.store(lanes, Relaxed);
        sim.compute_accelerations();
        sim.compute_density_rates(false);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let acc: Vec<f64> = sim.work.acc.iter().flat_map(|a| a.to_vec()).collect();
        (bits(&acc), bits(&sim.work.drho))
    };
    let (by_lanes, by_pairs) = (sums(true), sums(false));
    let nonzero = by_pairs.0.iter().filter(|&&b| b != 0).count();
    assert!(nonzero > 100, "{scene}: only {nonzero} non-zero components");
    assert!(by_lanes.0 == by_pairs.0, "{scene}: accelerations differ");
    assert!(by_lanes.1 == by_pairs.1, "{scene}: density rates differ");
}

#[cfg(target_arch = "x86_64")]
#[test]
fn lanes_match_the_pair_by_pair_sums_bit_for_bit() {
    if !crate::simd::has_avx2() {
        return;
    }
    // The board scenes under the paper's profile (with and without their viscosity).
    let paper = || vec!["numerics.profile=\"paper\"".to_string()];
    let inviscid = [paper(), vec!["numerics.artificial_viscosity=0".into()]].concat();
    check_lanes::<D2>("hydrostatic_2d", &[], 20);
    check_lanes::<D2>("surf_board_2d", &paper(), 20);
    check_lanes::<D2>("surf_board_2d", &inviscid, 20);
    check_lanes::<D3>("surf_board_3d_coarse", &paper(), 5);
    check_lanes::<D3>("dam_break_3d", &[], 5);
    // Adami walls and delta-SPH (the robust profile) on periodic and open scenes.
    let robust = ["numerics.profile=\"robust\"".to_string()];
    check_lanes::<D2>("surf_board_2d", &robust, 20);
    check_lanes::<D2>("hydrostatic_2d", &robust, 20);
    check_lanes::<D3>("dam_break_3d", &robust, 5);
}

/// The list builds (portable, AVX2, AVX-512 where the processor has them) list the same
/// half pairs in the same order with the same factors bit for bit, on periodic and open,
/// 2D and 3D scenes with walls, ghosts and a board.
#[test]
fn every_list_build_lists_the_same_pairs_bit_for_bit() {
    use crate::neighbours::with_widest_build;
    fn check<D: BodyDim>(scene: &str, steps: usize) {
        let mut sim = stepped::<D>(scene, &[], steps);
        let mut entries = |widest: u8, every_group: bool| {
            sim.work.lists.every_group = every_group;
            with_widest_build(widest, || sim.update_neighbours().unwrap());
            sim.work.lists.half_entries()
        };
        let portable = entries(0, false);
        assert!(portable.len() > 1000, "{scene}: {} entries", portable.len());
        for (widest, build) in [(1, "AVX2"), (2, "AVX-512")] {
            for every_group in [false, true] {
                assert!(
                    entries(widest, every_group) == portable,
                    "{scene}: the {build} build (every group: {every_group}) differs"
                );
            }
        }
    }
    check::<D2>("surf_board_2d", 20);
    check::<D2>("hydrostatic_2d", 20);
    check::<D3>("surf_board_3d_coarse", 5);
    check::<D3>("dam_break_3d", 5);
}

/// The symmetric pair sums equal the per-point sums to rounding: periodic seams, walls,
/// ghosts, the board, viscosity and dynamic boundaries, inline and split into tasks.
#[test]
fn symmetric_pair_sums_match_the_directed_sums() {
    check_against_directed::<D2>("hydrostatic_2d", &[], 20);
    check_against_directed::<D2>("surf_board_2d_stable", &[], 20);
    // The paper's terms (the directed sums have no delta-SPH or Adami walls): the board scenes
    // under the paper's profile.
    let paper = "numerics.profile=\"paper\"".to_string();
    check_against_directed::<D2>(
        "surf_board_2d",
        &[paper.clone(), "numerics.reorder=false".into()],
        20,
    );
    check_against_directed::<D3>("surf_board_3d_coarse", &[paper], 5);
    check_against_directed::<D3>("dam_break_3d", &[], 5);
}

/// delta-SPH summed with (3.9) in one pass gives the rates of the two passes one after the
/// other, bit for bit (2D and 3D, on the half step's velocities as the staggered update takes
/// them).
#[test]
fn density_rates_in_one_pass_are_the_two_passes_bit_for_bit() {
    fn check<D: BodyDim>(scene: &str) {
        let overrides = ["numerics.density_diffusion=0.1".to_string()];
        let mut sim = stepped::<D>(scene, &overrides, 5);
        sim.compute_density_rates(true);
        let fused = sim.work.drho.clone();
        let p = &sim.particles;
        let mut two = vec![0.0; p.len()];
        crate::fluid::continuity::density_rates(
            &sim.work.lists,
            &p.kind,
            &p.vel_half,
            &p.rho,
            &p.mass,
            sim.settings.dynamic_boundaries,
            &mut crate::fluid::pair_sums::SumWindows::default(),
            &mut two,
        );
        let b = sim.scheme.body_force(sim.time);
        let diffusion = sim.scheme.diffusion.as_mut().unwrap();
        diffusion.add_rates(&sim.work.lists, &p.kind, &p.rho, &p.mass, b, &mut two);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(bits(&fused) == bits(&two), "{scene}: the one pass differs");
        assert!(fused.iter().any(|&x| x != 0.0));
    }
    check::<D2>("dam_break_2d");
    check::<D3>("dam_break_3d");
}
