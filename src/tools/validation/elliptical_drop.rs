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
    let y = rk4([a0, radius, radius], t);
    SemiAxes { a: y[1], b: y[2] }
}

/// The state (A, a, b) of the ODE above advanced by `t` from `y`, by classical Runge-Kutta in
/// steps of at most 1e-7 s.
fn rk4(mut y: [f64; 3], t: f64) -> [f64; 3] {
    let rhs = |[rate, a, b]: [f64; 3]| {
        let (a2, b2) = (a * a, b * b);
        [rate * rate * (a2 - b2) / (a2 + b2), -rate * a, rate * b]
    };
    let steps = (t / 1e-7).ceil().max(1.0) as usize;
    let dt = t / steps as f64;
    let add = |y: [f64; 3], k: [f64; 3], s: f64| std::array::from_fn(|i| y[i] + s * k[i]);
    for _ in 0..steps {
        let k1 = rhs(y);
        let k2 = rhs(add(y, k1, 0.5 * dt));
        let k3 = rhs(add(y, k2, 0.5 * dt));
        let k4 = rhs(add(y, k3, dt));
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    y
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

/// The drop over a run against the exact solution: at its end, and the worst step of it.
#[derive(Clone, Debug)]
pub struct DropResult {
    pub time: f64,
    pub measured: SemiAxes,
    pub exact: SemiAxes,
    /// The largest [`SemiAxes::relative_error`] over every step of the run, and its time: the
    /// error is not monotone in time (at R / 40 it peaks near t = 0.006 s, above its value at
    /// the classic end time), so the end alone can flatter a run.
    pub max_error: f64,
    pub max_error_time: f64,
    /// (t, a / a_exact - 1, b / b_exact - 1) after every step.
    pub series: Vec<(f64, f64, f64)>,
}

impl DropResult {
    /// The larger relative semi-axis error at the end of the run.
    pub fn end_error(&self) -> f64 {
        self.measured.relative_error(self.exact)
    }
}

/// Runs the drop `sim` (a circle of `radius` centred at the origin, initial rate `a0`) to `end`
/// and measures its semi-axes after every step.
///
/// The semi-axis a is R e_x(t) / e_x(0), e_x the half extent of the points along x (b alike):
/// the outermost points start up to half a spacing inside the circle, and this ratio is exact
/// when the points move by the exact (affine) flow, where "max + half a spacing" would add an
/// unstretched half spacing (0.7 % of b at t = 0.0076 s and R / 40).
pub fn run(sim: &mut Simulation<D2>, a0: f64, radius: f64, end: f64) -> Result<DropResult> {
    let start = half_extents(sim);
    let semi_axes = |sim: &Simulation<D2>| {
        let now = half_extents(sim);
        SemiAxes {
            a: radius * now.a / start.a,
            b: radius * now.b / start.b,
        }
    };
    // The exact solution at every step: one Runge-Kutta pass over the run instead of one from
    // t = 0 per step.
    let mut exact = ExactDrop::new(a0, radius);
    let (mut max_error, mut max_error_time) = (0.0, 0.0);
    let mut series = Vec::new();
    sim.run_until(end, |sim| {
        let (now, exact) = (semi_axes(sim), exact.at(sim.time));
        let error = now.relative_error(exact);
        if error > max_error {
            (max_error, max_error_time) = (error, sim.time);
        }
        series.push((sim.time, now.a / exact.a - 1.0, now.b / exact.b - 1.0));
        Ok(())
    })?;
    Ok(DropResult {
        time: sim.time,
        measured: semi_axes(sim),
        // Already advanced to the last step's time: the end is read as every step was.
        exact: exact.at(sim.time),
        max_error,
        max_error_time,
        series,
    })
}

/// The incompressible drop advanced in time ([`exact_semi_axes`]'s ODE and steps), for
/// readings at increasing times.
struct ExactDrop {
    state: [f64; 3],
    time: f64,
}

impl ExactDrop {
    fn new(a0: f64, radius: f64) -> Self {
        Self {
            state: [a0, radius, radius],
            time: 0.0,
        }
    }

    /// The semi-axes at `t` (not before the last reading).
    fn at(&mut self, t: f64) -> SemiAxes {
        let span = t - self.time;
        if span > 0.0 {
            self.state = rk4(self.state, span);
            self.time = t;
        }
        SemiAxes {
            a: self.state[1],
            b: self.state[2],
        }
    }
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
        // Advanced reading by reading, as a run reads it: the same to round-off.
        let mut drop = ExactDrop::new(100.0, 1.0);
        let stepped = (1..=1520).map(|k| drop.at(k as f64 * 5e-6)).last().unwrap();
        assert!((stepped.a - s.a).abs() < 1e-12 && (stepped.b - s.b).abs() < 1e-12);
        assert!((scaled.a - 2.0 * s.a).abs() < 1e-12 && (scaled.b - 2.0 * s.b).abs() < 1e-12);
    }
}
