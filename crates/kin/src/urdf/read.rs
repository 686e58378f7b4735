//! A URDF into a robot description (see the module's documentation for the rules).

use std::collections::HashMap;

use nalgebra::Vector3;
use trajeto_io::LineIndex;
use urdf_rs::{Geometry, JointType};

use super::mm_from_m;
use crate::chain::{Chain, Convention, GeneralChain, GeneralJoint};
use crate::description::{
    BodyPartDescription, DEFAULT_ACCEL_DEG_S2, DEFAULT_SPEED_DEG_S, JointDescription, JointGeometry, RobotDescription,
    default_home,
};
use crate::generated_body::ignore_pairs;
use crate::robot::{BodyPart, BodyShape};
use crate::{DOF, KinError, Pose, Robot, UrdfProblem, rpy_matrix};

/// ROS-Industrial's name for the flange link: the tip when several leaves tie.
const TOOL0: &str = "tool0";

/// The line of the first `<tag … name="name" …>` in `text` (urdf-rs keeps no positions).
fn element_line(text: &str, tag: &str, name: &str) -> Option<usize> {
    let open = format!("<{tag}");
    let (double, single) = (format!("name=\"{name}\""), format!("name='{name}'"));
    text.match_indices(&open).find_map(|(start, _)| {
        let rest = &text[start + open.len()..];
        let head = rest.split('>').next()?;
        let is_tag = rest.starts_with(|c: char| c.is_whitespace());
        let named = head.split_whitespace().map(|a| a.trim_end_matches('/')).any(|a| a == double || a == single);
        (is_tag && named).then(|| LineIndex::new(text).line_column(text, start).0)
    })
}

/// The robot a URDF describes; `file` names it in messages.
pub(crate) fn robot_from_urdf(text: &str, file: &str, tip: Option<&str>) -> Result<Robot, KinError> {
    let (description, notes) = description_from_urdf(text, file, tip)?;
    let mut robot = Robot::from_description(description, file)?;
    robot.notes = notes;
    Ok(robot)
}

