//! Robot descriptions: the TOML files of `robots/` and what `robot show --json` prints.
//!
//! ```toml
//! name = "manutec-r3"
//! description = "one line"
//! convention = "standard"          # or "modified" (Craig); default standard
//! home_deg = [0, 0, 0, 0, 0, 0]     # default all zeros
//! base = [0, 0, 0, 0, 0, 0]         # world from base, x y z mm, ψ θ φ deg; default identity
//! tool = [0, 0, 0, 0, 0, 0]         # flange to TCP; default identity
//! ignore_pairs = [["base", "link1"]]
//!
//! [[joint]]                         # six of them, in chain order
//! name = "R1"
//! d_mm = 665.0
//! a_mm = 0.0
//! alpha_deg = -90.0
//! theta_offset_deg = 0.0            # default 0
//! min_deg = -165.0
//! max_deg = 200.5
//! max_speed_deg_s = 120.0
//! max_accel_deg_s2 = 300.0
//! axis = [0, 0, 1]                  # at q = 0, in the base frame (local-vector model)
//!
//! [[point]]                         # O(j) = O(parent) + MT(frame)·vector (§4.2.2)
//! name = "O0"
//! frame = 1
//! vector_mm = [0, 0, 0]
//!
//! [[body]]                          # link shapes for the collision tests
//! link = "link1"
//! frame = 1
//! shape = { cylinder = { radius_mm = 150, height_mm = 600 } }
//! pose = [0, 0, 0, 0, 0, 0]
//! ```

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::chain::{Chain, Convention, DhRow};
use crate::robot::{BodyPart, BodyShape, Joint, Mounting, PointOfInterest};
use crate::{DOF, Invalid, KinError, Pose, Robot};

/// A robot description as the files hold it: lengths in mm, angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub convention: Convention,
    #[serde(default)]
    pub home_deg: [f64; DOF],
    /// World from base: `[x, y, z, ψ, θ, φ]`.
    #[serde(default)]
    pub base: [f64; 6],
    /// Flange to TCP.
    #[serde(default)]
    pub tool: [f64; 6],
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ignore_pairs: Vec<[String; 2]>,
    #[serde(rename = "joint")]
    pub joints: Vec<JointDescription>,
    #[serde(rename = "point")]
    pub points: Vec<PointDescription>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub body: Vec<BodyPartDescription>,
}

/// One `[[joint]]`: its DH row, limits and speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    pub name: String,
    pub d_mm: f64,
    pub a_mm: f64,
    pub alpha_deg: f64,
    #[serde(default)]
    pub theta_offset_deg: f64,
    pub min_deg: f64,
    pub max_deg: f64,
    pub max_speed_deg_s: f64,
    pub max_accel_deg_s2: f64,
    /// Joint axis at the zero configuration in the base frame (local-vector model).
    pub axis: [f64; 3],
}

/// One `[[point]]` of the local-vector model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDescription {
    pub name: String,
    /// Parent point name; absent for the first point (the base origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    pub frame: usize,
    pub vector_mm: [f64; 3],
}

/// One `[[body]]` part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyPartDescription {
    pub link: String,
    pub frame: usize,
    pub shape: BodyShape,
    #[serde(default)]
    pub pose: [f64; 6],
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probe_points_mm: Vec<[f64; 3]>,
    #[serde(default)]
    pub surface_mm: f64,
}

impl TryFrom<RobotDescription> for Robot {
    type Error = KinError;
    fn try_from(description: RobotDescription) -> Result<Self, KinError> {
        let origin = format!("robot `{}`", description.name);
        Robot::from_description(description, &origin)
    }
}

impl From<Robot> for RobotDescription {
    fn from(robot: Robot) -> Self {
        robot.to_description()
    }
}

