//! Robot descriptions: DH rows, joint limits, base and tool, the local-vector points of
//! interest and the link shapes, loaded from TOML (`robots/*.toml`).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

use crate::source::toml_error_position;
use crate::{DOF, JointVector, KinError, Pose};

/// One row of the standard Denavit-Hartenberg table (Annex I.1):
/// `A_i = rotz(θ_i + offset) · transz(d) · transx(a) · rotx(α)`.
///
/// The sine and cosine of α are kept with it so that forward kinematics computes only the
/// joint angles' trigonometry; fields are read through accessors to keep them in step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    d_mm: f64,
    a_mm: f64,
    alpha_rad: f64,
    theta_offset_rad: f64,
    pub(crate) sin_alpha: f64,
    pub(crate) cos_alpha: f64,
}

impl DhRow {
    pub fn new(d_mm: f64, a_mm: f64, alpha_rad: f64, theta_offset_rad: f64) -> Self {
        let (sin_alpha, cos_alpha) = alpha_rad.sin_cos();
        // Exact zeros for the multiples of 90° that DH tables are made of.
        let snap = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        Self { d_mm, a_mm, alpha_rad, theta_offset_rad, sin_alpha: snap(sin_alpha), cos_alpha: snap(cos_alpha) }
    }
    pub fn d_mm(&self) -> f64 {
        self.d_mm
    }
    pub fn a_mm(&self) -> f64 {
        self.a_mm
    }
    pub fn alpha_rad(&self) -> f64 {
        self.alpha_rad
    }
    pub fn theta_offset_rad(&self) -> f64 {
        self.theta_offset_rad
    }
}

/// A revolute joint: its DH row, limits and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub dh: DhRow,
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum BodyShape {
    /// Centred on the part's origin.
    Sphere { radius_mm: f64 },
    /// Origin at the centre of the base circle, axis along +z.
    Cylinder { radius_mm: f64, height_mm: f64 },
    /// Origin at a corner, extending along +x +y +z.
    Box { x_mm: f64, y_mm: f64, z_mm: f64 },
}

/// One solid of the robot's body, attached to a DH link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPart {
    /// The link name used in collision reports (`base`, `link1`, …); several parts may share it.
    pub link: String,
    /// DH frame the part moves with: 0 is the base, `k` is frame `k` (after joint `k`).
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

