//! The axes of a scene and the faces of its domain box. A face is named in space ("x_min" ..
//! "z_max") and parsed once, when the scene is read; [`Face::on`] places it on the axes of one
//! scene, whose vectors have 2 or 3 components.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How a 2D scene sits in 3D space: "xy" maps (a, b) to (a, b, 0); "yz" maps (a, b) to
/// (0, a, b), the paper's y-z slice. A 3D scene is "xy".
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    #[default]
    Xy,
    Yz,
}

/// An axis of space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

/// The axes of a scene's vectors, in order: (x, y) or (y, z) in 2D, (x, y, z) in 3D.
pub fn scene_axes(dimension: usize, plane: Plane) -> &'static [Axis] {
    match (dimension, plane) {
        (2, Plane::Yz) => &[Axis::Y, Axis::Z],
        (2, _) => &[Axis::X, Axis::Y],
        _ => &[Axis::X, Axis::Y, Axis::Z],
    }
}

/// One face of the domain box as a scene names it: `{axis}_min` or `{axis}_max`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Face {
    pub axis: Axis,
    /// false: the min face, true: the max face.
    pub upper: bool,
}

impl Face {
    pub const ALL: [Face; 6] = [
        Face::new(Axis::X, false),
        Face::new(Axis::X, true),
        Face::new(Axis::Y, false),
        Face::new(Axis::Y, true),
        Face::new(Axis::Z, false),
        Face::new(Axis::Z, true),
    ];

    pub const fn new(axis: Axis, upper: bool) -> Self {
        Face { axis, upper }
    }

    pub fn name(self) -> &'static str {
        const NAMES: [&str; 6] = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];
        NAMES[self.axis as usize * 2 + self.upper as usize]
    }

    /// This face on the axes of a scene; `None` if its axis is not one of them (x in a "yz"
    /// scene, z in an "xy" one).
    pub fn on(self, dimension: usize, plane: Plane) -> Option<DomainFace> {
        scene_axes(dimension, plane)
            .iter()
            .position(|&a| a == self.axis)
            .map(|axis| DomainFace {
                axis,
                upper: self.upper,
            })
    }

    /// The faces of a scene's domain, comma-separated: "y_min, y_max, z_min, z_max".
    pub fn list(faces: impl IntoIterator<Item = Face>) -> String {
        faces
            .into_iter()
            .map(Face::name)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for Face {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`Face::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownFace(pub String);

impl fmt::Display for UnknownFace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown face `{}`; faces are {}",
            self.0,
            Face::list(Face::ALL)
        )
    }
}

impl FromStr for Face {
    type Err = UnknownFace;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Face::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| UnknownFace(name.to_string()))
    }
}

impl TryFrom<String> for Face {
    type Error = UnknownFace;

    fn try_from(name: String) -> Result<Self, Self::Error> {
        name.parse()
    }
}

impl From<Face> for String {
    fn from(face: Face) -> String {
        face.name().to_string()
    }
}

/// A face on the axes of one scene: `axis` indexes the scene's vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DomainFace {
    pub axis: usize,
    /// false: the min face, true: the max face.
    pub upper: bool,
}

impl DomainFace {
    /// +1 if the inward normal points along +axis.
    pub fn inward_sign(self) -> f64 {
        if self.upper {
            -1.0
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_faces() {
        for face in Face::ALL {
            assert_eq!(face.name().parse::<Face>(), Ok(face));
        }
        let err = "top".parse::<Face>().unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown face `top`; faces are x_min, x_max, y_min, y_max, z_min, z_max"
        );
    }

    #[test]
    fn a_face_sits_on_the_axes_of_its_scene() {
        let z_max = Face::new(Axis::Z, true);
        let on = |d, p| z_max.on(d, p);
        assert_eq!(
            on(2, Plane::Yz),
            Some(DomainFace {
                axis: 1,
                upper: true
            })
        );
        assert_eq!(on(3, Plane::Xy).map(|f| f.axis), Some(2));
        assert_eq!(on(2, Plane::Xy), None);
        assert_eq!(Face::new(Axis::X, false).on(2, Plane::Yz), None);
    }
}
