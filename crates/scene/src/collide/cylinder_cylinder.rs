//! §6.4.4: both cylinders are cut into balls and the balls tested two by two, after their
//! envelopes.

use trajeto_kin::Pose;

use super::cover::{Ball, CoverCylinder};
use super::sphere_sphere::sphere_sphere;
use crate::Envelope;

/// `b_from_a` places `a`'s frame in `b`'s.
pub(crate) fn cylinder_cylinder(a: &CoverCylinder, b_from_a: &Pose, b: &CoverCylinder, safety_mm: f64) -> bool {
    if !a.envelope.placed(b_from_a).meets(&b.envelope, safety_mm) {
        return false;
    }
    a.balls.iter().any(|ball| {
        let ball = Ball { centre: b_from_a.transform_point(&ball.centre), radius: ball.radius };
        Envelope::new(ball.centre, ball.radius).meets(&b.envelope, safety_mm)
            && b.balls.iter().any(|other| sphere_sphere(&ball, other, safety_mm))
    })
}
