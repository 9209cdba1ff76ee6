//! The sheet-wave scene (issue 13) carries its inflow over the crest; the paper's flow carries
//! only part of it.

mod common;

use common::scene;
use surf_env::scene::crest_estimate;
use surf_env::{Kind, Simulation, D2};

/// The strip through which the flux is measured, in metres past the crest.
const STRIP_PAST_CREST: (f64, f64) = (0.04, 0.20);

/// The inflow's mass flux per unit width rho0 V d (kg/(m s)), and the flux through the strip
/// past the crest: the sum of m w over its fluid points over the strip's length, averaged over
/// `samples` steps after `settle` seconds, with the board held where it starts (the test is
/// about the flow). The crest is where the bed under the inflow ends (`crest_estimate`).
fn inflow_and_downstream_flux(name: &str, settle: f64, samples: usize) -> (f64, f64) {
    let config = scene(name, &["board.release_time=100.0"]);
    let bed = crest_estimate(&config).expect("a scene with an inflow up a bed");
    let inflow = config.fluid.rho0 * bed.speed * bed.depth;
    let crest = config.inflows[0].min[1] + bed.climb_length; // the flow axis of a 2D yz scene
    let strip = (crest + STRIP_PAST_CREST.0, crest + STRIP_PAST_CREST.1);
    let mut sim = Simulation::<D2>::new(config).unwrap();
    sim.run_until(settle, |_| Ok(())).unwrap();
    let mut sum = 0.0;
    for _ in 0..samples {
        sim.step().unwrap();
        let p = &sim.particles;
        sum += (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid && (strip.0..strip.1).contains(&p.pos[i].y))
            .map(|i| p.mass[i] * p.vel[i].y)
            .sum::<f64>()
            / (strip.1 - strip.0);
    }
    (inflow, sum / samples as f64)
}

#[test]
fn the_sheet_wave_carries_its_inflow_over_the_crest_and_the_papers_flow_does_not() {
    // By t = 2 s the water that started past the crest has run off and the paper's flow has
    // piled up on the slope (fluid mass 305 -> 395 kg/m; steady, 414, from 3 s): what crosses
    // the strip came up the slope. Measured on this build: sheet 558 of 630 (89 %; 86-93 %
    // over t = 1-8 s), the paper's 302 of 450 (67 %; 66-72 %).
    let (sheet_in, sheet) = inflow_and_downstream_flux("sheet_wave_2d", 2.0, 400);
    let (paper_in, paper) = inflow_and_downstream_flux("surf_board_2d", 2.0, 400);
    eprintln!(
        "downstream flux: sheet {sheet:.1} of {sheet_in:.1}, paper {paper:.1} of {paper_in:.1} kg/(m s)"
    );
    assert!(
        sheet > 0.8 * sheet_in,
        "the sheet wave must carry its inflow over the crest: {sheet:.1} kg/(m s) of {sheet_in:.1}"
    );
    assert!(
        paper < 0.8 * paper_in,
        "the paper's flow piles up on the slope and passes part of its inflow: {paper:.1} kg/(m s) of {paper_in:.1}"
    );
}