/// The description of the arm a URDF describes, and notes on what was left out; `file`
/// names the URDF in messages and in the description, `tip` overrides the tip rule.
pub fn description_from_urdf(
    text: &str,
    file: &str,
    tip: Option<&str>,
) -> Result<(RobotDescription, Vec<String>), KinError> {
    let refuse = |problem: UrdfProblem| {
        let line = problem.element().and_then(|(tag, name)| element_line(text, tag, name));
        KinError::Urdf { file: file.to_string(), line, problem: Box::new(problem) }
    };
    let urdf = urdf_rs::read_from_string(text).map_err(|e| {
        let message = e.to_string().lines().next().unwrap_or_default().trim().to_string();
        refuse(UrdfProblem::NotXml { message })
    })?;
    let tree = Tree::new(&urdf).map_err(refuse)?;
    let tip = match tip {
        Some(name) => tree.link(name).ok_or_else(|| {
            refuse(UrdfProblem::UnknownTip {
                tip: name.to_string(),
                links: urdf.links.iter().map(|l| l.name.clone()).collect(),
            })
        })?,
        None => tree.default_tip().map_err(refuse)?,
    };
    let path = tree.path_to(tip);
    let (root, tip_name) = (urdf.links[tree.root].name.clone(), urdf.links[tip].name.clone());
    let mut movable: Vec<usize> = Vec::with_capacity(DOF);
    for &j in &path {
        let joint = &urdf.joints[j];
        if joint.joint_type == JointType::Fixed {
            continue;
        }
        check_joint(joint).map_err(refuse)?;
        if movable.len() == DOF {
            let (joint, root, tip) = (joint.name.clone(), root.clone(), tip_name.clone());
            return Err(refuse(UrdfProblem::SeventhJoint { joint, root, tip }));
        }
        movable.push(j);
    }
    if movable.len() < DOF {
        return Err(refuse(UrdfProblem::TooFewJoints { found: movable.len(), root, tip: tip_name }));
    }

    // Fixed joints fold into the next movable joint's origin, and after the last into the flange.
    let mut pending = Pose::IDENTITY;
    let mut joints = [GeneralJoint { origin: Pose::IDENTITY, axis: Vector3::z() }; DOF];
    let mut next = joints.iter_mut();
    for &j in &path {
        let joint = &urdf.joints[j];
        let origin = pending.compose(&origin_pose(&joint.origin));
        let axis = Vector3::from(*joint.axis.xyz);
        if !origin.is_finite() || axis.iter().any(|v| !v.is_finite()) {
            return Err(refuse(UrdfProblem::NotFinite { joint: joint.name.clone() }));
        }
        if joint.joint_type == JointType::Fixed {
            pending = origin;
            continue;
        }
        if axis.norm() < 1e-12 {
            return Err(refuse(UrdfProblem::ZeroAxis { joint: joint.name.clone() }));
        }
        // Six movable joints were counted above, so there is a slot for each.
        if let Some(slot) = next.next() {
            *slot = GeneralJoint { origin, axis };
        }
        pending = Pose::IDENTITY;
    }
    let general = GeneralChain::new(joints, pending)
        .ok_or_else(|| refuse(UrdfProblem::NotFinite { joint: urdf.joints[movable[0]].name.clone() }))?;
    let general_chain = Chain::General(general);
    let (chain, convention) = [Convention::Standard, Convention::Modified]
        .into_iter()
        .find_map(|c| general_chain.as_dh(c).map(|rows| (Chain::Dh { convention: c, rows }, Some(c))))
        .unwrap_or((general_chain, None));

    let joint_descriptions = movable
        .iter()
        .enumerate()
        .map(|(k, &j)| {
            let joint = &urdf.joints[j];
            let geometry = match &chain {
                Chain::Dh { rows, .. } => JointGeometry::Dh {
                    d_mm: rows[k].d_mm(),
                    a_mm: rows[k].a_mm(),
                    alpha_deg: rows[k].alpha_rad().to_degrees(),
                    theta_offset_deg: rows[k].theta_offset_rad().to_degrees(),
                    axis: None,
                },
                Chain::General(g) => {
                    let written = &joint.origin;
                    let position = written.xyz.map(mm_from_m);
                    // As written when no fixed joint folded into it; else the folded pose.
                    let origin = if g.joints()[k].origin == origin_pose(written) {
                        [
                            position[0],
                            position[1],
                            position[2],
                            written.rpy[0].to_degrees(),
                            written.rpy[1].to_degrees(),
                            written.rpy[2].to_degrees(),
                        ]
                    } else {
                        g.joints()[k].origin.to_array()
                    };
                    JointGeometry::General { origin, axis: *joint.axis.xyz }
                }
            };
            let velocity = joint.limit.velocity;
            JointDescription {
                name: joint.name.clone(),
                geometry,
                min_deg: joint.limit.lower.to_degrees(),
                max_deg: joint.limit.upper.to_degrees(),
                max_speed_deg_s: if velocity.is_finite() && velocity > 0.0 {
                    velocity.to_degrees()
                } else {
                    DEFAULT_SPEED_DEG_S
                },
                max_accel_deg_s2: DEFAULT_ACCEL_DEG_S2,
            }
        })
        .collect();

    let mut notes = Vec::new();
    let parts = tree.body(&urdf, &movable, &chain, &mut notes);
    let limits: [(f64, f64); DOF] =
        std::array::from_fn(|k| (urdf.joints[movable[k]].limit.lower, urdf.joints[movable[k]].limit.upper));
    let frames_at_home = chain.frames(&Pose::IDENTITY, &default_home(&limits));
    let ignore_pairs = ignore_pairs(&parts, &frames_at_home).into_iter().map(|(a, b)| [a, b]).collect();
    let flange = match &chain {
        Chain::General(g) if *g.flange() != Pose::IDENTITY => Some(g.flange().to_array()),
        _ => None,
    };
    let name = if urdf.name.trim().is_empty() { file.to_string() } else { urdf.name.clone() };
    let description = RobotDescription {
        name,
        description: format!("imported from {file} (URDF), {root} to {tip_name}"),
        convention,
        home_deg: None,
        base: [0.0; 6],
        tool: [0.0; 6],
        flange,
        ignore_pairs,
        joints: joint_descriptions,
        points: Vec::new(),
        body: parts.iter().map(BodyPartDescription::from).collect(),
    };
    Ok((description, notes))
}

/// Refuses what is not a revolute joint with limits.
fn check_joint(joint: &urdf_rs::Joint) -> Result<(), UrdfProblem> {
    let name = joint.name.clone();
    let limited =
        joint.limit.lower.is_finite() && joint.limit.upper.is_finite() && joint.limit.lower < joint.limit.upper;
    match joint.joint_type {
        JointType::Revolute if !limited => return Err(UrdfProblem::NoLimits { joint: name }),
        JointType::Continuous if !limited => return Err(UrdfProblem::ContinuousWithoutLimits { joint: name }),
        JointType::Revolute | JointType::Continuous => {}
        JointType::Prismatic => return Err(UrdfProblem::NotRevolute { joint: name, kind: "prismatic" }),
        JointType::Floating => return Err(UrdfProblem::NotRevolute { joint: name, kind: "floating" }),
        JointType::Planar => return Err(UrdfProblem::NotRevolute { joint: name, kind: "planar" }),
        JointType::Spherical => return Err(UrdfProblem::NotRevolute { joint: name, kind: "spherical" }),
        JointType::Fixed => {}
    }
    if let Some(mimic) = &joint.mimic {
        return Err(UrdfProblem::Mimic { joint: name, leader: mimic.joint.clone() });
    }
    Ok(())
}

