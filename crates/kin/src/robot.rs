//! A robot arm: six revolute joints over one kinematic chain, its points of interest and
//! body, and where it is mounted.
//!
//! A [`Robot`] is valid by construction: it is built from a [`RobotDescription`] and edited
//! only through setters that check their values and keep its cached data right, so a control
//! loop that calibrates the DH rows at run time cannot leave it inconsistent. Its [`Mounting`]
//! (base and tool) is kept apart from the arm's model: a cell sets it, and setting it touches
//! nothing else.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use trajeto_io::{Disk, Source, TEXT_FILE_LIMIT, decode_utf8, toml_problem};

use crate::chain::{Chain, DhRow};
use crate::description::RobotDescription;
use crate::ik::ClosedForm;
use crate::{DOF, Invalid, JointVector, KinError, NoClosedForm, Pose};

/// One revolute joint: its name, limits and speed. Its geometry is its row of the
/// [`Chain`].
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub min_rad: f64,
    pub max_rad: f64,
    /// Top speed, rad/s.
    pub max_speed_rad_s: f64,
    /// Top acceleration, rad/s².
    pub max_accel_rad_s2: f64,
}

impl Joint {
    /// True when `q_rad` lies within the limits (inclusive).
    pub fn within_limits(&self, q_rad: f64) -> bool {
        q_rad >= self.min_rad && q_rad <= self.max_rad
    }
}

/// Where an arm stands and what it holds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mounting {
    /// World from robot base: the thesis's base correction (`Rta`, and `Rta·Vta` as position).
    pub base: Pose,
    /// Flange (the last frame of the chain) to tool centre point.
    pub tool: Pose,
}

/// A point of interest of the local-vector model (§4.2.2): `O(j) = O(parent) + MT(frame)·V_j`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointOfInterest {
    pub name: String,
    /// Index of the parent point in [`Robot::points`]; `None` for O(0), which is the base
    /// origin (`MT(1)·Vta`).
    pub parent: Option<usize>,
    /// `k` in `MT(k)`: 1 is the base, `k + 1` moves with joint `k`.
    pub frame: usize,
    /// The local vector `V_j` at the zero configuration, mm.
    pub vector_mm: Vector3<f64>,
}

/// The shape of one part of the robot's body, in the frame it is attached to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum BodyShape {
    /// Centred on the part's origin.
    Sphere { radius_mm: f64 },
    /// Origin at the centre of the base circle, axis along +z.
    Cylinder { radius_mm: f64, height_mm: f64 },
    /// Origin at a corner, extending along +x +y +z.
    Box { x_mm: f64, y_mm: f64, z_mm: f64 },
}

/// One solid of the robot's body, attached to a link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPart {
    /// The link name used in collision reports (`base`, `link1`, …); several parts may share it.
    pub link: String,
    /// Frame the part moves with: 0 is the base, `k` is frame `k` (after joint `k`).
    pub frame: usize,
    pub shape: BodyShape,
    /// Placement of the shape in that frame.
    pub pose: Pose,
    /// Points along the part's axis, in the part's frame, for the thesis's planar-panel test
    /// (§6.5): the distance from each to the panel less `surface_mm` must stay positive.
    pub probe_points_mm: Vec<Vector3<f64>>,
    /// `L` of eq. 6.13: distance from the probe points to the part's surface, mm.
    pub surface_mm: f64,
}

/// A 6-axis revolute manipulator. In JSON it is its [`RobotDescription`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RobotDescription", into = "RobotDescription")]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) description: String,
    pub(crate) joints: [Joint; DOF],
    pub(crate) chain: Chain,
    /// Home configuration, rad.
    pub(crate) home: JointVector,
    pub(crate) mounting: Mounting,
    /// Axis of each joint at the zero configuration, in the base frame (local-vector model).
    /// A cache of `chain`.
    pub(crate) axes: [Vector3<f64>; DOF],
    /// Points of interest O0…, in the order they are computed; empty when the description
    /// gives none.
    pub(crate) points: Vec<PointOfInterest>,
    pub(crate) body: Vec<BodyPart>,
    /// True when the description gave no body and `body` was generated from the links.
    pub(crate) body_generated: bool,
    /// Link pairs that can never touch and are skipped by the self-collision test: the
    /// description's first, then those of a generated body.
    pub(crate) ignore_pairs: Vec<(String, String)>,
    /// How many of `ignore_pairs` the description gave.
    pub(crate) own_ignore_pairs: usize,
    /// What a reader (a URDF's) left out or assumed, for `robot show`.
    pub(crate) notes: Vec<String>,
    /// Rotation of the flange (in the base frame) at the zero configuration; the
    /// local-vector model's `MT(7)` is relative to it. A cache of `chain`.
    pub(crate) zero_flange_rotation: Matrix3<f64>,
    /// The closed-form inverse's geometry, or why there is none. A cache of `chain`.
    pub(crate) closed_form: Result<ClosedForm, NoClosedForm>,
}

