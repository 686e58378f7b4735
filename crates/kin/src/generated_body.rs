//! A body for a robot whose description gives none, so that the robot/robot and cell tests
//! work on any arm.
//!
//! Each link is a capsule along its offsets: from where it leaves its joint's axis, along the
//! joint's own offset, to the next joint's axis (a DH row's d along the axis and a across the
//! common normal; a general chain's origin offset), as cylinders joined by spheres; a link
//! of zero length is a sphere. The base is the segment from the base origin to joint 1's
//! axis, or a disc. Radii are fractions of the arm's size (the sum of its offsets),
//! [`RADIUS_FRACTIONS`], thinner towards the wrist.
//!
//! The generated `ignore_pairs` are adjacent links, any pair already touching at home (links
//! that meet at a joint touch in every pose: the two links on either side of one of zero
//! length, as around a spherical wrist), and `tool` with the links that reach the flange.
//! A URDF's body of primitives gets its pairs by the same rule.

use nalgebra::{Rotation3, Vector3};

use crate::chain::{Chain, Convention};
use crate::geometry::segment_distance;
use crate::robot::{BodyPart, BodyShape};
use crate::{DOF, Pose, Robot};

/// Radius of the base and of links 1 to 6, as a fraction of the arm's size.
pub const RADIUS_FRACTIONS: [f64; DOF + 1] = [0.06, 0.05, 0.045, 0.04, 0.035, 0.03, 0.025];

/// Two capsules closer than this fraction of their radii count as touching at home (the
/// thesis's engine covers cylinders with spheres, which reach a little beyond them).
const TOUCH_MARGIN: f64 = 0.25;

/// The name the collision tests give the cell's tool.
const TOOL: &str = "tool";

/// Link names of a generated body: `base`, `link1` … `link6`.
fn link_name(k: usize) -> String {
    if k == 0 { "base".to_string() } else { format!("link{k}") }
}

/// Each link's path at q = 0 in the base frame, consecutive repeats removed.
fn paths(robot: &Robot) -> [Vec<Vector3<f64>>; DOF + 1] {
    let chain = robot.chain();
    let g = chain.zero_geometry();
    // Where a link leaves joint k's axis: after a standard row's rise along it, after a
    // modified row's rise (frame k's origin), at a general joint's origin.
    let leaves: [Vector3<f64>; DOF] = std::array::from_fn(|k| match chain {
        Chain::Dh { convention: Convention::Standard, rows } => g.points[k] + g.axes[k] * rows[k].d_mm(),
        Chain::Dh { convention: Convention::Modified, .. } => g.frames[k + 1].position_mm,
        Chain::General(_) => g.points[k],
    });
    let flange = g.frames[DOF].position_mm;
    let on_axis = |k: usize| if k < DOF { g.points[k] } else { flange };
    std::array::from_fn(|k| {
        let raw =
            if k == 0 { vec![Vector3::zeros(), g.points[0]] } else { vec![g.points[k - 1], leaves[k - 1], on_axis(k)] };
        let mut path: Vec<Vector3<f64>> = Vec::with_capacity(raw.len());
        for p in raw {
            if path.last().is_none_or(|last| (last - p).norm() > 1e-9) {
                path.push(p);
            }
        }
        path
    })
}

/// The body and its ignore pairs.
pub(crate) fn generate(robot: &Robot) -> (Vec<BodyPart>, Vec<(String, String)>) {
    let paths = paths(robot);
    let size_mm = paths.iter().flat_map(|p| p.windows(2).map(|w| (w[1] - w[0]).norm())).sum::<f64>().max(1.0);
    let radii = RADIUS_FRACTIONS.map(|f| f * size_mm);
    let frames = robot.chain().zero_geometry().frames;
    let mut body = Vec::new();
    for (k, path) in paths.iter().enumerate() {
        let to_frame = frames[k].inverse();
        let local: Vec<Vector3<f64>> = path.iter().map(|p| to_frame.transform_point(p)).collect();
        let mut part = |shape, pose| {
            body.push(BodyPart {
                link: link_name(k),
                frame: k,
                shape,
                pose,
                probe_points_mm: Vec::new(),
                surface_mm: 0.0,
            })
        };
        let at = |p: Vector3<f64>| Pose::from_parts(nalgebra::Matrix3::identity(), p);
        if k == 0 && local.len() == 1 {
            part(BodyShape::Cylinder { radius_mm: radii[0], height_mm: radii[0] }, at(local[0]));
            continue;
        }
        for p in &local {
            part(BodyShape::Sphere { radius_mm: radii[k] }, at(*p));
        }
        for w in local.windows(2) {
            let along = w[1] - w[0];
            let turn = Rotation3::rotation_between(&Vector3::z(), &along)
                .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
            part(
                BodyShape::Cylinder { radius_mm: radii[k], height_mm: along.norm() },
                Pose::from_parts(*turn.matrix(), w[0]),
            );
        }
    }
    let pairs = ignore_pairs(&body, &robot.chain().frames(&Pose::IDENTITY, &robot.home()));
    (body, pairs)
}

