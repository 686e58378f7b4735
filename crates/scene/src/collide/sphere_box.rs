//! §6.4.3: the box is cut into cylinders (see [`super::cover`]) and the sphere tested against
//! each with the sphere–cylinder test.

use super::cover::{Ball, CoverCylinder};
use super::sphere_cylinder::sphere_cylinder;

/// `ball` is given in the box's frame.
pub(crate) fn sphere_box(ball: &Ball, slices: &[CoverCylinder], safety_mm: f64) -> bool {
    let envelope = crate::Envelope::new(ball.centre, ball.radius);
    slices.iter().any(|s| s.envelope.meets(&envelope, safety_mm) && sphere_cylinder(ball, s, safety_mm))
}