/// `<origin xyz rpy>` in mm: `transl(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)`.
fn origin_pose(origin: &urdf_rs::Pose) -> Pose {
    let [roll, pitch, yaw] = *origin.rpy;
    Pose::from_parts(rpy_matrix(roll, pitch, yaw), Vector3::from(origin.xyz.map(mm_from_m)))
}

/// The links and joints as a tree.
struct Tree {
    root: usize,
    /// Link index by name.
    by_name: HashMap<String, usize>,
    /// The joint whose child each link is (none for the root).
    parent_joint: Vec<Option<usize>>,
    /// Parent link and child link of each joint.
    ends: Vec<(usize, usize)>,
    /// True for each joint that is not fixed.
    moves: Vec<bool>,
}

impl Tree {
    fn new(urdf: &urdf_rs::Robot) -> Result<Self, UrdfProblem> {
        let by_name: HashMap<String, usize> = urdf.links.iter().enumerate().map(|(i, l)| (l.name.clone(), i)).collect();
        let mut parent_joint: Vec<Option<usize>> = vec![None; urdf.links.len()];
        let mut ends = Vec::with_capacity(urdf.joints.len());
        for (j, joint) in urdf.joints.iter().enumerate() {
            let end = |end: &'static str, link: &str| {
                by_name.get(link).copied().ok_or_else(|| UrdfProblem::MissingLink {
                    joint: joint.name.clone(),
                    end,
                    link: link.to_string(),
                })
            };
            let (parent, child) = (end("parent", &joint.parent.link)?, end("child", &joint.child.link)?);
            if let Some(first) = parent_joint[child] {
                return Err(UrdfProblem::TwoParents {
                    link: joint.child.link.clone(),
                    first: urdf.joints[first].name.clone(),
                    second: joint.name.clone(),
                });
            }
            parent_joint[child] = Some(j);
            ends.push((parent, child));
        }
        let roots: Vec<usize> = (0..urdf.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        let moves = urdf.joints.iter().map(|j| j.joint_type != JointType::Fixed).collect();
        let tree = Self { root: roots.first().copied().unwrap_or(0), by_name, parent_joint, ends, moves };
        // One root, and every link reaches it (no loop).
        let reaches_root = |link: usize| {
            let mut at = link;
            for _ in 0..=urdf.links.len() {
                match tree.parent_joint[at] {
                    None => return at == tree.root,
                    Some(j) => at = tree.ends[j].0,
                }
            }
            false
        };
        if roots.len() != 1 || !(0..urdf.links.len()).all(reaches_root) {
            return Err(UrdfProblem::Roots { roots: roots.iter().map(|&l| urdf.links[l].name.clone()).collect() });
        }
        Ok(tree)
    }