/// A capsule that holds a solid, in the solid's frame: a sphere's centre, a cylinder's axis,
/// a box's long axis through its middle, and the radius about it (as the planar test's
/// default probes).
fn bounding_capsule(shape: &BodyShape) -> (Vector3<f64>, Vector3<f64>, f64) {
    match *shape {
        BodyShape::Sphere { radius_mm } => (Vector3::zeros(), Vector3::zeros(), radius_mm),
        BodyShape::Cylinder { radius_mm, height_mm } => {
            (Vector3::zeros(), Vector3::new(0.0, 0.0, height_mm), radius_mm)
        }
        BodyShape::Box { x_mm, y_mm, z_mm } => {
            let dims = [x_mm, y_mm, z_mm];
            let long = (0..3).max_by(|&a, &b| dims[a].total_cmp(&dims[b])).unwrap_or(0);
            let centre = Vector3::new(x_mm, y_mm, z_mm) / 2.0;
            let half = Vector3::ith(long, dims[long] / 2.0);
            let others: f64 = (0..3).filter(|&i| i != long).map(|i| dims[i] * dims[i]).sum();
            (centre - half, centre + half, 0.5 * others.sqrt())
        }
    }
}

/// The link pairs a body's self-collision test skips: links on the same or adjacent frames,
/// links whose solids already touch at home (their bounding capsules, with
/// [`TOUCH_MARGIN`]: links that meet at a joint touch in every pose), and `tool` with every
/// link that reaches the flange. `frames` are the frames at home.
pub(crate) fn ignore_pairs(parts: &[BodyPart], frames: &[Pose; DOF + 1]) -> Vec<(String, String)> {
    let capsules: Vec<(Vector3<f64>, Vector3<f64>, f64)> = parts
        .iter()
        .map(|part| {
            let (a, b, r) = bounding_capsule(&part.shape);
            let place = frames[part.frame.min(DOF)].compose(&part.pose);
            (place.transform_point(&a), place.transform_point(&b), r)
        })
        .collect();
    let flange = frames[DOF].position_mm;
    let mut pairs: Vec<(String, String)> = Vec::new();
    let mut add = |a: &str, b: &str| {
        let known = pairs.iter().any(|(x, y)| (x == a && y == b) || (x == b && y == a));
        if a != b && !known {
            pairs.push((a.to_string(), b.to_string()));
        }
    };
    for (i, p) in parts.iter().enumerate() {
        let (a, b, r) = capsules[i];
        if segment_distance(&a, &b, &flange, &flange) < r * (1.0 + TOUCH_MARGIN) {
            add(&p.link, TOOL);
        }
        for (j, q) in parts.iter().enumerate().skip(i + 1) {
            let (c, d, s) = capsules[j];
            let touching = segment_distance(&a, &b, &c, &d) < (r + s) * (1.0 + TOUCH_MARGIN);
            if p.frame.abs_diff(q.frame) <= 1 || touching {
                add(&p.link, &q.link);
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_puma_gets_a_capsule_per_link_and_the_wrist_pairs() {
        let robot = Robot::load("../../examples/robots/puma560.toml").unwrap();
        assert!(robot.body_generated());
        let links: std::collections::BTreeSet<&str> = robot.body().iter().map(|b| b.link.as_str()).collect();
        assert_eq!(links.len(), 7, "{links:?}");
        let pairs = robot.ignore_pairs();
        for pair in [("link4", "link6"), ("link6", "tool"), ("base", "link1")] {
            assert!(pairs.iter().any(|(a, b)| (a.as_str(), b.as_str()) == pair), "{pair:?} in {pairs:?}");
        }
        assert!(!pairs.iter().any(|(a, b)| (a.as_str(), b.as_str()) == ("base", "link3")), "{pairs:?}");
    }
}
