//! The thesis's engine (§6.3–6.4): envelopes first, then the refinement for the pair of
//! primitive kinds.

use trajeto_kin::Pose;

use super::box_box::box_box;
use super::cover::{Ball, Cover};
use super::cylinder_box::cylinder_box;
use super::cylinder_cylinder::cylinder_cylinder;
use super::sphere_box::sphere_box;
use super::sphere_cylinder::sphere_cylinder;
use super::sphere_sphere::sphere_sphere;

/// True when the refinements of two primitives meet; `a` and `b` are placed by `pose_a` and
/// `pose_b` in a common frame.
pub(crate) fn covers_meet(a: &Cover, pose_a: &Pose, b: &Cover, pose_b: &Pose, safety_mm: f64) -> bool {
    let b_from_a = pose_b.inverse().compose(pose_a);
    match (a, b) {
        (Cover::Sphere(ball), _) => ball_meets(&moved(ball, &b_from_a), b, safety_mm),
        (_, Cover::Sphere(ball)) => ball_meets(&moved(ball, &b_from_a.inverse()), a, safety_mm),
        (Cover::Cylinder(ca), Cover::Cylinder(cb)) => cylinder_cylinder(ca, &b_from_a, cb, safety_mm),
        (Cover::Cylinder(c), Cover::Box(slices)) => cylinder_box(c, &b_from_a, slices, safety_mm),
        (Cover::Box(slices), Cover::Cylinder(c)) => cylinder_box(c, &b_from_a.inverse(), slices, safety_mm),
        (Cover::Box(sa), Cover::Box(sb)) => box_box(sa, &b_from_a, sb, safety_mm),
    }
}

fn moved(ball: &Ball, to: &Pose) -> Ball {
    Ball { centre: to.transform_point(&ball.centre), radius: ball.radius }
}

/// `ball` is given in `target`'s frame.
fn ball_meets(ball: &Ball, target: &Cover, safety_mm: f64) -> bool {
    match target {
        Cover::Sphere(other) => sphere_sphere(ball, other, safety_mm),
        Cover::Cylinder(c) => sphere_cylinder(ball, c, safety_mm),
        Cover::Box(slices) => sphere_box(ball, slices, safety_mm),
    }
}
