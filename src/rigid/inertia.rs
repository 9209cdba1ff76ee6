//! Mass, centre of mass and inertia of a body given as points on a regular lattice
//! (paper Section 3.4, (3.20)-(3.21)).

use glam::{DMat2, DMat3, DVec2, DVec3};
use nalgebra::{Matrix3, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::error::{invalid, positive, RigidError};
use super::rotation::MassProperties;
use crate::dim::Vector;

/// Inertia of a 3D lattice body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeInertia3 {
    pub n_points: usize,
    /// M = rho_b N_b h^3.
    pub mass: f64,
    /// Centre of mass X(0): the mean of the points (uniform density).
    pub com: DVec3,
    /// (3.20): the inertia tensor about the centre of mass, world axes.
    pub j_check: DMat3,
    /// Principal moments (J_1, J_2, J_3), the diagonal of J in (3.21).
    pub j_principal: DVec3,
    /// R(0) = Lambda (3.21): columns are the principal axes in world coordinates, det = +1.
    pub r0: DMat3,
    /// Body-frame coordinates r_hat_k = R(0)^T (r_k - X) of each point, in input order.
    pub r_hat: Vec<DVec3>,
}

/// Inertia of a 2D lattice body in the y-z plane, per unit width in x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeInertia2 {
    pub n_points: usize,
    /// M = rho_b N_b h^2 (per unit width).
    pub mass: f64,
    /// Centre of mass (y, z).
    pub com: DVec2,
    /// J = rho_b sum (y^2 + z^2) h^2 about the centre of mass, for rotation about +x (3.20).
    pub j: f64,
    /// Body-frame coordinates r_hat_k = r_k - X. In 2D the body frame starts aligned with the
    /// world (R(0) = I): J is a scalar, so no principal frame is needed for the dynamics.
    pub r_hat: Vec<DVec2>,
    /// In-plane principal axis of the points closest to world z, oriented to +z (unit, y-z).
    pub long_axis: DVec2,
}

/// Checks the input and returns the number of points, the mass rho_b N_b `cell` (`cell` = h^n,
/// the volume of a point) and the centre of mass (the mean of the points: uniform density).
fn lattice_mass<V: Vector>(
    points: &[V],
    h: f64,
    rho_b: f64,
    cell: f64,
) -> Result<(usize, f64, V), RigidError> {
    if points.is_empty() {
        return Err(invalid("point list", "non-empty", "0 points"));
    }
    positive("point spacing", h)?;
    positive("body density rho_b", rho_b)?;
    if let Some((i, p)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(invalid(
            "point position",
            "finite",
            format!("{p} at index {i}"),
        ));
    }
    let n = points.len();
    let mass = rho_b * n as f64 * cell;
    let com = points.iter().fold(V::ZERO, |s, p| s + *p) / n as f64;
    Ok((n, mass, com))
}

/// The principal axis closest to world z in R, as a body-frame unit vector oriented so that its
/// world image points to +z.
pub(crate) fn long_axis_of(r: DMat3) -> DVec3 {
    let k = (0..3)
        .max_by(|&a, &b| r.col(a).z.abs().total_cmp(&r.col(b).z.abs()))
        .unwrap_or(2);
    let mut e = DVec3::ZERO;
    e[k] = if r.col(k).z < 0.0 { -1.0 } else { 1.0 };
    e
}

impl LatticeInertia3 {
    /// The body at X(0) = centre of mass, R(0) = Lambda, with the long axis of [`long_axis_of`].
    pub fn mass_properties(&self) -> MassProperties<DMat3> {
        MassProperties {
            mass: self.mass,
            inertia: self.j_principal,
            centre: self.com,
            rotation: self.r0,
            long_axis: long_axis_of(self.r0),
        }
    }
}

impl LatticeInertia2 {
    /// The body at X(0) = centre of mass, R(0) = I, with the lattice's in-plane long axis.
    pub fn mass_properties(&self) -> MassProperties<DMat2> {
        MassProperties {
            mass: self.mass,
            inertia: self.j,
            centre: self.com,
            rotation: DMat2::IDENTITY,
            long_axis: self.long_axis,
        }
    }
}