    fn link(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The joints from the root to `link`, in order.
    fn path_to(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.parent_joint[at] {
            path.push(j);
            at = self.ends[j].0;
        }
        path.reverse();
        path
    }

    /// The leaf reached through the most movable joints; `tool0` on a tie.
    fn default_tip(&self) -> Result<usize, UrdfProblem> {
        let leaves = (0..self.parent_joint.len()).filter(|&l| !self.ends.iter().any(|(parent, _)| *parent == l));
        let counted: Vec<(usize, usize)> =
            leaves.map(|l| (l, self.path_to(l).iter().filter(|&&j| self.moves[j]).count())).collect();
        let most = counted.iter().map(|(_, n)| *n).max().unwrap_or(0);
        let best: Vec<usize> = counted.iter().filter(|(_, n)| *n == most).map(|(l, _)| *l).collect();
        match best.as_slice() {
            [one] => Ok(*one),
            _ => best.iter().copied().find(|&l| self.by_name.get(TOOL0) == Some(&l)).ok_or_else(|| {
                let mut candidates: Vec<String> =
                    self.by_name.iter().filter(|(_, l)| best.contains(l)).map(|(n, _)| n.clone()).collect();
                candidates.sort();
                UrdfProblem::AmbiguousTip { candidates, joints: most }
            }),
        }
    }

    /// Each link's pose at q = 0 in the root frame.
    fn zero_poses(&self, urdf: &urdf_rs::Robot) -> Vec<Pose> {
        (0..urdf.links.len())
            .map(|l| {
                self.path_to(l)
                    .iter()
                    .fold(Pose::IDENTITY, |pose, &j| pose.compose(&origin_pose(&urdf.joints[j].origin)))
            })
            .collect()
    }

    /// The frame each link moves with: the number of chain joints on its way from the root
    /// (0 for the base), or `None` for a link beyond a movable joint that is not on the chain.
    fn frame_of(&self, link: usize, movable: &[usize]) -> Option<usize> {
        let mut frame = 0;
        for j in self.path_to(link) {
            if let Some(k) = movable.iter().position(|&m| m == j) {
                frame = k + 1;
            } else if self.moves[j] {
                return None;
            }
        }
        Some(frame)
    }

    /// Box, cylinder, sphere and capsule collision geometry in the chain's frames (their
    /// poses at q = 0 relate a link to its frame); empty (to be generated) when a moving link
    /// has none.
    fn body(&self, urdf: &urdf_rs::Robot, movable: &[usize], chain: &Chain, notes: &mut Vec<String>) -> Vec<BodyPart> {
        let links = self.zero_poses(urdf);
        let frames = chain.zero_geometry().frames;
        // The name each frame's solids take: the chain link that carries them.
        let frame_names: Vec<String> = std::iter::once(self.root)
            .chain(movable.iter().map(|&j| self.ends[j].1))
            .map(|l| urdf.links[l].name.clone())
            .collect();
        let mut parts = Vec::new();
        let mut covered = [false; DOF + 1];
        for (l, link) in urdf.links.iter().enumerate() {
            let Some(frame) = self.frame_of(l, movable) else {
                if !link.collision.is_empty() {
                    notes.push(format!(
                        "link `{}` hangs from a movable joint off the chain: its collision geometry is left out",
                        link.name
                    ));
                }
                continue;
            };
            let in_frame = frames[frame].inverse().compose(&links[l]);
            for collision in &link.collision {
                let placed = in_frame.compose(&origin_pose(&collision.origin));
                let solids = solids(&collision.geometry, &placed);
                if solids.is_empty() {
                    if let Geometry::Mesh { filename, .. } = &collision.geometry {
                        notes.push(format!("link `{}`: mesh {filename} skipped (no mesh library)", link.name));
                    }
                    continue;
                }
                covered[frame] = true;
                parts.extend(solids.into_iter().map(|(shape, pose)| BodyPart {
                    link: frame_names[frame].clone(),
                    frame,
                    shape,
                    pose,
                    probe_points_mm: Vec::new(),
                    surface_mm: 0.0,
                }));
            }
        }
        let bare: Vec<&str> = (1..=DOF).filter(|&k| !covered[k]).map(|k| frame_names[k].as_str()).collect();
        if !bare.is_empty() {
            if !parts.is_empty() {
                notes.push(format!(
                    "links {} have no box, cylinder or sphere collision geometry: the body is generated from the links instead",
                    bare.join(", ")
                ));
            }
            return Vec::new();
        }
        parts
    }
}

/// A URDF geometry as trajeto's solids (a box from its corner, a cylinder from its base
/// circle, a capsule as a cylinder and two spheres), `placed` being its centre's pose; none
/// for a mesh.
fn solids(geometry: &Geometry, placed: &Pose) -> Vec<(BodyShape, Pose)> {
    let at = |x: f64, y: f64, z: f64| placed.compose(&Pose::from_translation(x, y, z));
    match geometry {
        Geometry::Box { size } => {
            let [x, y, z] = size.map(mm_from_m);
            vec![(BodyShape::Box { x_mm: x, y_mm: y, z_mm: z }, at(-x / 2.0, -y / 2.0, -z / 2.0))]
        }
        Geometry::Cylinder { radius, length } => {
            let (r, h) = (mm_from_m(*radius), mm_from_m(*length));
            vec![(BodyShape::Cylinder { radius_mm: r, height_mm: h }, at(0.0, 0.0, -h / 2.0))]
        }
        Geometry::Capsule { radius, length } => {
            let (r, h) = (mm_from_m(*radius), mm_from_m(*length));
            vec![
                (BodyShape::Cylinder { radius_mm: r, height_mm: h }, at(0.0, 0.0, -h / 2.0)),
                (BodyShape::Sphere { radius_mm: r }, at(0.0, 0.0, -h / 2.0)),
                (BodyShape::Sphere { radius_mm: r }, at(0.0, 0.0, h / 2.0)),
            ]
        }
        Geometry::Sphere { radius } => vec![(BodyShape::Sphere { radius_mm: mm_from_m(*radius) }, *placed)],
        Geometry::Mesh { .. } => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::element_line;

    #[test]
    fn an_element_is_found_by_its_tag_and_name() {
        let text = "<robot name=\"r\">\n  <link name='l1'/>\n  <joint_group name=\"j1\"/>\n  <joint type=\"revolute\" name=\"j1\">\n</robot>";
        assert_eq!(element_line(text, "link", "l1"), Some(2), "single quotes, self-closing");
        assert_eq!(element_line(text, "joint", "j1"), Some(4), "not the longer tag before it");
        assert_eq!(element_line(text, "joint", "j2"), None);
        assert_eq!(element_line(text, "link", "r"), None, "the robot's name is not a link's");
    }
}
