//! Regular lattices of spacing dx filling boxes: the paper initialises every point on a grid.

/// How many points of [`lattice_points`] fit along each axis.
fn lattice_counts(min: &[f64], max: &[f64], dx: f64) -> Vec<usize> {
    (0..min.len())
        .map(|a| (((max[a] - min[a]) / dx) + 1e-9).floor().max(0.0) as usize)
        .collect()
}

/// The number of [`lattice_points`], without making them.
pub fn lattice_count(min: &[f64], max: &[f64], dx: f64) -> usize {
    lattice_counts(min, max, dx).iter().product()
}

/// Cell-centred lattice points of spacing `dx` in the box [min, max]: min + (k + 1/2) dx along
/// each axis, as many as fit (a box a whole number of spacings wide is filled exactly).
pub fn lattice_points(min: &[f64], max: &[f64], dx: f64) -> Vec<Vec<f64>> {
    let n = min.len();
    let counts = lattice_counts(min, max, dx);
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    let mut idx = vec![0usize; n];
    if total == 0 {
        return out;
    }
    loop {
        out.push(
            (0..n)
                .map(|a| min[a] + (idx[a] as f64 + 0.5) * dx)
                .collect(),
        );
        // Odometer over the axes, last axis fastest.
        let mut a = n;
        loop {
            if a == 0 {
                return out;
            }
            a -= 1;
            idx[a] += 1;
            if idx[a] < counts[a] {
                break;
            }
            idx[a] = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{lattice_count, lattice_points};

    #[test]
    fn the_count_is_the_number_of_points() {
        let boxes: [(&[f64], &[f64], f64); 5] = [
            (&[-0.5, -0.3, -0.8], &[0.5, -0.12, 0.8], 0.02),
            (&[-0.3, -0.8], &[-0.12, 0.8], 0.013),
            (&[0.0, 0.0], &[0.0, 1.0], 0.1),
            (&[0.0, 0.0], &[0.05, 1.0], 0.1),
            (&[1.0], &[0.0], 0.1),
        ];
        for (min, max, dx) in boxes {
            assert_eq!(
                lattice_count(min, max, dx),
                lattice_points(min, max, dx).len()
            );
        }
    }

    #[test]
    fn paper_fluid_block_has_36000_points() {
        let pts = lattice_points(&[-0.5, -0.3, -0.8], &[0.5, -0.12, 0.8], 0.02);
        assert_eq!(pts.len(), 50 * 9 * 80);
        assert!((pts[0][0] + 0.49).abs() < 1e-12);
    }
}