impl Robot {
    /// Validates a description into a robot; `origin` (its file) names it in errors.
    pub fn from_description(d: RobotDescription, origin: &str) -> Result<Robot, KinError> {
        let invalid = |problem| KinError::Invalid { origin: origin.to_string(), problem };
        for (field, values) in [("home_deg", &d.home_deg), ("base", &d.base), ("tool", &d.tool)] {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid(Invalid::NotFinite { field }));
            }
        }
        if d.joints.len() != DOF {
            return Err(invalid(Invalid::JointCount { found: d.joints.len() }));
        }
        let mut rows = [DhRow::new(0.0, 0.0, 0.0, 0.0); DOF];
        let mut axes = [Vector3::zeros(); DOF];
        let mut joints = Vec::with_capacity(DOF);
        for (i, j) in d.joints.into_iter().enumerate() {
            let (joint, name) = (i + 1, j.name.clone());
            let numbers = [
                ("d_mm", j.d_mm),
                ("a_mm", j.a_mm),
                ("alpha_deg", j.alpha_deg),
                ("theta_offset_deg", j.theta_offset_deg),
                ("min_deg", j.min_deg),
                ("max_deg", j.max_deg),
            ];
            if let Some((field, _)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
                return Err(invalid(Invalid::JointNotFinite { joint, name, field }));
            }
            if j.min_deg > j.max_deg {
                return Err(invalid(Invalid::LimitsReversed { joint, name, min_deg: j.min_deg, max_deg: j.max_deg }));
            }
            for (field, v) in [("max_speed_deg_s", j.max_speed_deg_s), ("max_accel_deg_s2", j.max_accel_deg_s2)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(invalid(Invalid::NotPositive { joint, name, field }));
                }
            }
            let axis = Vector3::from(j.axis);
            if axis.iter().any(|v| !v.is_finite()) || axis.norm() < 1e-9 {
                return Err(invalid(Invalid::ZeroAxis { joint, name }));
            }
            if joints.iter().any(|other: &Joint| other.name == j.name) {
                return Err(invalid(Invalid::DuplicateJoint { name }));
            }
            axes[i] = axis.normalize();
            rows[i] = DhRow::new(j.d_mm, j.a_mm, j.alpha_deg.to_radians(), j.theta_offset_deg.to_radians());
            joints.push(Joint {
                name: j.name,
                min_rad: j.min_deg.to_radians(),
                max_rad: j.max_deg.to_radians(),
                max_speed_rad_s: j.max_speed_deg_s.to_radians(),
                max_accel_rad_s2: j.max_accel_deg_s2.to_radians(),
            });
        }
        let joints: [Joint; DOF] =
            joints.try_into().map_err(|j: Vec<Joint>| invalid(Invalid::JointCount { found: j.len() }))?;

        let mut points: Vec<PointOfInterest> = Vec::with_capacity(d.points.len());
        for (i, p) in d.points.into_iter().enumerate() {
            let parent = match (&p.parent, i) {
                (None, 0) => None,
                (None, _) => return Err(invalid(Invalid::PointNeedsParent { point: p.name })),
                (Some(name), _) => Some(points.iter().position(|q| &q.name == name).ok_or_else(|| {
                    invalid(Invalid::PointParentUndefined { point: p.name.clone(), parent: name.clone() })
                })?),
            };
            if !(1..=DOF + 1).contains(&p.frame) {
                return Err(invalid(Invalid::PointFrame { point: p.name, frame: p.frame }));
            }
            if p.vector_mm.iter().any(|v| !v.is_finite()) {
                return Err(invalid(Invalid::NotFinite { field: "vector_mm" }));
            }
            points.push(PointOfInterest {
                name: p.name,
                parent,
                frame: p.frame,
                vector_mm: Vector3::from(p.vector_mm),
            });
        }
        if points.is_empty() {
            return Err(invalid(Invalid::NoPoints));
        }

        let mut body = Vec::with_capacity(d.body.len());
        for b in d.body {
            if b.frame > DOF {
                return Err(invalid(Invalid::BodyFrame { link: b.link, frame: b.frame }));
            }
            let dims = match b.shape {
                BodyShape::Sphere { radius_mm } => vec![radius_mm],
                BodyShape::Cylinder { radius_mm, height_mm } => vec![radius_mm, height_mm],
                BodyShape::Box { x_mm, y_mm, z_mm } => vec![x_mm, y_mm, z_mm],
            };
            let mut placed = b.pose.iter().chain(b.probe_points_mm.iter().flatten());
            let bad_dims = dims.iter().chain([&b.surface_mm]).any(|v| !v.is_finite() || *v < 0.0);
            if bad_dims || placed.any(|v| !v.is_finite()) {
                return Err(invalid(Invalid::BodyDimension { link: b.link }));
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

        let home = d.home_deg.map(f64::to_radians);
        for (i, (joint, &q)) in joints.iter().zip(&home).enumerate() {
            if !joint.within_limits(q) {
                return Err(invalid(Invalid::HomeOutOfLimits {
                    joint: i + 1,
                    value_deg: d.home_deg[i],
                    min_deg: joint.min_rad.to_degrees(),
                    max_deg: joint.max_rad.to_degrees(),
                }));
            }
        }
        let mut robot = Robot {
            name: d.name,
            description: d.description,
            joints,
            chain: Chain { convention: d.convention, rows },
            home,
            mounting: Mounting { base: Pose::from_array(d.base), tool: Pose::from_array(d.tool) },
            axes,
            points,
            body,
            ignore_pairs: d.ignore_pairs.into_iter().map(|[a, b]| (a, b)).collect(),
            zero_flange_rotation: nalgebra::Matrix3::identity(),
        };
        robot.refresh_caches();
        Ok(robot)
    }

    /// The description this robot is (its current mounting, limits and rows included).
    pub fn to_description(&self) -> RobotDescription {
        let deg = f64::to_degrees;
        RobotDescription {
            name: self.name.clone(),
            description: self.description.clone(),
            convention: self.chain.convention,
            home_deg: self.home.map(deg),
            base: self.mounting.base.to_array(),
            tool: self.mounting.tool.to_array(),
            ignore_pairs: self.ignore_pairs.iter().map(|(a, b)| [a.clone(), b.clone()]).collect(),
            joints: self
                .joints
                .iter()
                .zip(&self.chain.rows)
                .zip(&self.axes)
                .map(|((j, row), axis)| JointDescription {
                    name: j.name.clone(),
                    d_mm: row.d_mm(),
                    a_mm: row.a_mm(),
                    alpha_deg: deg(row.alpha_rad()),
                    theta_offset_deg: deg(row.theta_offset_rad()),
                    min_deg: deg(j.min_rad),
                    max_deg: deg(j.max_rad),
                    max_speed_deg_s: deg(j.max_speed_rad_s),
                    max_accel_deg_s2: deg(j.max_accel_rad_s2),
                    axis: [axis.x, axis.y, axis.z],
                })
                .collect(),
            points: self
                .points
                .iter()
                .map(|p| PointDescription {
                    name: p.name.clone(),
                    parent: p.parent.map(|i| self.points[i].name.clone()),
                    frame: p.frame,
                    vector_mm: [p.vector_mm.x, p.vector_mm.y, p.vector_mm.z],
                })
                .collect(),
            body: self
                .body
                .iter()
                .map(|b| BodyPartDescription {
                    link: b.link.clone(),
                    frame: b.frame,
                    shape: b.shape,
                    pose: b.pose.to_array(),
                    probe_points_mm: b.probe_points_mm.iter().map(|p| [p.x, p.y, p.z]).collect(),
                    surface_mm: b.surface_mm,
                })
                .collect(),
        }
    }
}
