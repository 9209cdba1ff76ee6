//! Periodic axes: positions wrap into [min, min + L); the neighbour grid uses minimum images.

use crate::dim::{Dim, Vector};
use crate::particles::Kind;

#[derive(Clone, Debug)]
pub struct Periodic {
    /// (axis, min, length) of every periodic axis.
    pub axes: Vec<(usize, f64, f64)>,
}

impl Periodic {
    pub fn is_active(&self) -> bool {
        !self.axes.is_empty()
    }

    pub fn wrap<D: Dim>(&self, pos: &mut [D::V], kind: &[Kind]) {
        for (p, &k) in pos.iter_mut().zip(kind) {
            if k == Kind::Wall {
                continue;
            }
            for &(axis, min, len) in &self.axes {
                let x = p.comp(axis);
                if x < min || x >= min + len {
                    let mut w = min + (x - min).rem_euclid(len);
                    if w >= min + len {
                        w = min;
                    }
                    p.set_comp(axis, w);
                }
            }
        }
    }
}
