//! The sheet-wave scene (issue 13) carries its inflow over the crest; the paper's flow carries
//! only part of it.

mod common;

use common::scene;
use surf_env::{Kind, Simulation, D2};

/// Where the bottom wall ends: the crest of both 2D scenes (scenes/*_2d.toml, `[[walls]]`).
const CREST_Z: f64 = 0.56;
/// The strip downstream of the crest through which the flux is measured.
const STRIP: (f64, f64) = (0.60, 0.76);

/// Mass flux per unit width (kg/(m s)) through the strip downstream of the crest: the sum of
/// m w over its fluid points over the strip's length, averaged over `samples` steps after
/// `settle` seconds, with the board held where it starts (the test is about the flow).
fn downstream_flux(name: &str, settle: f64, samples: usize) -> f64 {
    let mut sim = Simulation::<D2>::new(scene(name, &["board.release_time=100.0"])).unwrap();
    sim.run_until(settle, |_| Ok(())).unwrap();
    let mut sum = 0.0;
    for _ in 0..samples {
        sim.step().unwrap();
        let p = &sim.particles;
        sum += (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid && (STRIP.0..STRIP.1).contains(&p.pos[i].y))
            .map(|i| p.mass[i] * p.vel[i].y)
            .sum::<f64>()
            / (STRIP.1 - STRIP.0);
    }
    sum / samples as f64
}

#[test]
fn the_sheet_wave_carries_its_inflow_over_the_crest_and_the_papers_flow_does_not() {
    assert!(STRIP.0 > CREST_Z);
    // Inflow flux rho0 V d: 1000 x 3.5 x 0.18 (sheet) and 1000 x 2.5 x 0.18 (the paper's).
    let (sheet_in, paper_in) = (630.0, 450.0);
    // By t = 2 s the water that started past the crest has run off and the paper's flow has
    // piled up on the slope (fluid mass 305 -> 395 kg/m; steady, 414, from 3 s): what crosses
    // the strip came up the slope. Measured on this build: sheet 558 (89 %; 86-93 % over
    // t = 1-8 s), the paper's 303 (67 %; 66-72 %).
    let sheet = downstream_flux("sheet_wave_2d", 2.0, 400);
    let paper = downstream_flux("surf_board_2d", 2.0, 400);
    eprintln!(
        "downstream flux: sheet {sheet:.1} of {sheet_in}, paper {paper:.1} of {paper_in} kg/(m s)"
    );
    assert!(
        sheet > 0.8 * sheet_in,
        "the sheet wave must carry its inflow over the crest: {sheet:.1} kg/(m s) of {sheet_in}"
    );
    assert!(
        paper < 0.8 * paper_in,
        "the paper's flow piles up on the slope and passes part of its inflow: {paper:.1} kg/(m s) of {paper_in}"
    );
}
