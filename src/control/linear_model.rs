//! The linearised surfer model (2.8) closed by the ODE control, xi = (Z, V, theta):
//! xi_dot = A xi + zeta, solved directly for the paper's Figure 8.

use serde::{Deserialize, Serialize};

use super::error::{finite, invalid, positive, ControlError};
use super::ode_controller::OdeGains;

/// Default mu_0 (the paper never gives it): gravity's slope component alone,
/// g sin(phi) = 9.81 sin(pi/18), i.e. the drag at theta = 0 is taken as zero. With
/// mu_actual = 20 and mu_v = mu_z = 0 the stationary angle is then -mu_0/mu_actual = -0.0852,
/// near the paper's best theta~ = -0.07, and the stationary Z shifts from Z~ by
/// (mu/5)(-0.0852 + 0.07) = -0.003 mu: farther for larger mu, as Figure 8 describes.
pub const DEFAULT_MU_0: f64 = 1.7034886229125867;

/// One RK4 sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearSample {
    pub t: f64,
    pub z: f64,
    pub v: f64,
    pub theta: f64,
}

/// (2.8): Z_dot = V, V_dot = -mu_actual theta - mu_v V - mu_z Z - mu_0,
/// theta_dot = a (Z - Z~) + b V + c (theta - theta~), with gains from the controller's mu,
/// which may differ from mu_actual.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    pub mu_actual: f64,
    pub mu_v: f64,
    pub mu_z: f64,
    pub mu_0: f64,
    pub gains: OdeGains,
    pub target_z: f64,
    pub theta_tilde: f64,
}

/// Samples stored per run are capped so a bad dt cannot exhaust memory.
const MAX_SAMPLES: f64 = 1e8;

