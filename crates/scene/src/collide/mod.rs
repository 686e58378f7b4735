//! Collision queries between primitives: the thesis's engine (§6.3–6.5) and exact geometry.

mod box_box;
pub mod cover;
mod cylinder_box;
mod cylinder_cylinder;
pub(crate) mod exact;
mod objects;
pub mod plane;
mod sphere_box;
mod sphere_cylinder;
mod sphere_sphere;
mod thesis;

use std::str::FromStr;

use serde::{Deserialize, Serialize};
use trajeto_kin::Pose;

use crate::{Envelope, SceneError, Shape};
pub use objects::{ObjectCollision, collide_objects};

/// Which geometry answers collision queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The thesis's spherical envelopes and refinements (§6.3–6.5): fast and conservative
    /// (it may report contact where there is none, never the reverse).
    #[default]
    Thesis,
    /// Exact shapes (parry3d): the true minimum distance.
    Exact,
}

impl Engine {
    pub fn name(self) -> &'static str {
        match self {
            Engine::Thesis => "thesis",
            Engine::Exact => "exact",
        }
    }
}

impl FromStr for Engine {
    type Err = SceneError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "thesis" => Ok(Engine::Thesis),
            "exact" => Ok(Engine::Exact),
            _ => Err(SceneError::UnknownEngine { name: s.to_string() }),
        }
    }
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A primitive ready for both engines: its envelope, the thesis's refinement and parry's
/// shape, all in the primitive's own frame.
#[derive(Debug, Clone)]
pub(crate) struct Solid {
    pub envelope: Envelope,
    pub cover: cover::Cover,
    pub exact: exact::ExactSolid,
}

impl Solid {
    pub fn new(shape: &Shape) -> Self {
        Self { envelope: shape.envelope(), cover: cover::Cover::of(shape), exact: exact::ExactSolid::new(shape) }
    }

    /// The thesis's test: envelopes (§6.3), then the refinement for the pair (§6.4).
    pub fn meets_thesis(&self, pose: &Pose, other: &Solid, other_pose: &Pose, safety_mm: f64) -> bool {
        self.envelope.placed(pose).meets(&other.envelope.placed(other_pose), safety_mm)
            && thesis::covers_meet(&self.cover, pose, &other.cover, other_pose, safety_mm)
    }

    /// The exact minimum distance, mm (0 when touching or overlapping).
    pub fn distance_mm(&self, pose: &Pose, other: &Solid, other_pose: &Pose) -> f64 {
        self.exact.distance(pose, &other.exact, other_pose)
    }
}

/// True when two placed primitives are within `safety_mm` of each other, by `engine`.
///
/// Dimensions must be finite and non-negative (as `.def` files, cells and robot files make
/// them); a negative dimension is taken by its magnitude.
pub fn shapes_collide(a: &Shape, pose_a: &Pose, b: &Shape, pose_b: &Pose, safety_mm: f64, engine: Engine) -> bool {
    let (a, b) = (Solid::new(a), Solid::new(b));
    match engine {
        Engine::Thesis => a.meets_thesis(pose_a, &b, pose_b, safety_mm),
        Engine::Exact => a.distance_mm(pose_a, &b, pose_b) <= safety_mm,
    }
}

/// The exact minimum distance between two placed primitives, mm (0 when they touch or overlap).
pub fn shape_distance_mm(a: &Shape, pose_a: &Pose, b: &Shape, pose_b: &Pose) -> f64 {
    Solid::new(a).distance_mm(pose_a, &Solid::new(b), pose_b)
}
