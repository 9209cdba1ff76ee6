//! Regular lattices of spacing dx filling boxes: the paper initialises every point on a grid.

/// Cell-centred lattice points of spacing `dx` in the box [min, max]: min + (k + 1/2) dx along
/// each axis, as many as fit (a box a whole number of spacings wide is filled exactly).
pub fn lattice_points(min: &[f64], max: &[f64], dx: f64) -> Vec<Vec<f64>> {
    let n = min.len();
    let counts: Vec<usize> = (0..n)
        .map(|a| (((max[a] - min[a]) / dx) + 1e-9).floor().max(0.0) as usize)
        .collect();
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
    use super::lattice_points;

    #[test]
    fn paper_fluid_block_has_36000_points() {
        let pts = lattice_points(&[-0.5, -0.3, -0.8], &[0.5, -0.12, 0.8], 0.02);
        assert_eq!(pts.len(), 50 * 9 * 80);
        assert!((pts[0][0] + 0.49).abs() < 1e-12);
    }
}
