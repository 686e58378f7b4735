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
//! The generated `ignore_pairs` are the links that meet at a joint by construction (adjacent
//! links, and the two links on either side of one of zero length, as around a spherical
//! wrist), any pair already touching at home, and `tool` with the links that reach the flange.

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

/// The path's segments, a lone point as a segment of zero length.
fn segments(path: &[Vector3<f64>]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    if path.len() == 1 { vec![(path[0], path[0])] } else { path.windows(2).map(|w| (w[0], w[1])).collect() }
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
        if k == 0 && local.len() == 1 {
            part(
                BodyShape::Cylinder { radius_mm: radii[0], height_mm: radii[0] },
                Pose::from_parts(nalgebra::Matrix3::identity(), local[0]),
            );
            continue;
        }
        for p in &local {
            part(BodyShape::Sphere { radius_mm: radii[k] }, Pose::from_parts(nalgebra::Matrix3::identity(), *p));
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
    (body, ignore_pairs(robot, &paths, &radii))
}

/// Links that meet at a joint, touch at home, or reach the flange (with the tool).
fn ignore_pairs(
    robot: &Robot,
    zero_paths: &[Vec<Vector3<f64>>; DOF + 1],
    radii: &[f64; DOF + 1],
) -> Vec<(String, String)> {
    let home = robot.home();
    let frames = robot.chain().zero_geometry().frames;
    let moved = robot.link_frames_from(&Pose::IDENTITY, &home);
    let at_home: Vec<Vec<Vector3<f64>>> = zero_paths
        .iter()
        .enumerate()
        .map(|(k, path)| {
            path.iter().map(|p| moved[k].transform_point(&frames[k].inverse().transform_point(p))).collect()
        })
        .collect();
    let shares_point =
        |a: &[Vector3<f64>], b: &[Vector3<f64>]| a.iter().any(|p| b.iter().any(|q| (p - q).norm() < 1e-9));
    let clearance = |i: usize, j: usize| {
        let d = segments(&at_home[i])
            .iter()
            .flat_map(|(p0, p1)| {
                segments(&at_home[j]).into_iter().map(move |(q0, q1)| segment_distance(p0, p1, &q0, &q1))
            })
            .fold(f64::INFINITY, f64::min);
        d - (radii[i] + radii[j]) * (1.0 + TOUCH_MARGIN)
    };
    let mut pairs = Vec::new();
    for i in 0..=DOF {
        for j in i + 1..=DOF {
            if j == i + 1 || shares_point(&zero_paths[i], &zero_paths[j]) || clearance(i, j) < 0.0 {
                pairs.push((link_name(i), link_name(j)));
            }
        }
    }
    let flange = zero_paths[DOF].last().copied().unwrap_or_default();
    for (k, path) in zero_paths.iter().enumerate() {
        if path.iter().any(|p| (p - flange).norm() < 1e-9) {
            pairs.push((link_name(k), TOOL.to_string()));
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
