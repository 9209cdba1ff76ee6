//! The shapes a fluid block's region is made of (boxes, circles, spheres), each adding to the
//! region or subtracting from it, in order: unions and differences.

use super::Components;
use serde::{Deserialize, Serialize};

/// Whether a shape adds its inside to the region or removes it.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShapeOp {
    #[default]
    Add,
    Subtract,
}

impl ShapeOp {
    fn is_add(&self) -> bool {
        *self == ShapeOp::Add
    }
}

/// One shape of a region, written `{ kind = "circle", centre = [0.0, 0.0], radius = 1.0 }`,
/// `{ kind = "box", min = [..], max = [..], op = "subtract" }`. A point on a shape's surface
/// (to round-off) is inside it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    Box {
        min: Components,
        max: Components,
        #[serde(default, skip_serializing_if = "ShapeOp::is_add")]
        op: ShapeOp,
    },
    /// 2D scenes.
    Circle {
        centre: Components,
        radius: f64,
        #[serde(default, skip_serializing_if = "ShapeOp::is_add")]
        op: ShapeOp,
    },
    /// 3D scenes.
    Sphere {
        centre: Components,
        radius: f64,
        #[serde(default, skip_serializing_if = "ShapeOp::is_add")]
        op: ShapeOp,
    },
}

impl Shape {
    pub fn op(&self) -> ShapeOp {
        match self {
            Shape::Box { op, .. } | Shape::Circle { op, .. } | Shape::Sphere { op, .. } => *op,
        }
    }

    /// Whether `p` lies inside the shape or within `tol` of its surface.
    pub fn contains(&self, p: &[f64], tol: f64) -> bool {
        match self {
            Shape::Box { min, max, .. } => {
                (0..p.len()).all(|a| p[a] >= min[a] - tol && p[a] <= max[a] + tol)
            }
            Shape::Circle { centre, radius, .. } | Shape::Sphere { centre, radius, .. } => {
                let r2: f64 = p.iter().zip(centre).map(|(x, c)| (x - c) * (x - c)).sum();
                r2.sqrt() <= radius + tol
            }
        }
    }

    /// The highest coordinate of the shape along `axis`.
    pub fn top(&self, axis: usize) -> f64 {
        match self {
            Shape::Box { max, .. } => max[axis],
            Shape::Circle { centre, radius, .. } | Shape::Sphere { centre, radius, .. } => {
                centre[axis] + radius
            }
        }
    }
}

/// Whether `p` belongs to the region of `shapes` applied in order: the last shape that holds
/// `p` decides (add: in, subtract: out); a point no shape holds is in only if the first shape
/// subtracts, since the region then starts as the whole block. No shapes: the whole block.
pub fn region_contains(shapes: &[Shape], p: &[f64], tol: f64) -> bool {
    let start = shapes.first().is_none_or(|s| s.op() == ShapeOp::Subtract);
    shapes
        .iter()
        .rev()
        .find(|s| s.contains(p, tol))
        .map_or(start, |s| s.op() == ShapeOp::Add)
}

/// The highest point of the region along `axis`, at most `block_top`: the top of the highest
/// added shape (the block's own top if no shape adds).
pub fn region_top(shapes: &[Shape], axis: usize, block_top: f64) -> f64 {
    shapes
        .iter()
        .filter(|s| s.op() == ShapeOp::Add)
        .map(|s| s.top(axis))
        .reduce(f64::max)
        .map_or(block_top, |t| t.min(block_top))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(v: &[f64]) -> Components {
        Components::try_from(v.to_vec()).unwrap()
    }

    #[test]
    fn a_box_minus_a_circle_plus_a_smaller_circle() {
        let shapes = [
            Shape::Box {
                min: c(&[0.0, 0.0]),
                max: c(&[1.0, 1.0]),
                op: ShapeOp::Add,
            },
            Shape::Circle {
                centre: c(&[0.5, 0.5]),
                radius: 0.3,
                op: ShapeOp::Subtract,
            },
            Shape::Circle {
                centre: c(&[0.5, 0.5]),
                radius: 0.1,
                op: ShapeOp::Add,
            },
        ];
        let inside = |p: [f64; 2]| region_contains(&shapes, &p, 1e-12);
        assert!(inside([0.05, 0.05]) && inside([0.5, 0.5]) && inside([0.5, 0.81]));
        assert!(!inside([0.5, 0.7]) && !inside([1.1, 0.5]) && !inside([0.5, 0.5 + 0.15]));
        assert_eq!(region_top(&shapes, 1, 2.0), 1.0);
        assert_eq!(region_top(&shapes[1..], 1, 2.0), 0.6);
        // A region that starts by subtracting starts from the whole block.
        assert!(region_contains(&shapes[1..2], &[0.0, 0.0], 1e-12));
        assert!(!region_contains(&shapes[1..2], &[0.5, 0.5], 1e-12));
        assert!(region_contains(&[], &[0.0, 0.0], 1e-12));
    }
}
