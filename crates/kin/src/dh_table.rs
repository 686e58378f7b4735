//! Writing any chain as a DH table, when it can be one: the frames are rebuilt from the joint
//! axes at q = 0 (z along each axis, x along the common normals), the table is read off them,
//! and it is kept only if its flange matches the chain's own to rounding.
//!
//! A standard table needs joint 1's axis to be the base's z axis and the flange's x axis to
//! cross joint 6's axis at a right angle; a modified one needs joint 1's axis to cross the
//! base's x axis at a right angle and the flange to sit on joint 6's axis with its z along
//! it. A URDF whose base or tool frame is placed otherwise (or whose joints turn about
//! negative axes where DH would need positive ones) stays a general chain.

use nalgebra::Vector3;

use crate::chain::{Chain, Convention, DhRow};
use crate::geometry::{Line, PARALLEL, signed_angle};
use crate::{DOF, JointVector, Pose};

/// A frame being built: axes and origin.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: Vector3<f64>,
    z: Vector3<f64>,
    o: Vector3<f64>,
}

/// How close the prerequisites must hold before a table is tried (the final check is on the
/// flange, at [`FLANGE_TOLERANCE_MM`] and [`FLANGE_TOLERANCE`]).
const DIRECTION_SLACK: f64 = 1e-9;
const LENGTH_SLACK_MM: f64 = 1e-6;

/// The DH table's flange must match the chain's to this, mm…
pub const FLANGE_TOLERANCE_MM: f64 = 1e-9;
/// …and in every rotation entry to this.
pub const FLANGE_TOLERANCE: f64 = 1e-11;

/// Configurations the flanges are compared at (rad), besides q = 0.
const PROBES: [JointVector; 3] =
    [[0.3, -0.7, 1.1, -1.9, 0.5, 2.3], [-2.1, 1.3, -0.4, 0.8, -1.6, -0.9], [1.0, 2.0, -2.5, 3.0, 1.2, -3.0]];

impl Chain {
    /// This arm as a DH table in `convention`, if one describes it exactly (same joint angles,
    /// same base and flange frames).
    pub fn as_dh(&self, convention: Convention) -> Option<[DhRow; DOF]> {
        let g = self.zero_geometry();
        let lines: [Line; DOF] = std::array::from_fn(|k| Line::new(g.points[k], g.axes[k]));
        let flange = g.frames[DOF];
        let rows = match convention {
            Convention::Standard => standard_rows(&lines, &flange)?,
            Convention::Modified => modified_rows(&lines, &flange)?,
        };
        let table = Chain::Dh { convention, rows };
        let matches = |q: &JointVector| {
            let (a, b) = (self.walk(&Pose::IDENTITY, q, |_, _, _| {}), table.walk(&Pose::IDENTITY, q, |_, _, _| {}));
            let (a, b) = (a.pose(), b.pose());
            (a.position_mm - b.position_mm).norm() <= FLANGE_TOLERANCE_MM
                && (a.rotation - b.rotation).abs().max() <= FLANGE_TOLERANCE
        };
        (matches(&[0.0; DOF]) && PROBES.iter().all(matches)).then_some(rows)
    }
}

/// The frame on `next` after `frame` (whose z lies along the previous axis): x along the
/// common normal from the previous axis to `next`, origin where it meets `next`. Parallel
/// axes take the normal through the frame's origin; for one axis along the other, the
/// frame's own x and origin.
fn along_common_normal(frame: &Frame, next: &Line) -> (Vector3<f64>, Frame) {
    let here = Line::new(frame.o, frame.z);
    let (foot_here, foot_next) = here.closest_points(next);
    let normal = foot_next - foot_here;
    let x = if normal.norm() > LENGTH_SLACK_MM {
        normal.normalize()
    } else if !here.is_parallel(next) {
        frame.z.cross(&next.dir).normalize()
    } else {
        frame.x
    };
    (foot_here, Frame { x, z: next.dir, o: foot_next })
}

/// Standard rows: frame i has its z on joint i + 1's axis; frame 0 is the base, frame 6 the
/// flange.
fn standard_rows(lines: &[Line; DOF], flange: &Pose) -> Option<[DhRow; DOF]> {
    let base = Frame { x: Vector3::x(), z: Vector3::z(), o: Vector3::zeros() };
    if (lines[0].dir - base.z).norm() > DIRECTION_SLACK || lines[0].distance_to(&base.o) > LENGTH_SLACK_MM {
        return None;
    }
    let mut rows = [DhRow::new(0.0, 0.0, 0.0, 0.0); DOF];
    let mut frame = base;
    for (i, next) in lines.iter().enumerate().skip(1) {
        let (foot, after) = along_common_normal(&frame, next);
        rows[i - 1] = standard_row(&frame, &foot, &after);
        frame = after;
    }
    let last = Frame {
        x: flange.rotation.column(0).into_owned(),
        z: flange.rotation.column(2).into_owned(),
        o: flange.position_mm,
    };
    let foot = last.o - last.x * (last.o - frame.o).dot(&last.x);
    if last.x.dot(&frame.z).abs() > DIRECTION_SLACK || lines[DOF - 1].distance_to(&foot) > LENGTH_SLACK_MM {
        return None;
    }
    rows[DOF - 1] = standard_row(&frame, &foot, &last);
    Some(rows)
}

