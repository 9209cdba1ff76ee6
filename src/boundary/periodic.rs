//! Periodic axes: positions wrap into [min, min + L); the neighbour grid uses minimum images.

use crate::dim::{Dim, Vector};
use crate::exec::{min_len, runs_inline, PER_POINT_TASK};
use crate::particles::Kind;
use rayon::prelude::*;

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
        let run = |pos: &mut [D::V], kind: &[Kind]| {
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
        };
        // A large scene's points in rayon tasks: each point wraps on its own, so the result
        // is the same for any split (a serial pass was about 1 % of a 3D step on 2 threads).
        if runs_inline(pos.len()) {
            run(pos, kind);
        } else {
            pos.par_chunks_mut(PER_POINT_TASK)
                .zip(kind.par_chunks(PER_POINT_TASK))
                .with_min_len(min_len(1))
                .for_each(|(pos, kind)| run(pos, kind));
        }
    }
}
