//! Monaghan's elliptical drop (J. J. Monaghan, "Simulating free surface flows with SPH",
//! J. Comput. Phys. 110 (1994) 399-406): a circle of radius R with u = -A0 x, v = A0 y and no
//! gravity stretches into an ellipse; its semi-axes against the incompressible solution.
//!
//! The exact solution keeps the flow linear, u = -A(t) x, v = A(t) y (divergence-free). Euler's
//! equations then give Du/Dt = (A^2 - A') x = -p_x / rho and Dv/Dt = (A^2 + A') y = -p_y / rho,
//! so p / rho = P0 - (A^2 - A') x^2 / 2 - (A^2 + A') y^2 / 2. The material ellipse
//! x^2/a^2 + y^2/b^2 = 1 (da/dt = -A a, db/dt = A b, so a b = R^2) is the free surface p = 0
//! only if (A^2 - A') a^2 = (A^2 + A') b^2 = 2 P0, that is
//!
//!   dA/dt = A^2 (a^2 - b^2) / (a^2 + b^2),   da/dt = -A a,   db/dt = A b,   A(0) = A0,
//!
//! with a(0) = b(0) = R. With R = 1 and b = 1/a this is PySPH's `elliptical_drop.py`,
//! dA/dt = A^2 (a^4 - 1) / (a^4 + 1). Classic case: A0 = 100 /s, R = 1 m, t = 0.0076 s, where
//! a = 0.5143 m and b = 1.9445 m.

use crate::dim::{Vector, D2};
use crate::error::Result;
use crate::particles::Kind;
use crate::sim::Simulation;

/// The semi-axes along x and y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SemiAxes {
    pub a: f64,
    pub b: f64,
}

impl SemiAxes {
    /// The larger of the two relative errors against `exact`.
    pub fn relative_error(&self, exact: SemiAxes) -> f64 {
        ((self.a - exact.a) / exact.a)
            .abs()
            .max(((self.b - exact.b) / exact.b).abs())
    }
}

/// The incompressible drop's semi-axes at time `t`: the ODE above by classical Runge-Kutta in
/// steps of at most 1e-7 s (A0 t stays below 1 in the classic case, so this is exact to
/// round-off for every purpose here).
pub fn exact_semi_axes(a0: f64, radius: f64, t: f64) -> SemiAxes {
    let rhs = |[rate, a, b]: [f64; 3]| {
        let (a2, b2) = (a * a, b * b);
        [rate * rate * (a2 - b2) / (a2 + b2), -rate * a, rate * b]
    };
    let steps = (t / 1e-7).ceil().max(1.0) as usize;
    let dt = t / steps as f64;
    let mut y = [a0, radius, radius];
    let add = |y: [f64; 3], k: [f64; 3], s: f64| std::array::from_fn(|i| y[i] + s * k[i]);
    for _ in 0..steps {
        let k1 = rhs(y);
        let k2 = rhs(add(y, k1, 0.5 * dt));
        let k3 = rhs(add(y, k2, 0.5 * dt));
        let k4 = rhs(add(y, k3, dt));
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    SemiAxes { a: y[1], b: y[2] }
}

/// Half the extent of the fluid points along x and along y: (max - min) / 2.
pub fn half_extents(sim: &Simulation<D2>) -> SemiAxes {
    let p = &sim.particles;
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
        for k in 0..2 {
            lo[k] = lo[k].min(p.pos[i].comp(k));
            hi[k] = hi[k].max(p.pos[i].comp(k));
        }
    }
    SemiAxes {
        a: 0.5 * (hi[0] - lo[0]),
        b: 0.5 * (hi[1] - lo[1]),
    }
}

/// The drop at the end of a run against the exact solution.
#[derive(Clone, Copy, Debug)]
pub struct DropResult {
    pub time: f64,
    pub measured: SemiAxes,
    pub exact: SemiAxes,
}

/// Runs the drop `sim` (a circle of `radius` centred at the origin, initial rate `a0`) to `end`
/// and measures its semi-axes.
///
/// The semi-axis a is R e_x(t) / e_x(0), e_x the half extent of the points along x (b alike):
/// the outermost points start up to half a spacing inside the circle, and this ratio is exact
/// when the points move by the exact (affine) flow, where "max + half a spacing" would add an
/// unstretched half spacing (0.7 % of b at t = 0.0076 s and R / 40).
pub fn run(sim: &mut Simulation<D2>, a0: f64, radius: f64, end: f64) -> Result<DropResult> {
    let start = half_extents(sim);
    sim.run_until(end, |_| Ok(()))?;
    let now = half_extents(sim);
    Ok(DropResult {
        time: sim.time,
        measured: SemiAxes {
            a: radius * now.a / start.a,
            b: radius * now.b / start.b,
        },
        exact: exact_semi_axes(a0, radius, sim.time),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exact_drop_keeps_its_area_and_matches_the_classic_values() {
        let s = exact_semi_axes(100.0, 1.0, 0.0076);
        assert!((s.a * s.b - 1.0).abs() < 1e-12, "area {}", s.a * s.b);
        assert!(
            (s.a - 0.51427).abs() < 1e-4 && (s.b - 1.94451).abs() < 1e-4,
            "{s:?}"
        );
        let short = exact_semi_axes(100.0, 1.0, 1e-4);
        // At first A' = 0: a = R exp(-A0 t) to second order.
        assert!((short.a - (-0.01f64).exp()).abs() < 1e-6, "{short:?}");
        let scaled = exact_semi_axes(100.0, 2.0, 0.0076);
        assert!((scaled.a - 2.0 * s.a).abs() < 1e-12 && (scaled.b - 2.0 * s.b).abs() < 1e-12);
    }
}
