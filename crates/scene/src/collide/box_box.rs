//! §6.4.6: both boxes are cut into cylinders, and those into balls.

use trajeto_kin::Pose;

use super::cover::CoverCylinder;
use super::cylinder_box::cylinder_box;

/// `b_from_a` places box `a`'s frame in box `b`'s.
pub(crate) fn box_box(a: &[CoverCylinder], b_from_a: &Pose, b: &[CoverCylinder], safety_mm: f64) -> bool {
    a.iter().any(|slice| cylinder_box(slice, b_from_a, b, safety_mm))
}
