//! §6.4.5: the box is cut into cylinders and each tested against the cylinder, ball by ball.

use trajeto_kin::Pose;

use super::cover::CoverCylinder;
use super::cylinder_cylinder::cylinder_cylinder;

/// `box_from_cylinder` places the cylinder's frame in the box's.
pub(crate) fn cylinder_box(
    cylinder: &CoverCylinder,
    box_from_cylinder: &Pose,
    slices: &[CoverCylinder],
    safety_mm: f64,
) -> bool {
    slices.iter().any(|s| cylinder_cylinder(cylinder, box_from_cylinder, s, safety_mm))
}
