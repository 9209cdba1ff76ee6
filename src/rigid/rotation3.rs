//! The rotation of the 3D body: Omelyan's fixed-point leapfrog for the body-frame angular
//! velocity ((3.17)-(3.18)) and the Cayley rotation update (3.19).

use glam::{DMat3, DVec3};

use super::body::RigidBody3;
use super::error::RigidError;
use super::inertia::lattice_inertia3;
use super::rotation::{reorthonormalize, AngularState, BodyDim, LatticeBody, Rotation};
use super::step::{StepInfo, StepParams};
use crate::dim::D3;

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

/// (3.17): omega_hat_dot_alpha = (K_hat_alpha + w_beta w_gamma (J_beta - J_gamma)) / J_alpha.
fn euler_rhs(j: DVec3, w: DVec3, k_hat: DVec3) -> DVec3 {
    let gyro = DVec3::new(
        w.y * w.z * (j.y - j.z),
        w.z * w.x * (j.z - j.x),
        w.x * w.y * (j.x - j.y),
    );
    (k_hat + gyro) / j
}

impl BodyDim for D3 {
    type Rotation = DMat3;
}

impl Rotation for DMat3 {
    type AngVector = DVec3;

    fn lattice(points: &[DVec3], h: f64, rho_b: f64) -> Result<LatticeBody<DMat3>, RigidError> {
        lattice_inertia3(points, h, rho_b).map(|li| (li.mass_properties(), li.r_hat))
    }

    fn to_body(&self, omega: DVec3) -> DVec3 {
        self.transpose() * omega
    }

    fn to_space(&self, omega_hat: DVec3) -> DVec3 {
        *self * omega_hat
    }

    fn about_x(angle: f64) -> DMat3 {
        DMat3::from_rotation_x(angle)
    }

    /// (3.18) is iterated until the max-norm change of omega_hat is below the tolerance, at
    /// most `max_iterations` times.
    ///
    /// First step: omega_hat(-dt/2) = omega_hat(0) - dt/2 omega_hat_dot(0) with omega_hat_dot(0)
    /// from (3.17) at omega_hat(0) and K_hat(0), as U(-dt/2) in (3.16).
    ///
    /// Full-step angular velocity (for (3.26)), which the paper does not define: by analogy with
    /// (3.15), omega_hat(t+dt) = omega_hat(t+dt/2) + dt/2 omega_hat_dot, with omega_hat_dot from
    /// (3.17) at omega_hat(t+dt/2) and K_hat(t); omega(t+dt) = R(t+dt) omega_hat(t+dt).
    fn advance(
        state: &mut AngularState<DMat3>,
        j: DVec3,
        torque: DVec3,
        params: &StepParams,
        start: bool,
    ) -> StepInfo {
        let dt = params.dt();
        let k_hat = state.rotation.transpose() * torque; // K_hat = R^T K (2.6)
        if start {
            let w0 = state.rotation.transpose() * state.omega;
            state.omega_hat_half = w0 - euler_rhs(j, w0, k_hat) * (0.5 * dt); // (3.16), (3.17)
        }

        // (3.18) with the paper's averaged product
        // w_beta w_gamma = (w_beta(t-dt/2) w_gamma(t-dt/2) + w_beta^(m)(t+dt/2) w_gamma^(m)(t+dt/2)) / 2.
        let dj = DVec3::new(j.y - j.z, j.z - j.x, j.x - j.y);
        let w_minus = state.omega_hat_half;
        let prod = |w: DVec3| DVec3::new(w.y * w.z, w.z * w.x, w.x * w.y);
        let p_minus = prod(w_minus);
        let mut w = w_minus; // omega_hat^(0)(t+dt/2) = omega_hat(t-dt/2)
        let mut info = StepInfo {
            iterations: 0,
            converged: false,
            last_change: f64::INFINITY,
        };
        for m in 1..=params.max_iterations() {
            let p = (p_minus + prod(w)) * 0.5;
            let w_next = w_minus + (k_hat + p * dj) / j * dt;
            info.last_change = (w_next - w).abs().max_element();
            info.iterations = m;
            w = w_next;
            if info.last_change < params.tolerance() {
                info.converged = true;
                break;
            }
        }
        state.omega_hat_half = w;

        // (3.19) with the space-frame omega(t+dt/2) = R(t) omega_hat(t+dt/2). Because
        // R W_hat R^T = W for omega = R omega_hat, Theta(omega) R(t) = R(t) Cayley(W_hat).
        let omega_mid = state.rotation * w;
        state.rotation = reorthonormalize(cayley(omega_mid, dt) * state.rotation);

        let w_full = w + euler_rhs(j, w, k_hat) * (0.5 * dt);
        state.omega = state.rotation * w_full;
        info
    }
}

impl RigidBody3 {
    /// M |U|^2 / 2 + omega_hat . J omega_hat / 2 at the full step.
    pub fn kinetic_energy(&self) -> f64 {
        let (u, w) = (self.velocity(), self.omega_hat());
        0.5 * self.mass() * u.dot(u) + 0.5 * w.dot(self.inertia() * w)
    }

