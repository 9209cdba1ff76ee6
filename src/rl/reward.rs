//! The reward of one action and the charge of an episode that ends early.

/// Minus the mean |Z - Z~| over the SPH steps of the interval (so an episode's return is
/// -(intervals) x (4.1)); with no step taken, minus the error where the board stands.
pub fn interval_reward(abs_error_sum: f64, steps: u32, standing_error: f64) -> f64 {
    if steps > 0 {
        -abs_error_sum / steps as f64
    } else {
        -standing_error.abs()
    }
}

/// The charge of an episode cut short (left the domain, capsized, blew up): its exit error
/// for every interval it did not run, as if the board stayed where it ended; otherwise
/// leaving early would be the best way to stop losing reward.
pub fn early_end_penalty(steps_left: u64, control_interval: u32, exit_error: f64) -> f64 {
    -(steps_left as f64 / control_interval as f64) * exit_error.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_return_of_a_held_board_does_not_depend_on_when_it_left() {
        // 10 intervals of 4 steps at a constant error 0.3: the full run and a run that ends
        // after 3 intervals with the penalty return the same.
        let full: f64 = (0..10).map(|_| interval_reward(4.0 * 0.3, 4, 0.0)).sum();
        let short: f64 = (0..3)
            .map(|_| interval_reward(4.0 * 0.3, 4, 0.0))
            .sum::<f64>()
            + early_end_penalty(28, 4, -0.3);
        assert!((full - short).abs() < 1e-12, "{full} {short}");
        assert_eq!(interval_reward(0.0, 0, -0.25), -0.25);
    }
}