/// The standard row from `before` to `after`, with `foot` where the common normal leaves
/// `before`'s z axis.
fn standard_row(before: &Frame, foot: &Vector3<f64>, after: &Frame) -> DhRow {
    row(
        (foot - before.o).dot(&before.z),
        (after.o - foot).dot(&after.x),
        signed_angle(&after.x, &before.z, &after.z),
        signed_angle(&before.z, &before.x, &after.x),
    )
}

/// A row with the rounding noise of the construction (1e-15 mm, 1e-16 rad) set to zero, so
/// that a table written out reads `a_mm = 0.0`; small enough to leave the flange unmoved.
fn row(d_mm: f64, a_mm: f64, alpha_rad: f64, theta_offset_rad: f64) -> DhRow {
    let length = |v: f64| if v.abs() < 1e-10 { 0.0 } else { v };
    let angle = |v: f64| if v.abs() < 1e-13 { 0.0 } else { v };
    DhRow::new(length(d_mm), length(a_mm), angle(alpha_rad), angle(theta_offset_rad))
}

/// Modified rows: frame i has its z on joint i's axis, its x along the common normal to joint
/// i + 1's; row i holds the normal that leads to joint i (`a_{i−1}`, `α_{i−1}`), and `d_i`
/// and the offset of θ_i.
fn modified_rows(lines: &[Line; DOF], flange: &Pose) -> Option<[DhRow; DOF]> {
    let mut frame = Frame { x: Vector3::x(), z: Vector3::z(), o: Vector3::zeros() };
    // Where the normal from the previous frame meets this joint's axis.
    let x_axis = Line::new(frame.o, frame.x);
    let (_, mut hit) = x_axis.closest_points(&lines[0]);
    if lines[0].dir.dot(&frame.x).abs() > DIRECTION_SLACK || x_axis.distance(&lines[0]) > LENGTH_SLACK_MM {
        return None;
    }
    let mut rows = [DhRow::new(0.0, 0.0, 0.0, 0.0); DOF];
    for i in 0..DOF {
        let z = lines[i].dir;
        let (o, x) = if i + 1 < DOF {
            let next = &lines[i + 1];
            let here = Line::new(hit, z);
            let (foot_here, foot_next) = here.closest_points(next);
            let normal = foot_next - foot_here;
            let x = if normal.norm() > LENGTH_SLACK_MM {
                normal.normalize()
            } else if next.dir.cross(&z).norm() > PARALLEL {
                z.cross(&next.dir).normalize()
            } else {
                frame.x
            };
            (foot_here, x)
        } else {
            let o = flange.position_mm;
            if (flange.rotation.column(2) - z).norm() > DIRECTION_SLACK || lines[i].distance_to(&o) > LENGTH_SLACK_MM {
                return None;
            }
            (o, flange.rotation.column(0).into_owned())
        };
        rows[i] = row(
            (o - hit).dot(&z),
            (hit - frame.o).dot(&frame.x),
            signed_angle(&frame.x, &frame.z, &z),
            signed_angle(&z, &frame.x, &x),
        );
        frame = Frame { x, z, o };
        if i + 1 < DOF {
            hit = Line::new(frame.o, frame.x).closest_points(&lines[i + 1]).1;
        }
    }
    Some(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;

    /// Every DH robot, written as a general chain, reads back as a table of its own
    /// convention with the same flange (the rows may differ where DH leaves a choice).
    #[test]
    fn dh_tables_survive_a_trip_through_a_general_chain() {
        let mut robots: Vec<Robot> = Robot::builtin_names().map(|n| Robot::builtin(n).unwrap()).collect();
        for name in ["puma560", "ur5", "ur10", "kr5", "irb140", "random-mdh"] {
            robots.push(Robot::load(&format!("../../examples/robots/{name}.toml")).unwrap());
        }
        for robot in robots {
            let convention = robot.chain().convention().unwrap();
            let general = Chain::General(robot.chain().to_general());
            assert!(general.as_dh(convention).is_some(), "{} as {convention:?}", robot.name());
        }
    }

    /// KUKA turns joint 1 about −z: no standard table has that base.
    #[test]
    fn a_negative_first_axis_is_not_standard_dh() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let mut general = robot.chain().to_general();
        let mut joints = *general.joints();
        joints[0].axis = -Vector3::z();
        general = crate::chain::GeneralChain::new(joints, *general.flange()).unwrap();
        assert!(Chain::General(general).as_dh(Convention::Standard).is_none());
    }
}