/// A 6-axis revolute manipulator.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: String,
    pub description: String,
    pub joints: Vec<Joint>,
    /// Home configuration, rad.
    pub home: JointVector,
    /// World from robot base: the thesis's base correction (`Rta`, and `Rta·Vta` as position).
    pub base: Pose,
    /// Flange (DH frame 6) to tool centre point.
    pub tool: Pose,
    /// Axis of each joint at the zero configuration, in the base frame (local-vector model).
    pub axes: [Vector3<f64>; DOF],
    /// Points of interest O0…, in the order they are computed.
    pub points: Vec<PointOfInterest>,
    /// Rotation of DH frame 6 (in the base frame) at the zero configuration; the
    /// local-vector model's `MT(7)` is relative to it.
    zero_flange_rotation: Matrix3<f64>,
    pub body: Vec<BodyPart>,
    /// Link pairs that can never touch and are skipped by the self-collision test.
    pub ignore_pairs: Vec<(String, String)>,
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

    /// A robot embedded in the binary: `manutec-r3` or `kraft`.
    pub fn builtin(name: &str) -> Result<Robot, KinError> {
        let (_, text) =
            BUILTIN.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).ok_or_else(|| KinError::UnknownRobot {
                name: name.to_string(),
                known: Self::builtin_names().collect::<Vec<_>>().join(", "),
            })?;
        Self::from_toml_str(text, &format!("<builtin {name}>"))
    }

    /// A robot from a description file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Robot, KinError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| KinError::Io { file: path.display().to_string(), reason: e.to_string() })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// A built-in name, or else a path to a description file.
    pub fn load(name_or_path: &str) -> Result<Robot, KinError> {
        if Self::builtin_names().any(|n| n.eq_ignore_ascii_case(name_or_path)) {
            return Self::builtin(name_or_path);
        }
        if Path::new(name_or_path).exists() || name_or_path.ends_with(".toml") {
            return Self::from_file(name_or_path);
        }
        Self::builtin(name_or_path)
    }

    /// Parses a description; `file` names it in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Robot, KinError> {
        let raw: description::RobotFile = toml::from_str(text).map_err(|e| {
            let (line, column) = toml_error_position(text, &e);
            KinError::Description { file: file.to_string(), line, column, message: e.message().to_string() }
        })?;
        raw.into_robot(file)
    }

    /// Checks the count and finiteness of `q_deg` and converts it to radians.
    pub fn joints_from_deg(&self, q_deg: &[f64]) -> Result<JointVector, KinError> {
        if q_deg.len() != DOF {
            return Err(KinError::WrongJointCount { expected: DOF, got: q_deg.len() });
        }
        let mut q = [0.0; DOF];
        for (i, (&v, out)) in q_deg.iter().zip(q.iter_mut()).enumerate() {
            if !v.is_finite() {
                return Err(KinError::NotFinite { what: format!("joint {}", i + 1), value: v });
            }
            *out = v.to_radians();
        }
        Ok(q)
    }

    /// The first joint outside its limits, as an error naming it.
    pub fn check_limits(&self, q: &JointVector) -> Result<(), KinError> {
        for (i, (j, &v)) in self.joints.iter().zip(q).enumerate() {
            if !v.is_finite() {
                return Err(KinError::NotFinite { what: format!("joint {}", i + 1), value: v });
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

    /// Rotation of DH frame 6 in the base frame at q = 0.
    pub fn zero_flange_rotation(&self) -> &Matrix3<f64> {
        &self.zero_flange_rotation
    }

    /// Index of the point of interest with this name.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }
}

/// The on-disk TOML format, converted into [`Robot`] after validation.
mod description {
    use super::*;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct RobotFile {
        name: String,
        #[serde(default)]
        description: String,
        home_deg: [f64; DOF],
        /// `x y z ψ θ φ` (mm, deg).
        #[serde(default)]
        base: [f64; 6],
        #[serde(default)]
        tool: [f64; 6],
        joint: Vec<JointEntry>,
        point: Vec<PointEntry>,
        #[serde(default)]
        body: Vec<BodyEntry>,
        #[serde(default)]
        ignore_pairs: Vec<[String; 2]>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct JointEntry {
        name: String,
        d_mm: f64,
        a_mm: f64,
        alpha_deg: f64,
        #[serde(default)]
        theta_offset_deg: f64,
        min_deg: f64,
        max_deg: f64,
        max_speed_deg_s: f64,
        max_accel_deg_s2: f64,
        /// Joint axis at the zero configuration in the base frame (local-vector model).
        axis: [f64; 3],
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct PointEntry {
        name: String,
        /// Parent point name; absent for the first point (the base origin).
        parent: Option<String>,
        frame: usize,
        vector_mm: [f64; 3],
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct BodyEntry {
        link: String,
        frame: usize,
        shape: BodyShape,
        #[serde(default)]
        pose: [f64; 6],
        #[serde(default)]
        probe_points_mm: Vec<[f64; 3]>,
        #[serde(default)]
        surface_mm: f64,
    }

    impl RobotFile {
        pub(super) fn into_robot(self, file: &str) -> Result<Robot, KinError> {
            let invalid = |message: String| KinError::InvalidRobot { file: file.to_string(), message };
            let mut numbers =
                self.home_deg.iter().chain(&self.base).chain(&self.tool).copied().chain(self.joint.iter().flat_map(
                    |j| [j.d_mm, j.a_mm, j.alpha_deg, j.theta_offset_deg, j.min_deg, j.max_deg, j.max_speed_deg_s],
                ));
            if numbers.any(|v| !v.is_finite()) {
                return Err(invalid("every number must be finite".into()));
            }
            if self.joint.len() != DOF {
                return Err(invalid(format!("expected {DOF} [[joint]] tables, found {}", self.joint.len())));
            }
            let mut axes = [Vector3::zeros(); DOF];
            let mut joints = Vec::with_capacity(DOF);
            for (i, j) in self.joint.into_iter().enumerate() {
                if j.min_deg > j.max_deg {
                    return Err(invalid(format!(
                        "joint {} `{}`: min_deg {} > max_deg {}",
                        i + 1,
                        j.name,
                        j.min_deg,
                        j.max_deg
                    )));
                }
                if j.max_speed_deg_s <= 0.0 || j.max_accel_deg_s2 <= 0.0 || !j.max_accel_deg_s2.is_finite() {
                    return Err(invalid(format!(
                        "joint {} `{}`: max speed and acceleration must be positive",
                        i + 1,
                        j.name
                    )));
                }
                let axis = Vector3::from(j.axis);
                if axis.iter().any(|v| !v.is_finite()) || axis.norm() < 1e-9 {
                    return Err(invalid(format!("joint {} `{}`: axis must be a non-zero vector", i + 1, j.name)));
                }
                axes[i] = axis.normalize();
                joints.push(Joint {
                    name: j.name,
                    dh: DhRow::new(j.d_mm, j.a_mm, j.alpha_deg.to_radians(), j.theta_offset_deg.to_radians()),
                    min_rad: j.min_deg.to_radians(),
                    max_rad: j.max_deg.to_radians(),
                    max_speed_rad_s: j.max_speed_deg_s.to_radians(),
                    max_accel_rad_s2: j.max_accel_deg_s2.to_radians(),
                });
            }
            let mut points: Vec<PointOfInterest> = Vec::with_capacity(self.point.len());
            for (i, p) in self.point.into_iter().enumerate() {
                let parent = match (&p.parent, i) {
                    (None, 0) => None,
                    (None, _) => return Err(invalid(format!("point `{}` needs a parent", p.name))),
                    (Some(name), _) => Some(points.iter().position(|q| &q.name == name).ok_or_else(|| {
                        invalid(format!("point `{}`: parent `{name}` must be defined before it", p.name))
                    })?),
                };
                if !(1..=DOF + 1).contains(&p.frame) {
                    return Err(invalid(format!("point `{}`: frame {} is not in 1..={}", p.name, p.frame, DOF + 1)));
                }
                points.push(PointOfInterest {
                    name: p.name,
                    parent,
                    frame: p.frame,
                    vector_mm: Vector3::from(p.vector_mm),
                });
            }
            if points.is_empty() {
                return Err(invalid("at least one [[point]] (the base origin) is required".into()));
            }
            let mut body = Vec::with_capacity(self.body.len());
            for b in self.body {
                if b.frame > DOF {
                    return Err(invalid(format!("body part of `{}`: frame {} is not in 0..={DOF}", b.link, b.frame)));
                }
                let dims = match b.shape {
                    BodyShape::Sphere { radius_mm } => vec![radius_mm, b.surface_mm],
                    BodyShape::Cylinder { radius_mm, height_mm } => vec![radius_mm, height_mm, b.surface_mm],
                    BodyShape::Box { x_mm, y_mm, z_mm } => vec![x_mm, y_mm, z_mm, b.surface_mm],
                };
                let mut placed = b.pose.iter().chain(b.probe_points_mm.iter().flatten());
                if dims.iter().any(|v| !v.is_finite() || *v < 0.0) || placed.any(|v| !v.is_finite()) {
                    return Err(invalid(format!(
                        "body part of `{}`: dimensions and surface_mm must be finite and non-negative, pose and \
                         probe points finite",
                        b.link
                    )));
                }
                body.push(BodyPart {
                    link: b.link,
                    frame: b.frame,
                    shape: b.shape,
                    pose: Pose::from_array(b.pose),
                    probe_points_mm: b.probe_points_mm.into_iter().map(Vector3::from).collect(),
                    surface_mm: b.surface_mm,
                });
            }
            let home = {
                let mut h = [0.0; DOF];
                for (o, d) in h.iter_mut().zip(self.home_deg) {
                    *o = d.to_radians();
                }
                h
            };
            let mut robot = Robot {
                name: self.name,
                description: self.description,
                joints,
                home,
                base: Pose::from_array(self.base),
                tool: Pose::from_array(self.tool),
                axes,
                points,
                zero_flange_rotation: Matrix3::identity(),
                body,
                ignore_pairs: self.ignore_pairs.into_iter().map(|[a, b]| (a, b)).collect(),
            };
            robot.zero_flange_rotation = robot.base_from_flange(&[0.0; DOF]).rotation;
            robot.check_limits(&robot.home).map_err(|e| invalid(format!("home_deg: {e}")))?;
            Ok(robot)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load() {
        for name in Robot::builtin_names() {
            let r = Robot::builtin(name).unwrap();
            assert_eq!(r.joints.len(), DOF);
        }
    }

    #[test]
    fn unknown_robot_names_the_known_ones() {
        let e = Robot::builtin("puma560").unwrap_err().to_string();
        assert!(e.contains("puma560") && e.contains("manutec-r3") && e.contains("kraft"), "{e}");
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
}
