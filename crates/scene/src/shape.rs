//! The primitives of §6.1.1 and the placement of an object in its parent.

use serde::{Deserialize, Serialize};
use trajeto_kin::{BodyShape, Pose};

use crate::Envelope;

/// A primitive solid, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// Centred on its origin.
    Sphere { radius_mm: f64 },
    /// Origin at the centre of the base circle, axis along +z; height 0 is a disc.
    Cylinder { radius_mm: f64, height_mm: f64 },
    /// The thesis's "pavê": origin at a corner, sides along +x (depth), +y (width) and
    /// +z (length).
    Box { x_mm: f64, y_mm: f64, z_mm: f64 },
}

/// The name of a primitive's kind, as reports write it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    Sphere,
    Cylinder,
    Box,
}

impl Shape {
    pub fn kind(&self) -> ShapeKind {
        match self {
            Shape::Sphere { .. } => ShapeKind::Sphere,
            Shape::Cylinder { .. } => ShapeKind::Cylinder,
            Shape::Box { .. } => ShapeKind::Box,
        }
    }

    /// The dimensions with their names as the thesis's files order them.
    pub fn dimensions_mm(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Shape::Sphere { radius_mm } => vec![("radius", radius_mm)],
            Shape::Cylinder { radius_mm, height_mm } => vec![("radius", radius_mm), ("height", height_mm)],
            Shape::Box { x_mm, y_mm, z_mm } => vec![("x", x_mm), ("y", y_mm), ("z", z_mm)],
        }
    }

    /// The first dimension that is negative or not finite, by name.
    pub fn invalid_dimension(&self) -> Option<(&'static str, f64)> {
        self.dimensions_mm().into_iter().find(|(_, v)| !v.is_finite() || *v < 0.0)
    }

    /// The spherical envelope of §6.3 in the shape's own frame: the sphere itself;
    /// centre (0, 0, h/2) and radius ½√(h² + 4R²) for a cylinder (eqs. 6.1–6.2); centre
    /// (p/2, l/2, h/2) and radius ½√(p² + l² + h²) for a box (eqs. 6.3–6.4).
    pub fn envelope(&self) -> Envelope {
        match *self {
            Shape::Sphere { radius_mm } => Envelope::new([0.0, 0.0, 0.0].into(), radius_mm),
            Shape::Cylinder { radius_mm, height_mm } => Envelope::new(
                [0.0, 0.0, height_mm / 2.0].into(),
                0.5 * (height_mm * height_mm + 4.0 * radius_mm * radius_mm).sqrt(),
            ),
            Shape::Box { x_mm, y_mm, z_mm } => Envelope::new(
                [x_mm / 2.0, y_mm / 2.0, z_mm / 2.0].into(),
                0.5 * (x_mm * x_mm + y_mm * y_mm + z_mm * z_mm).sqrt(),
            ),
        }
    }
}

impl From<BodyShape> for Shape {
    fn from(shape: BodyShape) -> Self {
        match shape {
            BodyShape::Sphere { radius_mm } => Shape::Sphere { radius_mm },
            BodyShape::Cylinder { radius_mm, height_mm } => Shape::Cylinder { radius_mm, height_mm },
            BodyShape::Box { x_mm, y_mm, z_mm } => Shape::Box { x_mm, y_mm, z_mm },
        }
    }
}

/// Where an object sits in its parent: position (mm) and roll-pitch-yaw `[ψ, θ, φ]` (deg),
/// `R = rotz(φ)·roty(θ)·rotx(ψ)`.
///
/// The numbers are kept as they were written, so that a file written back holds the same
/// numbers (a rotation matrix read back into angles would not always give them).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Placement {
    pub xyz_mm: [f64; 3],
    /// `[ψ, θ, φ]`; `.def` files list them in the order φ, θ, ψ (Table 6.1).
    pub rpy_deg: [f64; 3],
}

impl Placement {
    pub const IDENTITY: Placement = Placement { xyz_mm: [0.0; 3], rpy_deg: [0.0; 3] };

    /// From `[x, y, z, ψ, θ, φ]` (mm, deg), the order robot and cell files use.
    pub fn from_array(v: [f64; 6]) -> Self {
        Self { xyz_mm: [v[0], v[1], v[2]], rpy_deg: [v[3], v[4], v[5]] }
    }

    pub fn to_array(&self) -> [f64; 6] {
        let ([x, y, z], [psi, theta, phi]) = (self.xyz_mm, self.rpy_deg);
        [x, y, z, psi, theta, phi]
    }

    pub fn pose(&self) -> Pose {
        Pose::from_array(self.to_array())
    }

    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}