impl LinearModel {
    pub fn new(
        mu_actual: f64,
        mu_v: f64,
        mu_z: f64,
        mu_0: f64,
        gains: OdeGains,
        target_z: f64,
        theta_tilde: f64,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            mu_actual: finite("mu_actual", mu_actual)?,
            mu_v: finite("mu_v", mu_v)?,
            mu_z: finite("mu_z", mu_z)?,
            mu_0: finite("mu_0", mu_0)?,
            gains: OdeGains::new(gains.a, gains.b, gains.c)?,
            target_z: finite("target position Z~", target_z)?,
            theta_tilde: finite("target angle theta~", theta_tilde)?,
        })
    }

    /// Figure 8's set-up: mu_actual = 20, Z~ = -0.5, mu_v = mu_z = 0, the paper's gains (2.10)
    /// for the controller's `mu`, mu_0 = [`DEFAULT_MU_0`] and theta~ = -0.07 (the paper does
    /// not state theta~ for Figure 8; -0.07 is its best value, Table 1).
    pub fn figure8(mu: f64) -> Result<Self, ControlError> {
        Self::new(
            20.0,
            0.0,
            0.0,
            DEFAULT_MU_0,
            OdeGains::paper(mu)?,
            -0.5,
            -0.07,
        )
    }

    /// A of (2.8), row-major: [[0, 1, 0], [-mu_z, -mu_v, -mu_actual], [a, b, c]].
    pub fn system_matrix(&self) -> [[f64; 3]; 3] {
        let g = self.gains;
        [
            [0.0, 1.0, 0.0],
            [-self.mu_z, -self.mu_v, -self.mu_actual],
            [g.a, g.b, g.c],
        ]
    }

    /// zeta of (2.8): (0, -mu_0, -a Z~ - c theta~).
    pub fn zeta(&self) -> [f64; 3] {
        let g = self.gains;
        [
            0.0,
            -self.mu_0,
            -g.a * self.target_z - g.c * self.theta_tilde,
        ]
    }

    /// xi_dot = A xi + zeta (2.8).
    pub fn rhs(&self, xi: [f64; 3]) -> [f64; 3] {
        let a = self.system_matrix();
        let z = self.zeta();
        std::array::from_fn(|i| a[i][0] * xi[0] + a[i][1] * xi[1] + a[i][2] * xi[2] + z[i])
    }

    /// The stationary point xi* with A xi* = -zeta. Row 1 gives V* = 0; rows 2 and 3 leave
    /// -mu_z Z - mu_actual theta = mu_0 and a Z + c theta = a Z~ + c theta~, solved by Cramer's
    /// rule. Errors if det A = mu_z c - mu_actual a is zero.
    pub fn stationary_point(&self) -> Result<[f64; 3], ControlError> {
        let g = self.gains;
        let det = self.mu_actual * g.a - self.mu_z * g.c;
        if det == 0.0 || !det.is_finite() {
            return Err(invalid("det A = mu_z c - mu_actual a", "non-zero", -det));
        }
        let rhs3 = g.a * self.target_z + g.c * self.theta_tilde;
        let z = (self.mu_0 * g.c + self.mu_actual * rhs3) / det;
        let theta = (-self.mu_z * rhs3 - g.a * self.mu_0) / det;
        Ok([z, 0.0, theta])
    }

    /// Classical RK4 from xi0 = (Z, V, theta) at t = 0 to `t_end`, with n = ceil(t_end / dt)
    /// equal steps (the step is t_end / n <= dt); returns the n + 1 samples including t = 0.
    pub fn integrate_rk4(
        &self,
        xi0: [f64; 3],
        dt: f64,
        t_end: f64,
    ) -> Result<Vec<LinearSample>, ControlError> {
        for x in xi0 {
            finite("initial state (Z, V, theta)", x)?;
        }
        positive("time step dt", dt)?;
        positive("end time t_end", t_end)?;
        let n = (t_end / dt).ceil();
        if n > MAX_SAMPLES {
            return Err(invalid("number of RK4 steps t_end / dt", "<= 1e8", n));
        }
        let n = n as usize;
        let h = t_end / n as f64;
        let sample = |k: usize, x: [f64; 3]| LinearSample {
            t: k as f64 * h,
            z: x[0],
            v: x[1],
            theta: x[2],
        };
        let mut out = Vec::with_capacity(n + 1);
        let mut x = xi0;
        out.push(sample(0, x));
        let add = |x: [f64; 3], k: [f64; 3], s: f64| -> [f64; 3] {
            std::array::from_fn(|i| x[i] + s * k[i])
        };
        for step in 1..=n {
            let k1 = self.rhs(x);
            let k2 = self.rhs(add(x, k1, 0.5 * h));
            let k3 = self.rhs(add(x, k2, 0.5 * h));
            let k4 = self.rhs(add(x, k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            out.push(sample(step, x));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn eigen(a: [[f64; 3]; 3]) -> Vec<(f64, f64)> {
        let m = Matrix3::from_fn(|i, j| a[i][j]);
        let mut e: Vec<(f64, f64)> = m
            .complex_eigenvalues()
            .iter()
            .map(|c| (c.re, c.im))
            .collect();
        e.sort_by(|x, y| x.0.total_cmp(&y.0));
        e
    }

    fn det3(a: [[f64; 3]; 3]) -> f64 {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    }

    fn matched(poles: [f64; 3], mu: f64) -> LinearModel {
        LinearModel::new(
            mu,
            0.0,
            0.0,
            0.3,
            OdeGains::from_poles(poles, mu).unwrap(),
            -0.5,
            -0.07,
        )
        .unwrap()
    }

    #[test]
    fn paper_gains_give_poles_minus_3_4_5() {
        for mu in [1.0, 5.0, 20.0] {
            let e = eigen(matched([-3.0, -4.0, -5.0], mu).system_matrix());
            for (got, want) in e.iter().zip([-5.0, -4.0, -3.0]) {
                assert!((got.0 - want).abs() < 1e-9 && got.1.abs() < 1e-9, "{e:?}");
            }
        }
    }

    #[test]
    fn from_poles_places_the_chosen_eigenvalues() {
        for (poles, mu) in [
            ([-1.0, -2.5, -7.0], 3.0),
            ([-0.2, -0.3, -9.0], 0.7),
            ([-2.0, -2.0, -6.0], -4.0),
        ] {
            let m = matched(poles, mu);
            let a = m.system_matrix();
            let mut want = poles.to_vec();
            want.sort_by(f64::total_cmp);
            // det(A - l I) vanishes at each pole, and trace / determinant match.
            for &p in &poles {
                let mut s = a;
                (0..3).for_each(|i| s[i][i] -= p);
                assert!(det3(s).abs() < 1e-11, "det(A - {p} I) = {}", det3(s));
            }
            assert!((a[0][0] + a[1][1] + a[2][2] - poles.iter().sum::<f64>()).abs() < 1e-13);
            assert!((det3(a) - poles.iter().product::<f64>()).abs() < 1e-12);
            // Distinct poles: nalgebra's eigenvalues (a double pole is only ~sqrt(eps) exact).
            if poles[0] != poles[1] {
                for (got, w) in eigen(a).iter().zip(&want) {
                    assert!(
                        (got.0 - w).abs() < 1e-9 && got.1.abs() < 1e-9,
                        "{poles:?}: {:?}",
                        eigen(a)
                    );
                }
            }
        }
    }

    /// Routh-Hurwitz for l^3 + 12 l^2 + 47 r l + 60 r (r = mu_actual / mu): 12 * 47 r > 60 r,
    /// so the paper's gains stay stable for every mu > 0; checked for Figure 8's sweep.
    #[test]
    fn mismatched_mu_stays_stable() {
        for mu in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
            let e = eigen(LinearModel::figure8(mu).unwrap().system_matrix());
            assert!(e.iter().all(|l| l.0 < 0.0), "mu {mu}: {e:?}");
        }
    }

    #[test]
    fn rk4_converges_to_the_stationary_point() {
        for mu in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
            let m = LinearModel::figure8(mu).unwrap();
            let xs = m.stationary_point().unwrap();
            let r = m.rhs(xs);
            assert!(r.iter().all(|x| x.abs() < 1e-12), "A xi* + zeta = {r:?}");
            let s = m.integrate_rk4([-0.3, 0.0, -0.07], 1e-3, 60.0).unwrap();
            assert_eq!(s.len(), 60_001);
            let last = s.last().unwrap();
            assert!((last.t - 60.0).abs() < 1e-12);
            let err = (last.z - xs[0])
                .abs()
                .max(last.v.abs())
                .max((last.theta - xs[2]).abs());
            assert!(err < 1e-9, "mu {mu}: {err:e}");
        }
    }

    /// Fourth order: halving the step divides the error at t = 2 (against dt = 1e-4) by ~16.
    #[test]
    fn rk4_is_fourth_order() {
        for mu in [20.0, 2.0] {
            let m = LinearModel::figure8(mu).unwrap();
            let at = |dt: f64| {
                *m.integrate_rk4([-0.3, 0.1, -0.05], dt, 2.0)
                    .unwrap()
                    .last()
                    .unwrap()
            };
            let reference = at(1e-4);
            let err = |dt: f64| {
                let s = at(dt);
                (s.z - reference.z)
                    .abs()
                    .max((s.v - reference.v).abs())
                    .max((s.theta - reference.theta).abs())
            };
            // Below dt = 0.005 the error nears the reference's own and round-off.
            for dt in [0.02, 0.01, 0.005] {
                let ratio = err(dt) / err(dt / 2.0);
                assert!(
                    (15.0..17.5).contains(&ratio),
                    "mu {mu} dt {dt}: ratio {ratio}"
                );
            }
        }
    }

    /// The stationary offset is Z* - Z~ = (mu/5)(theta0 - theta~) / (1 + mu mu_z / (5 mu_actual))
    /// with theta0 = -(mu_z Z~ + mu_0) / mu_actual (from rows 2-3 and a/c = -5/mu). So Z* = Z~
    /// for every mu exactly when mu_0 = -mu_actual theta~ - mu_z Z~, and otherwise for no mu,
    /// mu = mu_actual included; the offset grows with mu (Figure 8: "larger mu shifts the stable
    /// position farther").
    #[test]
    fn stationary_shift_grows_with_mu() {
        let mut last = 0.0;
        for mu in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
            let m = LinearModel::figure8(mu).unwrap();
            let [z, v, th] = m.stationary_point().unwrap();
            assert_eq!(v, 0.0);
            assert!((th + DEFAULT_MU_0 / 20.0).abs() < 1e-15);
            let shift = z - m.target_z;
            assert!((shift - mu / 5.0 * (th - m.theta_tilde)).abs() < 1e-12);
            assert!(
                shift.abs() > last,
                "mu {mu}: |shift| {} <= {last}",
                shift.abs()
            );
            last = shift.abs();
        }
        // mu = mu_actual with a generic mu_0: still shifted.
        let m = LinearModel::figure8(20.0).unwrap();
        assert!((m.stationary_point().unwrap()[0] - m.target_z).abs() > 0.05);
        // mu_0 = -mu_actual theta~ - mu_z Z~: Z* = Z~ for any mu, also with mu_z != 0.
        for mu in [1.0, 20.0, 50.0] {
            let (mu_z, z_t, th_t) = (0.7, -0.5, -0.07);
            let mu_0 = -20.0 * th_t - mu_z * z_t;
            let m = LinearModel::new(
                20.0,
                0.4,
                mu_z,
                mu_0,
                OdeGains::paper(mu).unwrap(),
                z_t,
                th_t,
            )
            .unwrap();
            let xs = m.stationary_point().unwrap();
            assert!(
                (xs[0] - z_t).abs() < 1e-14 && (xs[2] - th_t).abs() < 1e-14,
                "{xs:?}"
            );
        }
        // With mu_z != 0 the closed form above holds too.
        let (mu, mu_z) = (10.0, 0.7);
        let m = LinearModel::new(
            20.0,
            0.0,
            mu_z,
            DEFAULT_MU_0,
            OdeGains::paper(mu).unwrap(),
            -0.5,
            -0.07,
        )
        .unwrap();
        let theta0 = -(mu_z * -0.5 + DEFAULT_MU_0) / 20.0;
        let want = mu / 5.0 * (theta0 + 0.07) / (1.0 + mu * mu_z / (5.0 * 20.0));
        assert!((m.stationary_point().unwrap()[0] + 0.5 - want).abs() < 1e-13);
    }

    #[test]
    fn bad_inputs() {
        let g = OdeGains::paper(5.0).unwrap();
        let e = LinearModel::new(f64::NAN, 0.0, 0.0, 0.0, g, 0.0, 0.0)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "control: mu_actual must be finite, got NaN");
        let m = LinearModel::new(0.0, 0.0, 0.0, 0.0, g, 0.0, 0.0).unwrap();
        assert!(m
            .stationary_point()
            .unwrap_err()
            .to_string()
            .contains("det A"));
        let m = LinearModel::figure8(5.0).unwrap();
        assert!(m
            .integrate_rk4([0.0; 3], 0.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("dt"));
        assert!(m
            .integrate_rk4([0.0; 3], 1e-3, -1.0)
            .unwrap_err()
            .to_string()
            .contains("t_end"));
        assert!(m.integrate_rk4([f64::NAN, 0.0, 0.0], 1e-3, 1.0).is_err());
        assert!(m
            .integrate_rk4([0.0; 3], 1e-12, 1e3)
            .unwrap_err()
            .to_string()
            .contains("RK4 steps"));
        assert!(LinearModel::figure8(0.0).is_err());
    }
}
