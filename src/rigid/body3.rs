//! The 3D rigid body: leapfrog for the centre of mass ((3.13)-(3.16), (3.23)), Omelyan's
//! fixed-point leapfrog for the body-frame angular velocity ((3.17)-(3.18)) and the Cayley
//! rotation update (3.19).

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use super::error::{check_rotation, invalid, positive, RigidError};
use super::inertia::LatticeInertia3;

/// What one [`RigidBody3::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Fixed-point iterations of (3.18) performed (0 in 2D, where none are needed).
    pub iterations: u32,
    /// Whether the last iteration changed omega_hat by less than `tol` (always true in 2D).
    pub converged: bool,
    /// Max-norm change of omega_hat in the last iteration.
    pub last_change: f64,
}

/// A rigid body in 3D, stepped once per SPH step.
///
/// Time levels: after a step to time t, `position`, `velocity` (U) and `omega` are at t, while
/// `velocity_half` = U(t - dt/2) and `omega_hat_half` = omega_hat(t - dt/2) are the leapfrog
/// half-step values the next step starts from.
///
/// R is re-orthonormalised after each Cayley update (`reorthonormalize` gives the measurement
/// that made it necessary); test `rotation_stays_orthonormal_over_a_million_steps`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidBody3 {
    mass: f64,
    inertia: DVec3,
    position: DVec3,
    velocity: DVec3,
    velocity_half: DVec3,
    rotation: DMat3,
    omega_hat_half: DVec3,
    omega: DVec3,
    long_axis_body: DVec3,
    started: bool,
    last_iterations: u32,
}

/// (2.5): W with W v = omega x v.
fn skew(w: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, w.z, -w.y),
        DVec3::new(-w.z, 0.0, w.x),
        DVec3::new(w.y, -w.x, 0.0),
    )
}

/// The explicit Cayley form of (3.19),
/// Theta = [(1 - dt^2 w^2/4) I + dt W + dt^2/2 (w (x) w)] / (1 + dt^2 w^2/4)
/// = (I - dt/2 W)^{-1} (I + dt/2 W).
/// The paper prints "- tau W" in the numerator; expanding (I - dt/2 W)^{-1}(I + dt/2 W) (its own
/// derivation, and R(t+dt) = R + dt W R to first order) gives "+ dt W", which is used here
/// (test `cayley_explicit_form_equals_the_inverse_form`).
pub(crate) fn cayley(w: DVec3, dt: f64) -> DMat3 {
    let q = 0.25 * dt * dt * w.dot(w);
    let outer = DMat3::from_cols(w * w.x, w * w.y, w * w.z);
    let num = DMat3::from_diagonal(DVec3::splat(1.0 - q)) + skew(w) * dt + outer * (0.5 * dt * dt);
    num * (1.0 / (1.0 + q))
}

/// One Newton-Schulz step toward the polar factor, R (3I - R^T R) / 2: it squares the
/// orthonormality error, so round-off cannot accumulate. Needed because at a steady rotation the
/// same Theta is applied every step and its rounding adds up linearly: measured without it,
/// max|R^T R - I| = 1.2e-10 after 10^6 steps of a 2 rad/s spin (2.1e-10 at 0.3 rad/s), while a
/// tumble only random-walks to 7.6e-13. Uses only + and *, so it stays bitwise reproducible.
pub(crate) fn reorthonormalize(r: DMat3) -> DMat3 {
    r * ((DMat3::IDENTITY * 3.0 - r.transpose() * r) * 0.5)
}

/// The principal axis closest to world z in R, as a body-frame unit vector oriented so that its
/// world image points to +z.
fn long_axis_of(r: DMat3) -> DVec3 {
    let k = (0..3)
        .max_by(|&a, &b| r.col(a).z.abs().total_cmp(&r.col(b).z.abs()))
        .unwrap_or(2);
    let mut e = DVec3::ZERO;
    e[k] = if r.col(k).z < 0.0 { -1.0 } else { 1.0 };
    e
}

fn check_vec(name: &'static str, v: DVec3) -> Result<DVec3, RigidError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(name, "finite", v))
    }
}

