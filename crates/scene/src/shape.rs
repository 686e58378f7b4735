//! The primitives of §6.1.1 and the placement of an object in its parent.

use serde::{Deserialize, Serialize};
use trajeto_kin::{BodyShape, MAX_COORDINATE_MM, Pose};

use crate::Envelope;

/// Largest dimension of a primitive, mm (a kilometre).
pub const MAX_DIMENSION_MM: f64 = 1e6;

/// Smallest radius of a sphere or cylinder, mm: below it a solid is a point or a line.
pub const MIN_RADIUS_MM: f64 = 1e-6;

/// The range a radius must lie in, as messages say it.
pub const RADIUS_RANGE: &str = "a radius is from 1e-6 to 1e6 mm";
/// The range a length must lie in.
pub const LENGTH_RANGE: &str = "a length is from 0 to 1e6 mm";
/// The range a position must lie in.
pub const POSITION_RANGE: &str = "a position is within ±1e6 mm";
/// The range an angle must lie in.
pub const ANGLE_RANGE: &str = "an angle is a finite number of degrees";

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

    /// The first dimension out of its range: its name, value and the range.
    pub fn invalid_dimension(&self) -> Option<(&'static str, f64, &'static str)> {
        self.dimensions_mm().into_iter().find_map(|(name, v)| {
            let (ok, range) = if name == "radius" {
                ((MIN_RADIUS_MM..=MAX_DIMENSION_MM).contains(&v), RADIUS_RANGE)
            } else {
                ((0.0..=MAX_DIMENSION_MM).contains(&v), LENGTH_RANGE)
            };
            (!ok).then_some((name, v, range))
        })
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
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

    /// The first number out of its range: its name, value and the range.
    pub fn invalid_value(&self) -> Option<(&'static str, f64, &'static str)> {
        const NAMES: [&str; 6] = ["x", "y", "z", "ψ", "θ", "φ"];
        let position = self.xyz_mm.iter().map(|&v| (v, v.abs() <= MAX_COORDINATE_MM, POSITION_RANGE));
        let angles = self.rpy_deg.iter().map(|&v| (v, v.is_finite(), ANGLE_RANGE));
        NAMES
            .into_iter()
            .zip(position.chain(angles))
            .find_map(|(name, (v, ok, range))| (!ok).then_some((name, v, range)))
    }
}
