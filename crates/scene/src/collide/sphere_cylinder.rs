//! §6.4.2: the sphere's centre is projected on the cylinder's axis (clamped to the axis
//! segment) and the cylinder replaced by a sphere of its radius there.
//!
//! This is exactly a test against the capsule around the axis, which holds the cylinder, so
//! it never misses a contact; it can report one near the rims of the end faces.

use super::cover::{Ball, CoverCylinder};
use super::sphere_sphere::sphere_sphere;

/// `ball` is given in the cylinder's frame.
#[inline]
pub(crate) fn sphere_cylinder(ball: &Ball, cylinder: &CoverCylinder, safety_mm: f64) -> bool {
    let axis = cylinder.top - cylinder.base;
    let length_sq = axis.norm_squared();
    let t = if length_sq > 0.0 { ((ball.centre - cylinder.base).dot(&axis) / length_sq).clamp(0.0, 1.0) } else { 0.0 };
    let nearest = Ball { centre: cylinder.base + axis * t, radius: cylinder.radius };
    sphere_sphere(ball, &nearest, safety_mm)
}