impl RigidBody3 {
    /// A body with mass `mass`, principal moments `inertia`, centre of mass `position`,
    /// rotation `rotation` (principal frame to world, det +1, orthonormal to 1e-9), linear
    /// velocity `velocity` and space-frame angular velocity `omega` at t = 0.
    pub fn new(
        mass: f64,
        inertia: DVec3,
        position: DVec3,
        rotation: DMat3,
        velocity: DVec3,
        omega: DVec3,
    ) -> Result<Self, RigidError> {
        positive("mass", mass)?;
        for k in 0..3 {
            positive("principal moment of inertia", inertia[k])?;
        }
        check_vec("position", position)?;
        check_vec("velocity", velocity)?;
        check_vec("angular velocity", omega)?;
        if !rotation.is_finite() {
            return Err(invalid("rotation", "finite", rotation));
        }
        let err = (rotation.transpose() * rotation - DMat3::IDENTITY)
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, e| m.max(*e));
        check_rotation(err, rotation.determinant())?;
        Ok(Self {
            mass,
            inertia,
            position,
            velocity,
            velocity_half: velocity,
            rotation,
            omega_hat_half: rotation.transpose() * omega,
            omega,
            long_axis_body: long_axis_of(rotation),
            started: false,
            last_iterations: 0,
        })
    }

    /// A body at rest in the principal frame of a lattice (X(0) = centre of mass, R(0) = Lambda).
    pub fn from_inertia(li: &LatticeInertia3) -> Result<Self, RigidError> {
        Self::new(
            li.mass,
            li.j_principal,
            li.com,
            li.r0,
            DVec3::ZERO,
            DVec3::ZERO,
        )
    }

    /// (3.17): omega_hat_dot_alpha = (K_hat_alpha + w_beta w_gamma (J_beta - J_gamma)) / J_alpha.
    fn euler_rhs(&self, w: DVec3, k_hat: DVec3) -> DVec3 {
        let j = self.inertia;
        let gyro = DVec3::new(
            w.y * w.z * (j.y - j.z),
            w.z * w.x * (j.z - j.x),
            w.x * w.y * (j.x - j.y),
        );
        (k_hat + gyro) / j
    }

    /// Advances the body from t to t + dt.
    ///
    /// `force` is the total force on the body at t (fluid (3.22), feet (2.11)-(2.12) and gravity,
    /// summed by the caller) and `torque` the total torque about X(t) (3.24). (3.18) is iterated
    /// until the max-norm change of omega_hat is below `tol`, at most `max_iter` times; a
    /// non-converged step is reported in [`StepInfo`] and the last iterate is used.
    ///
    /// First step: the half-step start is U(-dt/2) = U(0) - A(0) dt/2 (3.16) and, in the same
    /// way, omega_hat(-dt/2) = omega_hat(0) - dt/2 omega_hat_dot(0) with omega_hat_dot(0) from
    /// (3.17) at omega_hat(0) and K_hat(0).
    ///
    /// Full-step angular velocity (for (3.26)), which the paper does not define: by analogy with
    /// (3.15), omega_hat(t+dt) = omega_hat(t+dt/2) + dt/2 omega_hat_dot, with omega_hat_dot from
    /// (3.17) at omega_hat(t+dt/2) and K_hat(t); omega(t+dt) = R(t+dt) omega_hat(t+dt).
    ///
    /// Errors (state untouched) if dt or tol is not finite and > 0, max_iter is 0, or force or
    /// torque is not finite.
    pub fn step(
        &mut self,
        force: DVec3,
        torque: DVec3,
        dt: f64,
        tol: f64,
        max_iter: u32,
    ) -> Result<StepInfo, RigidError> {
        positive("time step dt", dt)?;
        positive("iteration tolerance", tol)?;
        if max_iter == 0 {
            return Err(invalid("max_iter", ">= 1", 0));
        }
        check_vec("force", force)?;
        check_vec("torque", torque)?;

        let a = force / self.mass; // (3.23)
        let k_hat = self.rotation.transpose() * torque; // K_hat = R^T K (2.6)
        if !self.started {
            self.velocity_half = self.velocity - a * (0.5 * dt); // (3.16)
            let w0 = self.rotation.transpose() * self.omega;
            self.omega_hat_half = w0 - self.euler_rhs(w0, k_hat) * (0.5 * dt); // (3.16), (3.17)
            self.started = true;
        }

        let u_plus = self.velocity_half + a * dt; // (3.13)
        self.position += u_plus * dt; // (3.14)
        self.velocity = u_plus + a * (0.5 * dt); // (3.15)
        self.velocity_half = u_plus;

        // (3.18) with the paper's averaged product
        // w_beta w_gamma = (w_beta(t-dt/2) w_gamma(t-dt/2) + w_beta^(m)(t+dt/2) w_gamma^(m)(t+dt/2)) / 2.
        let j = self.inertia;
        let dj = DVec3::new(j.y - j.z, j.z - j.x, j.x - j.y);
        let w_minus = self.omega_hat_half;
        let prod = |w: DVec3| DVec3::new(w.y * w.z, w.z * w.x, w.x * w.y);
        let p_minus = prod(w_minus);
        let mut w = w_minus; // omega_hat^(0)(t+dt/2) = omega_hat(t-dt/2)
        let mut info = StepInfo {
            iterations: 0,
            converged: false,
            last_change: f64::INFINITY,
        };
        for m in 1..=max_iter {
            let p = (p_minus + prod(w)) * 0.5;
            let w_next = w_minus + (k_hat + p * dj) / j * dt;
            info.last_change = (w_next - w).abs().max_element();
            info.iterations = m;
            w = w_next;
            if info.last_change < tol {
                info.converged = true;
                break;
            }
        }
        self.omega_hat_half = w;

        // (3.19) with the space-frame omega(t+dt/2) = R(t) omega_hat(t+dt/2). Because
        // R W_hat R^T = W for omega = R omega_hat, Theta(omega) R(t) = R(t) Cayley(W_hat).
        let omega_mid = self.rotation * w;
        self.rotation = reorthonormalize(cayley(omega_mid, dt) * self.rotation);

        let w_full = w + self.euler_rhs(w, k_hat) * (0.5 * dt);
        self.omega = self.rotation * w_full;
        self.last_iterations = info.iterations;
        Ok(info)
    }

    /// (3.25): world position X + R r_hat of a body point with body-frame offset `r_hat`.
    pub fn point_position(&self, r_hat: DVec3) -> DVec3 {
        self.position + self.rotation * r_hat
    }

    /// (3.26): U(t+dt/2) + dt/2 A + omega x (r - X), i.e. the full-step U plus omega x R r_hat.
    pub fn point_velocity(&self, r_hat: DVec3) -> DVec3 {
        self.velocity + self.omega.cross(self.rotation * r_hat)
    }

    /// Body-frame coordinates R^T (p - X) of a world point.
    pub fn world_to_body(&self, p: DVec3) -> DVec3 {
        self.rotation.transpose() * (p - self.position)
    }

    /// M |U|^2 / 2 + omega_hat . J omega_hat / 2 at the full step.
    pub fn kinetic_energy(&self) -> f64 {
        let w = self.rotation.transpose() * self.omega;
        0.5 * self.mass * self.velocity.dot(self.velocity) + 0.5 * w.dot(self.inertia * w)
    }

    /// H = R J R^T omega at the full step (Section 2.2).
    pub fn angular_momentum(&self) -> DVec3 {
        self.rotation * (self.inertia * (self.rotation.transpose() * self.omega))
    }

    /// The observed inclination angle theta_hat (2.13), in (-pi, pi].
    ///
    /// d = R long_axis_body is the board's long axis (the principal axis closest to world z at
    /// t = 0, oriented then toward +z) and theta_hat = atan2(d_y, d_z): the angle of d in the
    /// y-z plane, negative when the -z end is higher than the +z end.
    ///
    /// The nose is the -z (upstream) end, not the +z end, because the paper's text fixes it:
    /// in (2.13) theta_hat above the target gives T < 0.5, i.e. less weight at r_c1 (z = -0.4)
    /// and more at r_c2 (z = +0.4); that lowers the +z end, which corrects "nose too low" only
    /// if the nose is the -z end (with a +z nose the foot law would be positive feedback). It
    /// also fits (2.8) with mu > 0 (nose up, theta < 0, accelerates the board downstream: the
    /// raised leading edge meets the +z flow) and a surfer facing down the slope (gravity's
    /// slope part points -z).
    pub fn inclination_angle(&self) -> f64 {
        let d = self.rotation * self.long_axis_body;
        d.y.atan2(d.z)
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Principal moments (J_1, J_2, J_3).
    pub fn inertia(&self) -> DVec3 {
        self.inertia
    }
    /// X(t).
    pub fn position(&self) -> DVec3 {
        self.position
    }
    /// U(t).
    pub fn velocity(&self) -> DVec3 {
        self.velocity
    }
    /// U(t - dt/2) (equal to U(0) before the first step).
    pub fn velocity_half(&self) -> DVec3 {
        self.velocity_half
    }
    /// R(t), principal frame to world.
    pub fn rotation(&self) -> DMat3 {
        self.rotation
    }
    /// omega(t), space frame.
    pub fn omega(&self) -> DVec3 {
        self.omega
    }
    /// omega_hat(t) = R^T omega, body frame.
    pub fn omega_hat(&self) -> DVec3 {
        self.rotation.transpose() * self.omega
    }
    /// omega_hat(t - dt/2).
    pub fn omega_hat_half(&self) -> DVec3 {
        self.omega_hat_half
    }
    /// The body-frame long axis used by [`Self::inclination_angle`].
    pub fn long_axis_body(&self) -> DVec3 {
        self.long_axis_body
    }
    /// Whether the half-step start has been done (after the first step).
    pub fn started(&self) -> bool {
        self.started
    }
    /// Iterations of (3.18) in the last step.
    pub fn last_iterations(&self) -> u32 {
        self.last_iterations
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::inertia::lattice_inertia3;

    const DT: f64 = 5e-4;
    const TOL: f64 = 1e-14;
    const MAX_IT: u32 = 50;

    /// The paper's board as a 10 x 3 x 40 lattice at h = 0.02 (0.2 x 0.06 x 0.8, rho_b = 100):
    /// J = (J_x, J_y, J_z) with J_z < J_x < J_y, all distinct.
    fn board(omega: DVec3) -> RigidBody3 {
        let h = 0.02;
        let mut pts = Vec::new();
        for i in 0..10 {
            for j in 0..3 {
                for k in 0..40 {
                    pts.push(DVec3::new(
                        (i as f64 - 4.5) * h,
                        (j as f64 - 1.0) * h - 0.04,
                        (k as f64 - 19.5) * h - 0.27,
                    ));
                }
            }
        }
        let li = lattice_inertia3(&pts, h, 100.0).unwrap();
        RigidBody3::new(
            li.mass,
            li.j_principal,
            li.com,
            li.r0,
            DVec3::ZERO,
            li.r0 * omega,
        )
        .unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn cayley_explicit_form_equals_the_inverse_form() {
        let w = DVec3::new(0.7, -1.3, 2.1);
        let dt = 0.05;
        let a = skew(w) * (0.5 * dt);
        let inv_form = (DMat3::IDENTITY - a).inverse() * (DMat3::IDENTITY + a);
        assert!((cayley(w, dt) - inv_form).abs_diff_eq(DMat3::ZERO, 1e-15));
        // Body-frame identity used in step: Theta(R w_hat) R = R Theta(w_hat).
        let r = DMat3::from_axis_angle(DVec3::new(0.3, 1.0, -0.2).normalize(), 1.1);
        let lhs = cayley(r * w, dt) * r;
        let rhs = r * cayley(w, dt);
        assert!((lhs - rhs).abs_diff_eq(DMat3::ZERO, 1e-14));
    }

    /// Test 1: 2 rad/s about the smallest-J (long, z) axis, stable, with a 0.1 rad/s perturbation
    /// on the other two axes; 10^5 steps at dt = 5e-4 (50 s).
    #[test]
    fn torque_free_spin_conserves_energy_and_angular_momentum() {
        let mut b = board(DVec3::new(0.1, 0.1, 2.0));
        let j = b.inertia();
        assert!(j.z < j.x && j.x < j.y);
        let e0 = b.kinetic_energy();
        let h0 = b.angular_momentum().length();
        let (mut de, mut dh) = (0.0_f64, 0.0_f64);
        for _ in 0..100_000 {
            let info = b.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, MAX_IT).unwrap();
            assert!(info.converged);
            de = de.max(rel(b.kinetic_energy(), e0));
            dh = dh.max(rel(b.angular_momentum().length(), h0));
        }
        eprintln!("stable spin: max rel energy drift {de:e}, max rel |H| drift {dh:e}");
        assert!(de < 1e-6 && dh < 1e-6, "energy {de:e}, |H| {dh:e}");
    }

    /// Same check for a generic tumble (no axis near the spin), reported as a figure.
    #[test]
    fn torque_free_tumble_conserves_energy_and_angular_momentum() {
        let mut b = board(DVec3::new(1.0, 1.5, 2.0));
        let e0 = b.kinetic_energy();
        let h0 = b.angular_momentum();
        let (mut de, mut dh, mut dhv) = (0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 0..100_000 {
            assert!(
                b.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, MAX_IT)
                    .unwrap()
                    .converged
            );
            de = de.max(rel(b.kinetic_energy(), e0));
            dh = dh.max(rel(b.angular_momentum().length(), h0.length()));
            dhv = dhv.max((b.angular_momentum() - h0).length() / h0.length());
        }
        eprintln!("tumble: max rel energy drift {de:e}, |H| {dh:e}, H vector {dhv:e}");
        assert!(de < 1e-6 && dh < 1e-6, "energy {de:e}, |H| {dh:e}");
        assert!(dhv < 1e-6, "H vector {dhv:e}");
    }

    /// Test 2: 2 rad/s about the intermediate axis (x) with a 1e-4 rad/s perturbation flips.
    #[test]
    fn intermediate_axis_spin_flips() {
        let w0 = 2.0;
        let mut b = board(DVec3::new(w0, 1e-4, 1e-4));
        let (mut flip_t, mut min_w) = (None, f64::INFINITY);
        for n in 1..=40_000 {
            b.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, MAX_IT).unwrap();
            let wx = b.omega_hat().x;
            if wx < 0.0 && flip_t.is_none() {
                flip_t = Some(n as f64 * DT);
            }
            min_w = min_w.min(wx);
        }
        let j = b.inertia();
        let growth = w0 * ((j.y - j.x) * (j.x - j.z) / (j.z * j.y)).sqrt();
        eprintln!(
            "flip at t = {flip_t:?} s, min omega_hat_x = {min_w}, linear growth rate {growth}/s"
        );
        let t = flip_t.expect("no flip");
        assert!(t > 1.0 && t < 20.0, "flip time {t}");
        assert!(min_w < -0.9 * w0, "axis reversal incomplete: {min_w}");
    }

    /// Test 3: R^T R = I to 1e-10 after 10^6 steps, for a generic tumble and for steady spins
    /// (the worst case without re-orthonormalisation: the same rounding every step).
    #[test]
    fn rotation_stays_orthonormal_over_a_million_steps() {
        let cases = [
            DVec3::new(1.0, 1.5, 2.0),
            DVec3::new(0.0, 0.0, 2.0),
            DVec3::new(0.0, 0.3, 0.0),
        ];
        for w in cases {
            let mut b = board(w);
            for _ in 0..1_000_000 {
                b.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, MAX_IT).unwrap();
            }
            let r = b.rotation();
            let e = (r.transpose() * r - DMat3::IDENTITY).abs().to_cols_array();
            let e = e.iter().fold(0.0_f64, |m, x| m.max(*x));
            let d = r.determinant() - 1.0;
            eprintln!("omega_hat(0) {w}: max |R^T R - I| after 1e6 steps {e:e}, det - 1 = {d:e}");
            assert!(e < 1e-10, "{w}: {e:e}");
        }
    }

    /// Test 4: constant force and constant torque about a principal axis, from rest.
    /// The leapfrog is exact for constant acceleration (round-off only). Angular velocity is
    /// along one principal axis, so the gyroscopic term vanishes and (3.18) gives the exact
    /// half-step omega; each Cayley step then turns by 2 atan(w dt/2) instead of w dt, an error
    /// (w dt)^3/12 per step, summing to dt^2 (K/J)^3 t^4 / 48 at time t.
    #[test]
    fn constant_force_and_torque_follow_the_analytic_trajectory() {
        let mut b = board(DVec3::ZERO);
        let x0 = b.position();
        let u0 = DVec3::new(0.1, -0.2, 0.3);
        b = RigidBody3::new(b.mass(), b.inertia(), x0, b.rotation(), u0, DVec3::ZERO).unwrap();
        let f = DVec3::new(0.5, -1.0, 2.0);
        let axis = 0; // x: the intermediate, most demanding one
        let jx = b.inertia()[axis];
        let alpha = 0.05; // K/J in rad/s^2
        let k_world = b.rotation().col(axis) * (alpha * jx);
        let n = 20_000; // t = 10 s, angle 2.5 rad, final rate 0.5 rad/s
        for _ in 0..n {
            b.step(f, k_world, DT, TOL, MAX_IT).unwrap();
        }
        let t = n as f64 * DT;
        let x_exact = x0 + u0 * t + f * (t * t / (2.0 * b.mass()));
        let x_err = (b.position() - x_exact).length();
        let u_err = (b.velocity() - (u0 + f * (t / b.mass()))).length();
        // Angle about the body x axis: R(t) = R0 Rx(phi).
        let rel_rot = board(DVec3::ZERO).rotation().transpose() * b.rotation();
        let phi = rel_rot.col(1).z.atan2(rel_rot.col(1).y);
        let phi_exact = alpha * t * t / 2.0;
        let bound = DT * DT * alpha.powi(3) * t.powi(4) / 48.0;
        let w_err = (b.omega_hat().x - alpha * t).abs();
        eprintln!(
            "analytic: |X err| {x_err:e}, |U err| {u_err:e}, angle err {:e} (bound {bound:e}), omega err {w_err:e}",
            (phi - phi_exact).abs()
        );
        assert!(x_err < 1e-10 && u_err < 1e-10);
        // The leading-order error is the whole error (next term is 5th order, opposite sign).
        let ang_err = phi_exact - phi;
        assert!(
            ang_err > 0.9 * bound && ang_err <= bound + 1e-12,
            "{ang_err:e} vs {bound:e}"
        );
        assert!(w_err < 1e-12);
        // The other two components stay zero.
        assert!(b.omega_hat().y.abs() < 1e-15 && b.omega_hat().z.abs() < 1e-15);
    }

    #[test]
    fn point_kinematics_and_inclination() {
        let b = board(DVec3::ZERO);
        assert_eq!(b.long_axis_body(), DVec3::Z);
        assert!(b.inclination_angle().abs() < 1e-12);
        // Turn about +x by +0.1: the +z end goes down, the -z nose goes up: theta_hat = -0.1.
        let r = DMat3::from_rotation_x(0.1);
        let w = DVec3::new(0.3, 0.0, 0.0);
        let b = RigidBody3::new(b.mass(), b.inertia(), b.position(), r, DVec3::Z, w).unwrap();
        assert!((b.inclination_angle() + 0.1).abs() < 1e-14);
        let tail = DVec3::new(0.0, 0.0, 0.4);
        let p = b.point_position(tail);
        assert!(p.y < b.position().y);
        assert!((b.world_to_body(p) - tail).length() < 1e-15);
        let v = b.point_velocity(tail);
        assert!((v - (DVec3::Z + w.cross(r * tail))).length() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_rejected() {
        let ok = board(DVec3::ZERO);
        let (m, j, x, r) = (ok.mass(), ok.inertia(), ok.position(), ok.rotation());
        let e = RigidBody3::new(-1.0, j, x, r, DVec3::ZERO, DVec3::ZERO).unwrap_err();
        assert_eq!(
            e.to_string(),
            "rigid body: mass must be finite and > 0, got -1"
        );
        let e = RigidBody3::new(m, DVec3::new(1.0, 0.0, 1.0), x, r, DVec3::ZERO, DVec3::ZERO);
        assert!(e.unwrap_err().to_string().contains("moment of inertia"));
        let e = RigidBody3::new(m, j, DVec3::NAN, r, DVec3::ZERO, DVec3::ZERO);
        assert!(e.unwrap_err().to_string().contains("position"));
        let e = RigidBody3::new(m, j, x, r * 2.0, DVec3::ZERO, DVec3::ZERO);
        assert!(e.unwrap_err().to_string().contains("rotation"));
        let refl = DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
        let e = RigidBody3::new(m, j, x, refl, DVec3::ZERO, DVec3::ZERO);
        assert!(e.unwrap_err().to_string().contains("det +1"));
        let mut b = ok.clone();
        let e = b
            .step(DVec3::ZERO, DVec3::ZERO, 0.0, TOL, MAX_IT)
            .unwrap_err();
        assert!(e.to_string().contains("time step dt"));
        let e = b.step(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::ZERO, DT, TOL, MAX_IT);
        assert!(e.unwrap_err().to_string().contains("force"));
        let e = b.step(DVec3::ZERO, DVec3::INFINITY, DT, TOL, MAX_IT);
        assert!(e.unwrap_err().to_string().contains("torque"));
        assert!(b.step(DVec3::ZERO, DVec3::ZERO, DT, -1.0, MAX_IT).is_err());
        assert!(b.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, 0).is_err());
        assert_eq!(b, ok, "a rejected step must leave the state untouched");
        // One iteration cannot converge a spinning body to 1e-14: reported, not a panic.
        let mut s = board(DVec3::new(1.0, 1.5, 2.0));
        let info = s.step(DVec3::ZERO, DVec3::ZERO, DT, TOL, 1).unwrap();
        assert!(!info.converged && info.iterations == 1);
    }
}