/// Two principal moments closer than this, relative to the largest, count as equal: a lattice
/// square or cube has them equal to round-off, distinct boxes differ by far more.
const EQUAL_MOMENTS: f64 = 1e-9;

/// Where principal moments are equal every axis of their eigenspace is principal, and the
/// eigensolver returns an arbitrary basis of it (a cube's frame, and so its angle, would be
/// random). Such a basis is replaced by the world (lattice) axes: all three for three equal
/// moments; for two, the world axes other than the one nearest the distinct axis, projected
/// onto the plane normal to it.
fn align_equal_moments(vals: [f64; 3], vecs: &mut [DVec3; 3]) {
    let tol = EQUAL_MOMENTS * vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let equal = |a: usize, b: usize| (vals[a] - vals[b]).abs() <= tol;
    if equal(0, 1) && equal(1, 2) {
        *vecs = [DVec3::X, DVec3::Y, DVec3::Z];
        return;
    }
    let Some((i, j, lone)) = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
        .into_iter()
        .find(|&(a, b, _)| equal(a, b))
    else {
        return;
    };
    let v = vecs[lone].normalize();
    let nearest = (0..3)
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(2);
    let first = (0..3).find(|&a| a != nearest).unwrap_or(0);
    let mut e = DVec3::ZERO;
    e[first] = 1.0;
    let u = (e - v * v[first]).normalize();
    vecs[i] = u;
    vecs[j] = v.cross(u);
}

/// Builds the inertia of a 3D body from its lattice points (world frame, spacing `h`,
/// density `rho_b`).
///
/// Principal axes are ordered so that axis k is the eigenvector closest to world axis k (the
/// permutation maximising sum_k |Lambda_kk|), each column signed so that Lambda_kk >= 0, then
/// made right-handed by flipping the column with the smallest |Lambda_kk| if det < 0. For an
/// axis-aligned box R(0) is (to round-off) the identity and J = (J_xx, J_yy, J_zz); the moments
/// are therefore NOT sorted by size.
pub fn lattice_inertia3(
    points: &[DVec3],
    h: f64,
    rho_b: f64,
) -> Result<LatticeInertia3, RigidError> {
    let dx = h * h * h;
    let (n, mass, com) = lattice_mass(points, h, rho_b, dx)?;

    // (3.20), coordinates relative to the centre of mass.
    let (mut sxx, mut syy, mut szz, mut sxy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let d = *p - com;
        sxx += d.x * d.x;
        syy += d.y * d.y;
        szz += d.z * d.z;
        sxy += d.x * d.y;
        sxz += d.x * d.z;
        syz += d.y * d.z;
    }
    let s = rho_b * dx;
    let jxx = s * (syy + szz);
    let jyy = s * (sxx + szz);
    let jzz = s * (sxx + syy);
    let jxy = -s * sxy;
    let jxz = -s * sxz;
    let jyz = -s * syz;
    let j_check = DMat3::from_cols(
        DVec3::new(jxx, jxy, jxz),
        DVec3::new(jxy, jyy, jyz),
        DVec3::new(jxz, jyz, jzz),
    );

    // (3.21): J_check = Lambda J Lambda^{-1}.
    let m = Matrix3::new(jxx, jxy, jxz, jxy, jyy, jyz, jxz, jyz, jzz);
    let eig = SymmetricEigen::try_new(m, f64::EPSILON, 10_000).ok_or_else(|| {
        RigidError::Numerical("inertia eigendecomposition did not converge".into())
    })?;
    let vals = [eig.eigenvalues[0], eig.eigenvalues[1], eig.eigenvalues[2]];
    let mut vecs: [DVec3; 3] = std::array::from_fn(|c| {
        DVec3::new(
            eig.eigenvectors[(0, c)],
            eig.eigenvectors[(1, c)],
            eig.eigenvectors[(2, c)],
        )
    });
    align_equal_moments(vals, &mut vecs);

    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let score = |p: &[usize; 3]| (0..3).map(|k| vecs[p[k]][k].abs()).sum::<f64>();
    let mut best = PERMS[0];
    for p in &PERMS[1..] {
        if score(p) > score(&best) {
            best = *p;
        }
    }
    let mut cols: [DVec3; 3] = std::array::from_fn(|k| {
        let v = vecs[best[k]].normalize();
        if v[k] < 0.0 {
            -v
        } else {
            v
        }
    });
    let j_principal = DVec3::new(vals[best[0]], vals[best[1]], vals[best[2]]);
    if DMat3::from_cols(cols[0], cols[1], cols[2]).determinant() < 0.0 {
        let k = (0..3)
            .min_by(|&a, &b| cols[a][a].abs().total_cmp(&cols[b][b].abs()))
            .unwrap_or(2);
        cols[k] = -cols[k];
    }
    let r0 = DMat3::from_cols(cols[0], cols[1], cols[2]);
    // Round-off can leave a zero moment (points on a line) slightly positive.
    if !j_principal.is_finite() || j_principal.min_element() <= 1e-12 * j_principal.max_element() {
        return Err(RigidError::Numerical(format!(
            "principal moments must be > 0 (a body needs points off every axis), got {j_principal}"
        )));
    }
    let r0t = r0.transpose();
    let r_hat = points.iter().map(|p| r0t * (*p - com)).collect();
    Ok(LatticeInertia3 {
        n_points: n,
        mass,
        com,
        j_check,
        j_principal,
        r0,
        r_hat,
    })
}