const BUILTIN: [(&str, &str); 2] = [
    ("manutec-r3", include_str!("../../../robots/manutec-r3.toml")),
    ("kraft", include_str!("../../../robots/kraft.toml")),
];

impl Robot {
    /// Names of the robots embedded in the binary.
    pub fn builtin_names() -> impl Iterator<Item = &'static str> {
        BUILTIN.iter().map(|(n, _)| *n)
    }

    /// True when `name` is a built-in robot's name (in any case).
    pub fn is_builtin(name: &str) -> bool {
        Self::builtin_names().any(|n| n.eq_ignore_ascii_case(name))
    }

    /// True when `name` is to be read as a file's path rather than a built-in's name: it is
    /// not a built-in name and has a directory separator or an extension in it.
    pub fn names_a_file(name: &str) -> bool {
        !Self::is_builtin(name) && name.contains(['/', '\\', '.'])
    }

    /// A robot embedded in the binary: `manutec-r3` or `kraft`.
    pub fn builtin(name: &str) -> Result<Robot, KinError> {
        let (_, text) = BUILTIN
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .ok_or_else(|| KinError::UnknownRobot { name: name.to_string(), known: Self::builtin_names().collect() })?;
        Self::from_toml_str(text, &format!("<builtin {name}>"))
    }

    /// A built-in name, or else a description file (`.toml`) or URDF (`.urdf`) on disk.
    pub fn load(name_or_path: &str) -> Result<Robot, KinError> {
        Self::load_from(&Disk::unbounded(), name_or_path)
    }

    /// A built-in name, or else a description file or URDF read through `source`.
    pub fn load_from(source: &dyn Source, name_or_path: &str) -> Result<Robot, KinError> {
        Self::load_with_tip(source, name_or_path, None)
    }

    /// [`Robot::load_from`], with the URDF's tip link chosen by name instead of by the rule
    /// of [`crate::urdf`] (the leaf reached through the most movable joints, `tool0` on a
    /// tie). A tip for anything but a URDF is an error.
    pub fn load_with_tip(source: &dyn Source, name_or_path: &str, tip: Option<&str>) -> Result<Robot, KinError> {
        let path = Path::new(name_or_path);
        let urdf = crate::urdf::is_urdf_path(path);
        if let Some(tip) = tip.filter(|_| !urdf) {
            return Err(KinError::TipOfNonUrdf { robot: name_or_path.to_string(), tip: tip.to_string() });
        }
        if Self::is_builtin(name_or_path) || (!Self::names_a_file(name_or_path) && !source.is_file(path)) {
            // A bare word that is not a file: the user meant a built-in name.
            return Self::builtin(name_or_path);
        }
        let text = decode_utf8(source.read(path, TEXT_FILE_LIMIT)?, path)?;
        if urdf {
            return crate::urdf::robot_from_urdf(&text, name_or_path, tip);
        }
        Self::from_toml_str(&text, name_or_path)
    }

    /// Parses a description; `file` names it in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Robot, KinError> {
        let description: RobotDescription = toml::from_str(text).map_err(|e| {
            let (line, column, message) = toml_problem(text, &e);
            KinError::Description { file: file.to_string(), line, column, message }
        })?;
        Self::from_description(description, file)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// One line saying what the robot is.
    pub fn description(&self) -> &str {
        &self.description
    }

    pub fn joints(&self) -> &[Joint; DOF] {
        &self.joints
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Home configuration, rad.
    pub fn home(&self) -> JointVector {
        self.home
    }

    pub fn mounting(&self) -> &Mounting {
        &self.mounting
    }

    /// Axis of each joint at the zero configuration, in the base frame (local-vector model).
    pub fn axes(&self) -> &[Vector3<f64>; DOF] {
        &self.axes
    }

    /// Points of interest O0…, in the order they are computed; empty when the description
    /// gives none.
    pub fn points(&self) -> &[PointOfInterest] {
        &self.points
    }

    pub fn body(&self) -> &[BodyPart] {
        &self.body
    }

    /// True when the description gave no body and [`Robot::body`] was generated from the
    /// links: per link a capsule (cylinders joined by spheres) along the link's offsets, its
    /// radius a fraction of the arm's size, thinner towards the wrist (see
    /// [`crate::generated_body`]).
    pub fn body_generated(&self) -> bool {
        self.body_generated
    }

    /// What the reader of the robot's file left out or assumed (a URDF's mesh geometry, say).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Why the robot has no closed-form inverse kinematics, if it has none.
    pub fn closed_form_refusal(&self) -> Option<&NoClosedForm> {
        self.closed_form.as_ref().err()
    }

    /// Link pairs that can never touch and are skipped by the self-collision test.
    pub fn ignore_pairs(&self) -> &[(String, String)] {
        &self.ignore_pairs
    }

    /// Rotation of the flange in the base frame at q = 0.
    pub fn zero_flange_rotation(&self) -> &Matrix3<f64> {
        &self.zero_flange_rotation
    }

    /// Sets where the robot stands and what it holds.
    pub fn set_mounting(&mut self, mounting: Mounting) {
        self.mounting = mounting;
    }

    pub fn with_mounting(mut self, mounting: Mounting) -> Self {
        self.mounting = mounting;
        self
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize, KinError> {
        self.joints.iter().position(|j| j.name == name).ok_or_else(|| KinError::UnknownJoint {
            robot: self.name.clone(),
            name: name.to_string(),
            valid: self.joints.iter().map(|j| j.name.clone()).collect(),
        })
    }

    /// Sets joint `index`'s (0-based) limits, rad: finite, `min ≤ max`.
    pub fn set_joint_limits(&mut self, index: usize, min_rad: f64, max_rad: f64) -> Result<(), KinError> {
        let joint = self.joints.get(index).ok_or(KinError::NoJoint { index })?;
        let invalid = |problem| KinError::Invalid { origin: format!("robot `{}`", self.name), problem };
        if !(min_rad.is_finite() && max_rad.is_finite()) {
            return Err(invalid(Invalid::JointNotFinite {
                joint: index + 1,
                name: joint.name.clone(),
                field: "limits",
            }));
        }
        if min_rad > max_rad {
            return Err(invalid(Invalid::LimitsReversed {
                joint: index + 1,
                name: joint.name.clone(),
                min_deg: min_rad.to_degrees(),
                max_deg: max_rad.to_degrees(),
            }));
        }
        let joint = &mut self.joints[index];
        joint.min_rad = min_rad;
        joint.max_rad = max_rad;
        Ok(())
    }

    /// Replaces joint `index`'s (0-based) row of a DH chain, e.g. after a calibration; the
    /// caches (axes, closed form, a generated body) are recomputed.
    pub fn set_dh_row(&mut self, index: usize, row: DhRow) -> Result<(), KinError> {
        let joint = self.joints.get(index).ok_or(KinError::NoJoint { index })?;
        let (name, origin) = (joint.name.clone(), format!("robot `{}`", self.name));
        if !row.is_finite() {
            let problem = Invalid::JointNotFinite { joint: index + 1, name, field: "DH row" };
            return Err(KinError::Invalid { origin, problem });
        }
        let Chain::Dh { rows, .. } = &mut self.chain else {
            return Err(KinError::Invalid { origin, problem: Invalid::NotADhTable { joint: index + 1, name } });
        };
        rows[index] = row;
        self.refresh_caches();
        Ok(())
    }

    /// Recomputes what is derived from the chain.
    pub(crate) fn refresh_caches(&mut self) {
        let zero = self.chain.zero_geometry();
        self.zero_flange_rotation = zero.frames[DOF].rotation;
        self.axes = zero.axes;
        self.closed_form = crate::ik::closed_form(&self.chain);
        if self.body_generated {
            let (body, pairs) = crate::generated_body::generate(self);
            self.body = body;
            self.ignore_pairs.truncate(self.own_ignore_pairs);
            self.ignore_pairs.extend(pairs);
        }
    }

    /// Checks the count and finiteness of `q_deg` and converts it to radians.
    pub fn joints_from_deg(&self, q_deg: &[f64]) -> Result<JointVector, KinError> {
        if q_deg.len() != DOF {
            return Err(KinError::WrongJointCount { expected: DOF, got: q_deg.len() });
        }
        let mut q = [0.0; DOF];
        for (i, (&v, out)) in q_deg.iter().zip(q.iter_mut()).enumerate() {
            if !v.is_finite() {
                return Err(KinError::JointNotFinite { joint: i + 1, value: v });
            }
            *out = v.to_radians();
        }
        Ok(q)
    }

    /// The first joint outside its limits, as an error naming it.
    pub fn check_limits(&self, q: &JointVector) -> Result<(), KinError> {
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            if !v.is_finite() {
                return Err(KinError::JointNotFinite { joint: i + 1, value: v });
            }
            if !j.within_limits(v) {
                return Err(KinError::OutOfLimit {
                    joint: i + 1,
                    value_deg: v.to_degrees(),
                    min_deg: j.min_rad.to_degrees(),
                    max_deg: j.max_rad.to_degrees(),
                });
            }
        }
        Ok(())
    }

    /// Clamps every joint into its limits; returns which joints were clamped.
    pub fn clamp_to_limits(&self, q: &mut JointVector) -> [bool; DOF] {
        let mut clamped = [false; DOF];
        for ((j, v), c) in self.joints.iter().zip(q.iter_mut()).zip(clamped.iter_mut()) {
            let held = v.clamp(j.min_rad, j.max_rad);
            *c = held != *v;
            *v = held;
        }
        clamped
    }

    /// Index of the point of interest with this name.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load() {
        for name in Robot::builtin_names() {
            let r = Robot::builtin(name).unwrap();
            assert_eq!(r.joints().len(), DOF);
        }
    }

    #[test]
    fn unknown_robot_names_the_known_ones() {
        let e = Robot::builtin("puma560").unwrap_err().to_string();
        assert!(e.contains("puma560") && e.contains("manutec-r3") && e.contains("kraft"), "{e}");
        let e = Robot::load("puma560").unwrap_err();
        assert!(matches!(e, KinError::UnknownRobot { .. }), "{e:?}");
    }

    #[test]
    fn a_missing_file_is_not_found() {
        let e = Robot::load("no/such/robot.toml").unwrap_err();
        assert_eq!(e.kind(), trajeto_io::ErrorKind::NotFound, "{e:?}");
    }

    #[test]
    fn missing_dh_field_names_line_and_field() {
        let text = include_str!("../../../robots/manutec-r3.toml").replacen("d_mm = 665.0\n", "", 1);
        let e = Robot::from_toml_str(&text, "r.toml").unwrap_err();
        let KinError::Description { line, message, .. } = &e else { panic!("{e:?}") };
        assert!(message.contains("d_mm"), "{message}");
        assert!(*line > 1);
    }

    #[test]
    fn unknown_field_is_rejected_with_its_position() {
        let text = format!("{}\nwheels = 4\n", include_str!("../../../robots/kraft.toml"));
        let e = Robot::from_toml_str(&text, "k.toml").unwrap_err().to_string();
        assert!(e.starts_with("k.toml:") && e.contains("wheels"), "{e}");
    }

    #[test]
    fn limits_name_the_joint() {
        let r = Robot::builtin("manutec-r3").unwrap();
        let q = r.joints_from_deg(&[0.0, 0.0, 0.0, 0.0, 121.0, 0.0]).unwrap();
        let e = r.check_limits(&q).unwrap_err();
        assert!(matches!(e, KinError::OutOfLimit { joint: 5, .. }), "{e:?}");
    }

    #[test]
    fn setters_check_and_keep_the_caches_right() {
        let mut r = Robot::builtin("manutec-r3").unwrap();
        assert!(r.set_joint_limits(1, 1.0, -1.0).is_err());
        assert!(r.set_joint_limits(1, f64::NAN, 1.0).is_err());
        r.set_joint_limits(1, -1.0, 1.0).unwrap();
        assert_eq!(r.joints()[1].min_rad, -1.0);
        let row = r.chain().dh_rows().unwrap()[5];
        r.set_dh_row(5, DhRow::new(row.d_mm(), row.a_mm(), row.alpha_rad(), std::f64::consts::FRAC_PI_2)).unwrap();
        assert!((r.zero_flange_rotation() - r.base_from_flange(&[0.0; DOF]).rotation).abs().max() < 1e-15);
        assert!(r.set_dh_row(0, DhRow::new(f64::NAN, 0.0, 0.0, 0.0)).is_err());
        assert!(matches!(r.set_joint_limits(6, 0.0, 1.0), Err(KinError::NoJoint { index: 6 })));
        let e = r.joint_index("R9").unwrap_err().to_string();
        assert!(e.contains("R9") && e.contains("R1, R2, R3, R4, R5, R6"), "{e}");
    }

    #[test]
    fn json_is_the_description() {
        let r = Robot::builtin("kraft").unwrap();
        let json = serde_json::to_string(&r).unwrap();
        let back: Robot = serde_json::from_str(&json).unwrap();
        assert_eq!(back.name(), "kraft");
        let q = [0.1, 1.0, -1.2, 0.3, 0.2, -0.4];
        assert!((back.tcp_pose(&q).position_mm - r.tcp_pose(&q).position_mm).norm() < 1e-9);
    }
}
