//! Tait's equation of state (3.12).

#[derive(Clone, Copy, Debug)]
pub struct Tait {
    pub rho0: f64,
    pub gamma: f64,
    /// c^2 rho0 / gamma.
    stiffness: f64,
    /// gamma as an exponent for `powi` when it is a small integer (gamma = 7 for water).
    int_gamma: Option<i32>,
}

impl Tait {
    pub fn new(rho0: f64, speed_of_sound: f64, gamma: f64) -> Self {
        let int_gamma =
            (gamma.fract() == 0.0 && (1.0..=16.0).contains(&gamma)).then_some(gamma as i32);
        Self {
            rho0,
            gamma,
            stiffness: speed_of_sound * speed_of_sound * rho0 / gamma,
            int_gamma,
        }
    }

    /// p = c^2 rho0 / gamma ((rho / rho0)^gamma - 1). (3.12)
    /// Exactly zero at rho = rho0, so walls, ghosts and body points push with no pressure of their own.
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        let ratio = rho / self.rho0;
        let power = match self.int_gamma {
            // Water's gamma as a constant, which unrolls the loop: the same products.
            Some(7) => powi_inline(ratio, 7),
            Some(g) => powi_inline(ratio, g),
            None => ratio.powf(self.gamma),
        };
        self.stiffness * (power - 1.0)
    }

    /// rho = rho0 (p / B + 1)^(1 / gamma), B = c^2 rho0 / gamma: (3.12) solved for rho.
    pub fn density(&self, pressure: f64) -> f64 {
        self.rho0 * (pressure / self.stiffness + 1.0).powf(1.0 / self.gamma)
    }
}

/// `x.powi(n)` for n >= 1 by the square-and-multiply loop of compiler-rt's `__powidf2`, which
/// `powi` calls for an exponent known only at run time: the same products in the same order,
/// so the same bits, without the call (about 1 % of a 2D step).
#[inline(always)]
fn powi_inline(mut x: f64, mut n: i32) -> f64 {
    let mut r = 1.0;
    loop {
        if n & 1 != 0 {
            r *= x;
        }
        n /= 2;
        if n == 0 {
            return r;
        }
        x *= x;
    }
}

#[cfg(test)]
mod tests {
    use super::{powi_inline, Tait};

    #[test]
    fn the_inline_power_is_powi_bit_for_bit() {
        let exponent = std::hint::black_box(1..=16);
        for n in exponent {
            for k in 0..20_000 {
                let x = 0.9 + 0.2 * (k as f64 / 20_000.0) + 1e-7 * (k % 7) as f64;
                let x = std::hint::black_box(x);
                assert_eq!(powi_inline(x, n).to_bits(), x.powi(n).to_bits(), "{x}^{n}");
            }
        }
    }

    #[test]
    fn tait_is_zero_at_rest_and_matches_formula() {
        let eos = Tait::new(1000.0, 20.0, 7.0);
        assert_eq!(eos.pressure(1000.0), 0.0);
        let p = eos.pressure(1010.0);
        let expected = 400.0 * 1000.0 / 7.0 * (1.01f64.powf(7.0) - 1.0);
        assert!((p - expected).abs() < 1e-9 * expected);
        assert!(eos.pressure(990.0) < 0.0);
        let eos_frac = Tait::new(1000.0, 20.0, 7.5);
        let expected = 400.0 * 1000.0 / 7.5 * (1.01f64.powf(7.5) - 1.0);
        assert!((eos_frac.pressure(1010.0) - expected).abs() < 1e-9 * expected);
    }
}
