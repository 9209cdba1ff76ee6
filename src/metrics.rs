//! The paper's positional error: (4.1) per run and its average over the targets (4.2).

/// (4.1): the mean of |Z(m tau) - Z~| over the samples m = 0..=Upsilon of one run.
/// None for an empty trace.
pub fn average_positional_error(z: &[f64], target_z: f64) -> Option<f64> {
    if z.is_empty() {
        return None;
    }
    Some(z.iter().map(|&zm| (zm - target_z).abs()).sum::<f64>() / z.len() as f64)
}

/// (4.2): the mean of the per-target errors (4.1) over the target set.
pub fn mean_over_targets(errors: &[f64]) -> Option<f64> {
    if errors.is_empty() {
        return None;
    }
    Some(errors.iter().sum::<f64>() / errors.len() as f64)
}

/// The paper's target set Z~ of (4.2).
pub const PAPER_TARGETS: [f64; 5] = [-0.6, -0.5, -0.4, -0.3, -0.2];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positional_error_of_a_known_trajectory() {
        // Z(m tau) = Z~ + 0.1 sin(m): |sin| averages over whole periods ~ 2/pi; here a
        // trajectory with an exact answer: alternating +-0.05 around Z~ plus one exact hit.
        let target = -0.3;
        let z = [-0.3, -0.25, -0.35, -0.25, -0.35];
        let e = average_positional_error(&z, target).unwrap();
        assert!((e - 0.04).abs() < 1e-15, "{e}");
        // A linear ramp from Z~ to Z~ + 1 over 1001 samples: mean |error| = 0.5.
        let ramp: Vec<f64> = (0..=1000).map(|m| target + m as f64 / 1000.0).collect();
        assert!((average_positional_error(&ramp, target).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(average_positional_error(&[], target), None);
        assert!((mean_over_targets(&[0.1, 0.2, 0.3, 0.4, 0.5]).unwrap() - 0.3).abs() < 1e-15);
    }
}
