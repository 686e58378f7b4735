//! Exact geometry on parry3d-f64. Since 0.26 parry is built on glam (through `glamx`), not
//! nalgebra: this is the one module where our nalgebra poses become parry's.
//!
//! Parry's shapes are centred, which ours are not:
//! - a box is a cuboid of half its extents, moved by those half extents from its corner;
//! - a cylinder is parry's, which is centred and along y: it is turned by rotx(90°) (y → z)
//!   and moved up by half its height;
//! - a disc (height 0) is a cylinder of half height 0. Its support map is still well defined
//!   (the rim), and the distance and intersection queries are tested on discs below.

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::Pose as ParryPose;
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, Shape as ParryShape};
use trajeto_kin::Pose;

use crate::Shape;

/// A primitive as parry sees it, and where it sits in the primitive's frame.
#[derive(Debug, Clone)]
pub(crate) struct ExactSolid {
    shape: ExactShape,
    offset: Pose,
}

#[derive(Debug, Clone)]
enum ExactShape {
    Ball(Ball),
    Cylinder(Cylinder),
    Cuboid(Cuboid),
}

impl ExactSolid {
    pub fn new(shape: &Shape) -> Self {
        // Dimensions are checked non-negative where shapes are made; `abs` turns −0 into +0,
        // which parry's constructors insist on.
        match *shape {
            Shape::Sphere { radius_mm } => {
                Self { shape: ExactShape::Ball(Ball::new(radius_mm.abs())), offset: Pose::IDENTITY }
            }
            Shape::Cylinder { radius_mm, height_mm } => Self {
                shape: ExactShape::Cylinder(Cylinder::new(height_mm.abs() / 2.0, radius_mm.abs())),
                offset: Pose::from_xyz_rpy(0.0, 0.0, height_mm / 2.0, 90.0, 0.0, 0.0),
            },
            Shape::Box { x_mm, y_mm, z_mm } => {
                let half = Vector3::new(x_mm.abs(), y_mm.abs(), z_mm.abs()) / 2.0;
                Self {
                    shape: ExactShape::Cuboid(Cuboid::new([half.x, half.y, half.z].into())),
                    offset: Pose::from_translation(half.x, half.y, half.z),
                }
            }
        }
    }

    fn parry_shape(&self) -> &dyn ParryShape {
        match &self.shape {
            ExactShape::Ball(b) => b,
            ExactShape::Cylinder(c) => c,
            ExactShape::Cuboid(c) => c,
        }
    }

    /// The minimum distance between the two solids, 0 when they touch or overlap.
    pub fn distance(&self, pose: &Pose, other: &ExactSolid, other_pose: &Pose) -> f64 {
        let p1 = to_parry(&pose.compose(&self.offset));
        let p2 = to_parry(&other_pose.compose(&other.offset));
        // Every pair of these convex shapes is supported; were one not, reporting contact is
        // the safe answer.
        query::distance(&p1, self.parry_shape(), &p2, other.parry_shape()).map_or(0.0, |d| d.distance.max(0.0))
    }
}

/// Our pose as parry's: the rotation through a unit quaternion, the position as is.
fn to_parry(pose: &Pose) -> ParryPose {
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(pose.rotation));
    ParryPose::from(Isometry3::from_parts(Translation3::from(pose.position_mm), rotation))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(shape: Shape) -> ExactSolid {
        ExactSolid::new(&shape)
    }

    #[test]
    fn conversion_keeps_position_and_orientation() {
        let pose = Pose::from_xyz_rpy(10.0, -20.0, 30.0, 15.0, -40.0, 120.0);
        let p = to_parry(&pose);
        let local = parry3d_f64::math::Vector::new(1.0, 2.0, 3.0);
        let moved = p * local;
        let expect = pose.transform_point(&Vector3::new(1.0, 2.0, 3.0));
        assert!((Vector3::new(moved.x, moved.y, moved.z) - expect).norm() < 1e-12);
    }

    #[test]
    fn box_is_offset_from_its_corner() {
        let cube = solid(Shape::Box { x_mm: 10.0, y_mm: 10.0, z_mm: 10.0 });
        let ball = solid(Shape::Sphere { radius_mm: 1.0 });
        let d = cube.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(15.0, 5.0, 5.0));
        assert!((d - 4.0).abs() < 1e-9, "{d}");
        let d = cube.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(-3.0, 5.0, 5.0));
        assert!((d - 2.0).abs() < 1e-9, "{d}");
    }

    #[test]
    fn cylinder_stands_on_its_base_along_z() {
        let cyl = solid(Shape::Cylinder { radius_mm: 5.0, height_mm: 20.0 });
        let ball = solid(Shape::Sphere { radius_mm: 1.0 });
        let above = cyl.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(0.0, 0.0, 23.0));
        assert!((above - 2.0).abs() < 1e-9, "{above}");
        let beside = cyl.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(0.0, 9.0, 19.0));
        assert!((beside - 3.0).abs() < 1e-9, "{beside}");
        let below = cyl.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(0.0, 0.0, -1.5));
        assert!((below - 0.5).abs() < 1e-9, "{below}");
    }

    #[test]
    fn zero_height_disc_has_a_rim_and_a_face() {
        let disc = solid(Shape::Cylinder { radius_mm: 10.0, height_mm: 0.0 });
        let ball = solid(Shape::Sphere { radius_mm: 1.0 });
        let over = disc.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(3.0, 0.0, 4.0));
        assert!((over - 3.0).abs() < 1e-9, "{over}");
        let beside = disc.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(14.0, 0.0, 0.0));
        assert!((beside - 3.0).abs() < 1e-9, "{beside}");
        assert_eq!(disc.distance(&Pose::IDENTITY, &ball, &Pose::from_translation(5.0, 0.0, 0.5)), 0.0);
        // Two crossed discs.
        let other = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 90.0, 0.0, 0.0);
        assert_eq!(disc.distance(&Pose::IDENTITY, &disc, &other), 0.0);
        let apart = disc.distance(&Pose::IDENTITY, &disc, &Pose::from_translation(0.0, 0.0, 2.5));
        assert!((apart - 2.5).abs() < 1e-9, "{apart}");
    }
}