    /// H = R J R^T omega at the full step (Section 2.2).
    pub fn angular_momentum(&self) -> DVec3 {
        self.rotation() * (self.inertia() * self.omega_hat())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::inertia::{long_axis_of, tests::box3};
    use crate::rigid::rotation::orthonormality_error;
    use crate::rigid::rotation::MassProperties;

    const DT: f64 = 5e-4;
    const TOL: f64 = 1e-14;
    const MAX_IT: u32 = 50;

    fn params() -> StepParams {
        StepParams::new(DT, TOL, MAX_IT).unwrap()
    }

    /// The paper's board as a 10 x 3 x 40 lattice at h = 0.02 (0.2 x 0.06 x 0.8, rho_b = 100):
    /// J = (J_x, J_y, J_z) with J_z < J_x < J_y, all distinct.
    fn board(omega: DVec3) -> RigidBody3 {
        let pts = box3([10, 3, 40], 0.02, DVec3::new(0.0, -0.04, -0.27));
        let li = crate::rigid::inertia::lattice_inertia3(&pts, 0.02, 100.0).unwrap();
        RigidBody3::new(li.mass_properties(), DVec3::ZERO, li.r0 * omega).unwrap()
    }

    /// `b` with another pose or velocity.
    fn moved(b: &RigidBody3, x: DVec3, r: DMat3, u: DVec3, w: DVec3) -> RigidBody3 {
        let props = MassProperties {
            centre: x,
            rotation: r,
            long_axis: long_axis_of(r),
            ..b.mass_properties()
        };
        RigidBody3::new(props, u, w).unwrap()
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
            let info = b.step(DVec3::ZERO, DVec3::ZERO, &params()).unwrap();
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
                b.step(DVec3::ZERO, DVec3::ZERO, &params())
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
            b.step(DVec3::ZERO, DVec3::ZERO, &params()).unwrap();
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
                b.step(DVec3::ZERO, DVec3::ZERO, &params()).unwrap();
            }
            let r = b.rotation();
            let e = orthonormality_error(r);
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
        b = moved(&b, x0, b.rotation(), u0, DVec3::ZERO);
        let f = DVec3::new(0.5, -1.0, 2.0);
        let axis = 0; // x: the intermediate, most demanding one
        let jx = b.inertia()[axis];
        let alpha = 0.05; // K/J in rad/s^2
        let k_world = b.rotation().col(axis) * (alpha * jx);
        let n = 20_000; // t = 10 s, angle 2.5 rad, final rate 0.5 rad/s
        for _ in 0..n {
            b.step(f, k_world, &params()).unwrap();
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
        let b = moved(&b, b.position(), r, DVec3::Z, w);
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
        let props = |mass, inertia, centre, rotation| MassProperties {
            mass,
            inertia,
            centre,
            rotation,
            long_axis: DVec3::Z,
        };
        let (m, j, x, r) = (ok.mass(), ok.inertia(), ok.position(), ok.rotation());
        let new = |p| RigidBody3::new(p, DVec3::ZERO, DVec3::ZERO);
        let e = new(props(-1.0, j, x, r)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "rigid body: mass must be finite and > 0, got -1"
        );
        let e = new(props(m, DVec3::new(1.0, 0.0, 1.0), x, r));
        assert!(e.unwrap_err().to_string().contains("moment of inertia"));
        let e = new(props(m, j, DVec3::NAN, r));
        assert!(e.unwrap_err().to_string().contains("position"));
        let e = new(props(m, j, x, r * 2.0));
        assert!(e.unwrap_err().to_string().contains("rotation"));
        let refl = DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
        let e = new(props(m, j, x, refl));
        assert!(e.unwrap_err().to_string().contains("det +1"));
        let mut b = ok.clone();
        let e = StepParams::new(0.0, TOL, MAX_IT).unwrap_err();
        assert!(e.to_string().contains("time step dt"));
        let e = b.step(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::ZERO, &params());
        assert!(e.unwrap_err().to_string().contains("force"));
        let e = b.step(DVec3::ZERO, DVec3::INFINITY, &params());
        assert!(e.unwrap_err().to_string().contains("torque"));
        assert!(StepParams::new(DT, -1.0, MAX_IT).is_err());
        assert!(StepParams::new(DT, TOL, 0).is_err());
        assert_eq!(b, ok, "a rejected step must leave the state untouched");
        // One iteration cannot converge a spinning body to 1e-14: reported, not a panic.
        let mut s = board(DVec3::new(1.0, 1.5, 2.0));
        let info = s
            .step(
                DVec3::ZERO,
                DVec3::ZERO,
                &StepParams::new(DT, TOL, 1).unwrap(),
            )
            .unwrap();
        assert!(!info.converged && info.iterations == 1);
    }

    #[test]
    fn a_pose_offset_moves_and_tilts_the_body_and_keeps_its_velocities() {
        let mut b = board(DVec3::new(0.3, -0.2, 0.5));
        let (x0, th0, w0) = (b.position(), b.inclination_angle(), b.omega());
        let half_in_space = b.mass_properties().rotation * b.omega_hat_half();
        let dx = DVec3::new(0.0, 0.0, 0.07);
        b.displace(dx, -0.1).unwrap();
        assert_eq!(b.position(), x0 + dx);
        assert!((b.inclination_angle() - (th0 + 0.1)).abs() < 1e-12);
        assert_eq!(b.omega(), w0);
        // The body-frame half-step rate turns with the body: the same rate in space.
        let after = b.mass_properties().rotation * b.omega_hat_half();
        assert!((after - half_in_space).abs().max_element() < 1e-14);
        assert!(b.displace(DVec3::new(f64::NAN, 0.0, 0.0), 0.0).is_err());
        assert!(b.displace(DVec3::ZERO, f64::INFINITY).is_err());
    }
}
