//! Durations as step counts: one rule for the relaxation, the controlled run and the episode.

/// The number of steps of `dt` in `seconds`. If `seconds / dt` lies within a relative 1e-9 of a
/// whole number it is that number, so that the division's rounding (1.5 / 5e-4 =
/// 2999.9999999999995) neither adds nor drops a step; otherwise it is the ceiling, so that the
/// steps cover at least `seconds` (0.05 s at dt = 1.8e-4: 278 steps, the first step at or after
/// 0.05 s). 0 if `seconds` is not > 0; at least 1 if it is.
pub fn steps_for(seconds: f64, dt: f64) -> u64 {
    let ratio = seconds / dt;
    if ratio.is_nan() || ratio <= 0.0 {
        return 0;
    }
    let nearest = ratio.round();
    let steps = if (ratio - nearest).abs() <= 1e-9 * ratio {
        nearest
    } else {
        ratio.ceil()
    };
    steps as u64
}

#[cfg(test)]
mod tests {
    use super::steps_for;

    /// The three rules `steps_for` replaced, as the callers wrote them.
    fn relax_rule(seconds: f64, dt: f64) -> u64 {
        ((seconds / dt) - 1e-9).ceil().max(0.0) as u64
    }
    fn episode_rule(seconds: f64, dt: f64) -> u64 {
        (seconds / dt).round() as u64
    }
    fn python_rule(seconds: f64, dt: f64) -> u64 {
        ((seconds / dt).round() as u64).max(1)
    }

    #[test]
    fn the_rule() {
        assert_eq!(steps_for(1.5, 5e-4), 3000);
        assert_eq!(steps_for(0.05, 1.8e-4), 278); // 277.8: the ceiling
        assert_eq!(steps_for(0.02, 1.8e-4), 112); // 111.1: the ceiling, not the nearest
        assert_eq!(steps_for(3000.0000001 * 5e-4, 5e-4), 3000); // within 1e-9 of 3000
        assert_eq!(steps_for(3000.00001 * 5e-4, 5e-4), 3001);
        assert_eq!(steps_for(1e-12, 5e-4), 1);
        assert_eq!(steps_for(0.0, 5e-4), 0);
        assert_eq!(steps_for(-1.0, 5e-4), 0);
        assert_eq!(steps_for(f64::NAN, 5e-4), 0);
    }

    #[test]
    fn the_relaxations_the_project_runs_keep_their_step_counts() {
        // Release times (and end times of board-less scenes) against the scenes' time steps and
        // the tests' overrides.
        let dts = [5e-4, 1.8e-4, 1.5e-4, 1.2e-4, 7.5e-5, 3.5e-5, 3e-3];
        let times = [1.5, 0.6, 0.05, 0.02, 0.25, 1.0, 3.0, 11.5];
        for dt in dts {
            for t in times {
                assert_eq!(steps_for(t, dt), relax_rule(t, dt), "{t} s at dt = {dt}");
            }
        }
    }

    #[test]
    fn the_controlled_runs_the_project_runs_keep_their_step_counts() {
        // `--duration` and `episode_time` values of the tests, benchmarks and README, and the
        // scenes' own controlled runs (time.end - board.release_time), for the board scenes' dt.
        let durations = [
            10.0,
            11.5 - 1.5,
            2.0,
            0.5,
            0.1,
            0.05,
            5.0 * 20.0 * 5e-4,
            0.02,
            0.015,
            0.01,
            0.005,
        ];
        for t in durations {
            assert_eq!(steps_for(t, 5e-4), episode_rule(t, 5e-4), "{t} s");
            assert_eq!(steps_for(t, 5e-4), python_rule(t, 5e-4), "{t} s");
        }
        // surf_board_2d_stable (dt = 1.8e-4): its 10 s run and the sweep test's episodes.
        for t in [10.0, 11.5 - 1.5, 0.01, 0.005] {
            assert_eq!(steps_for(t, 1.8e-4), episode_rule(t, 1.8e-4), "{t} s");
            assert_eq!(steps_for(t, 1.8e-4), python_rule(t, 1.8e-4), "{t} s");
        }
    }
}