/// Builds the per-unit-width inertia of a 2D body from its lattice points (y, z).
pub fn lattice_inertia2(
    points: &[DVec2],
    h: f64,
    rho_b: f64,
) -> Result<LatticeInertia2, RigidError> {
    let dx = h * h;
    let (n, mass, com) = lattice_mass(points, h, rho_b, dx)?;
    let (mut syy, mut szz, mut syz) = (0.0, 0.0, 0.0);
    for p in points {
        let d = *p - com;
        syy += d.x * d.x;
        szz += d.y * d.y;
        syz += d.x * d.y;
    }
    // (3.20) J_11 with x_1 = 0 across the slice.
    let j = rho_b * (syy + szz) * dx;
    if !j.is_finite() || j <= 0.0 {
        return Err(RigidError::Numerical(format!(
            "moment of inertia must be > 0 (needs more than one distinct point), got {j}"
        )));
    }
    // The in-plane principal axes of (3.20) are those of the second-moment matrix
    // [[syy, syz], [syz, szz]]; alpha is the major axis' angle from +y. Equal moments (a
    // square): every axis is principal and atan2 of round-off would pick one at random, so the
    // lattice axes are taken.
    let spread = (syy - szz).hypot(2.0 * syz);
    let alpha = if spread <= EQUAL_MOMENTS * (syy + szz) {
        0.0
    } else {
        0.5 * (2.0 * syz).atan2(syy - szz)
    };
    let major = DVec2::new(alpha.cos(), alpha.sin());
    let minor = major.perp();
    let axis = if major.y.abs() >= minor.y.abs() {
        major
    } else {
        minor
    };
    let long_axis = if axis.y < 0.0 { -axis } else { axis };
    let r_hat = points.iter().map(|p| *p - com).collect();
    Ok(LatticeInertia2 {
        n_points: n,
        mass,
        com,
        j,
        r_hat,
        long_axis,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Centred lattice box with `n` points per axis and spacing h, offset by `c`.
    pub(crate) fn box3(n: [usize; 3], h: f64, c: DVec3) -> Vec<DVec3> {
        let mut v = Vec::new();
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    let p = DVec3::new(
                        (i as f64 - (n[0] as f64 - 1.0) / 2.0) * h,
                        (j as f64 - (n[1] as f64 - 1.0) / 2.0) * h,
                        (k as f64 - (n[2] as f64 - 1.0) / 2.0) * h,
                    );
                    v.push(p + c);
                }
            }
        }
        v
    }

    /// sum over a centred 1D lattice of n points of x^2 = h^2 n (n^2 - 1) / 12.
    fn s1(n: usize, h: f64) -> f64 {
        let n = n as f64;
        h * h * n * (n * n - 1.0) / 12.0
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn lattice_box_inertia_matches_discrete_sum_formula() {
        let (h, rho) = (0.02, 100.0);
        let n = [10, 3, 40];
        let pts = box3(n, h, DVec3::new(0.0, -0.04, -0.27));
        let li = lattice_inertia3(&pts, h, rho).unwrap();
        let dx = h * h * h;
        let (nx, ny, nz) = (n[0] as f64, n[1] as f64, n[2] as f64);
        let (sx, sy, sz) = (
            s1(n[0], h) * ny * nz,
            s1(n[1], h) * nx * nz,
            s1(n[2], h) * nx * ny,
        );
        let expect = DVec3::new(
            rho * dx * (sy + sz),
            rho * dx * (sx + sz),
            rho * dx * (sx + sy),
        );
        assert_eq!(li.n_points, 1200);
        assert!(rel(li.mass, 0.96) < 1e-14, "mass {}", li.mass);
        assert!((li.com - DVec3::new(0.0, -0.04, -0.27)).abs().max_element() < 1e-15);
        for k in 0..3 {
            assert!(
                rel(li.j_principal[k], expect[k]) < 1e-12,
                "J{k} {} vs {}",
                li.j_principal[k],
                expect[k]
            );
        }
        // Off-diagonals vanish by symmetry (round-off only).
        let jc = li.j_check;
        assert!(
            jc.col(0).y.abs() < 1e-15 && jc.col(0).z.abs() < 1e-15 && jc.col(1).z.abs() < 1e-15
        );
        assert!((li.r0.determinant() - 1.0).abs() < 1e-14);
        assert!((li.r0 - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-12));
        for (p, rh) in pts.iter().zip(&li.r_hat) {
            assert!((li.r0 * *rh + li.com - *p).abs().max_element() < 1e-15);
        }
    }

    #[test]
    fn rotated_lattice_gives_rotated_principal_frame() {
        let (h, rho) = (0.02, 100.0);
        let q = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.3);
        let c = DVec3::new(0.1, 0.2, -0.3);
        let pts: Vec<DVec3> = box3([10, 3, 40], h, DVec3::ZERO)
            .iter()
            .map(|p| q * *p + c)
            .collect();
        let aligned = lattice_inertia3(&box3([10, 3, 40], h, DVec3::ZERO), h, rho).unwrap();
        let li = lattice_inertia3(&pts, h, rho).unwrap();
        assert!((li.r0.determinant() - 1.0).abs() < 1e-12);
        assert!((li.r0.transpose() * li.r0 - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-13));
        for k in 0..3 {
            assert!(rel(li.j_principal[k], aligned.j_principal[k]) < 1e-12);
            // Each principal axis is the rotated box axis (possibly sign-flipped).
            assert!((li.r0.col(k).dot(q.col(k)).abs() - 1.0).abs() < 1e-12);
        }
        // J_check = Lambda J Lambda^T.
        let back = li.r0 * DMat3::from_diagonal(li.j_principal) * li.r0.transpose();
        assert!((back - li.j_check).abs_diff_eq(DMat3::ZERO, 1e-14));
    }

    /// The paper's board in the y-z slice: 3 x 40 points at h = 0.02 (0.06 x 0.8).
    pub(crate) fn slice_board() -> Vec<DVec2> {
        let h = 0.02;
        let mut pts = Vec::new();
        for j in 0..3 {
            for k in 0..40 {
                pts.push(DVec2::new(
                    (j as f64 - 1.0) * h - 0.04,
                    (k as f64 - 19.5) * h - 0.27,
                ));
            }
        }
        pts
    }

    #[test]
    fn lattice_2d_inertia() {
        let (h, rho) = (0.02, 100.0);
        let pts = slice_board();
        let li = lattice_inertia2(&pts, h, rho).unwrap();
        let expect = rho * h * h * (s1(3, h) * 40.0 + s1(40, h) * 3.0);
        assert!(rel(li.j, expect) < 1e-12);
        assert!(rel(li.mass, rho * 120.0 * h * h) < 1e-14);
        assert!((li.long_axis - DVec2::new(0.0, 1.0)).length() < 1e-12);
    }

    /// A square in the y-z slice: its principal axes are not unique.
    fn square2(n: usize, h: f64, c: DVec2) -> Vec<DVec2> {
        let mid = (n as f64 - 1.0) / 2.0;
        (0..n * n)
            .map(|k| DVec2::new((k / n) as f64 - mid, (k % n) as f64 - mid) * h + c)
            .collect()
    }

    #[test]
    fn a_square_gets_the_lattice_axes_as_its_frame() {
        let li =
            lattice_inertia2(&square2(10, 0.01, DVec2::new(0.23, -0.17)), 0.01, 500.0).unwrap();
        assert_eq!(li.long_axis, DVec2::new(0.0, 1.0));
    }

    #[test]
    fn a_cube_and_a_square_bar_get_the_lattice_axes_as_their_frame() {
        let c = DVec3::new(0.1, -0.23, 0.37);
        let cube = lattice_inertia3(&box3([6, 6, 6], 0.02, c), 0.02, 500.0).unwrap();
        assert_eq!(cube.r0, DMat3::IDENTITY);
        for n in [[4, 4, 12], [4, 12, 4], [12, 4, 4]] {
            let bar = lattice_inertia3(&box3(n, 0.02, c), 0.02, 500.0).unwrap();
            assert!(
                (bar.r0 - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-14),
                "{n:?}: {}",
                bar.r0
            );
        }
    }

    #[test]
    fn bad_inputs_name_the_parameter() {
        let p = vec![DVec3::ZERO, DVec3::ONE];
        let e = lattice_inertia3(&[], 0.02, 100.0).unwrap_err().to_string();
        assert!(e.contains("point list"), "{e}");
        let e = lattice_inertia3(&p, -1.0, 100.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "rigid body: point spacing must be finite and > 0, got -1"
        );
        let e = lattice_inertia3(&p, 0.0, 100.0).unwrap_err().to_string();
        assert!(e.contains("point spacing"), "{e}");
        let e = lattice_inertia3(&p, f64::NAN, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("point spacing") && e.contains("NaN"), "{e}");
        let e = lattice_inertia3(&p, 0.02, 0.0).unwrap_err().to_string();
        assert!(e.contains("rho_b"), "{e}");
        let e = lattice_inertia3(&p, 0.02, f64::INFINITY)
            .unwrap_err()
            .to_string();
        assert!(e.contains("rho_b"), "{e}");
        let e = lattice_inertia3(&[DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0)], 0.02, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("point position") && e.contains("index 1"), "{e}");
        // Collinear points: a zero principal moment.
        let e = lattice_inertia3(&p, 0.02, 100.0).unwrap_err().to_string();
        assert!(e.contains("principal moments"), "{e}");
        let e = lattice_inertia2(&[], 0.02, 100.0).unwrap_err().to_string();
        assert!(e.contains("point list"), "{e}");
        let e = lattice_inertia2(&[DVec2::ZERO], 0.02, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("moment of inertia"), "{e}");
        let e = lattice_inertia2(&[DVec2::ZERO, DVec2::ONE], -0.5, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("point spacing"), "{e}");
        let e = lattice_inertia2(&[DVec2::ZERO, DVec2::new(0.0, f64::INFINITY)], 0.02, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("point position"), "{e}");
    }
}
