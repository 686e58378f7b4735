//! Robot descriptions: the TOML files of `robots/` and `examples/robots/`, and what
//! `robot show --json` prints.
//!
//! Only `name` and six `[[joint]]` tables are required; a joint needs its geometry and its
//! limits. Everything else has a default, and `robot show` prints the values in use:
//!
//! ```toml
//! name = "puma560"
//! description = "one line"          # default empty
//! convention = "standard"           # DH tables: "standard" (default) or "modified" (Craig)
//! home_deg = [0, 0, 0, 0, 0, 0]     # default all zeros, each clamped into its joint's limits
//! base = [0, 0, 0, 0, 0, 0]         # world from base, x y z mm, ψ θ φ deg; default identity
//! tool = [0, 0, 0, 0, 0, 0]         # flange to TCP; default identity
//! ignore_pairs = [["base", "link1"]] # body links the self-collision test skips
//!
//! [[joint]]                         # six of them, in chain order
//! name = "J1"
//! d_mm = 671.83                     # a DH row: d_mm, a_mm, alpha_deg required …
//! a_mm = 0.0
//! alpha_deg = 90.0
//! theta_offset_deg = 0.0            # … default 0
//! min_deg = -160.0                  # required
//! max_deg = 160.0                   # required
//! max_speed_deg_s = 90.0            # default DEFAULT_SPEED_DEG_S
//! max_accel_deg_s2 = 180.0          # default DEFAULT_ACCEL_DEG_S2
//! axis = [0, 0, 1]                  # optional: the axis at q = 0 in the base frame (the
//!                                   # local-vector model's), derived from the table and
//!                                   # checked against it when given
//!
//! [[point]]                         # optional: O(j) = O(parent) + MT(frame)·vector (§4.2.2)
//! name = "O0"
//! frame = 1
//! vector_mm = [0, 0, 0]
//!
//! [[body]]                          # optional: link shapes for the collision tests
//! link = "link1"
//! frame = 1
//! shape = { cylinder = { radius_mm = 150, height_mm = 600 } }
//! pose = [0, 0, 0, 0, 0, 0]
//! ```
//!
//! **A general chain** (what `robot import` writes for a URDF that no DH table describes)
//! gives each joint an `origin` and an `axis` instead of the DH numbers, and may give the
//! flange:
//!
//! ```toml
//! flange = [0, 0, 0, 0, 90, 0]      # the flange in joint 6's frame; default identity
//!
//! [[joint]]
//! name = "joint_a1"
//! origin = [0, 0, 675, 0, 0, 0]     # joint 1's frame at q = 0 in the base frame (joint k's:
//!                                   # in joint k−1's), x y z mm, ψ θ φ deg as URDF's xyz rpy
//! axis = [0, 0, -1]                 # in the joint's own frame, as URDF's <axis>
//! min_deg = -185.0
//! max_deg = 185.0
//! ```
//!
//! One chain has one form: DH numbers and `origin` in one joint, or DH rows and general
//! joints in one file, are refused, and so are `convention` in a general chain and `flange`
//! in a DH table (whose last frame is the flange).
//!
//! **Defaults.** Speeds and accelerations only time trajectories (the CSV's time column):
//! [`DEFAULT_SPEED_DEG_S`] and [`DEFAULT_ACCEL_DEG_S2`] are below the slowest axes of common
//! industrial arms, so a trajectory timed with them errs long, never short. The axes and, when
//! no `[[point]]` is given, the local-vector model's points are not needed: FK, the Jacobian
//! and IK use the chain. A description without `[[body]]` gets a body generated from its
//! links (see [`Robot::body_generated`]); its `ignore_pairs` are then added to the generated
//! ones.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::chain::{Chain, Convention, DhRow, GeneralChain, GeneralJoint};
use crate::robot::{BodyPart, BodyShape, Joint, Mounting, PointOfInterest};
use crate::{DOF, Invalid, JointVector, KinError, Pose, Robot};

/// Top speed of a joint whose description gives none, °/s.
pub const DEFAULT_SPEED_DEG_S: f64 = 90.0;

/// Top acceleration of a joint whose description gives none, °/s² (full speed in half a
/// second).
pub const DEFAULT_ACCEL_DEG_S2: f64 = 180.0;

/// A robot description as the files hold it: lengths in mm, angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// The DH convention; `None` (standard) for a DH table, always `None` for a general chain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convention: Option<Convention>,
    /// Default: all zeros, each clamped into its joint's limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_deg: Option<[f64; DOF]>,
    /// World from base: `[x, y, z, ψ, θ, φ]`.
    #[serde(default)]
    pub base: [f64; 6],
    /// Flange to TCP.
    #[serde(default)]
    pub tool: [f64; 6],
    /// A general chain's flange in joint 6's frame; default identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ignore_pairs: Vec<[String; 2]>,
    #[serde(rename = "joint")]
    pub joints: Vec<JointDescription>,
    #[serde(rename = "point", default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<PointDescription>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub body: Vec<BodyPartDescription>,
}

/// One `[[joint]]`: its geometry, limits and speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "JointFields", into = "JointFields")]
pub struct JointDescription {
    pub name: String,
    pub geometry: JointGeometry,
    pub min_deg: f64,
    pub max_deg: f64,
    /// Default [`DEFAULT_SPEED_DEG_S`].
    pub max_speed_deg_s: f64,
    /// Default [`DEFAULT_ACCEL_DEG_S2`].
    pub max_accel_deg_s2: f64,
}

/// Where a joint is: a DH row, or a general chain's origin and axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointGeometry {
    Dh {
        d_mm: f64,
        a_mm: f64,
        alpha_deg: f64,
        theta_offset_deg: f64,
        /// The joint's axis at q = 0 in the base frame (local-vector model); derived from the
        /// table when absent, checked against it when given.
        axis: Option<[f64; 3]>,
    },
    General {
        /// `[x, y, z, ψ, θ, φ]` in the previous joint's frame (the base for joint 1).
        origin: [f64; 6],
        /// In the joint's own frame.
        axis: [f64; 3],
    },
}

/// A `[[joint]]` table as written, before its form is known.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointFields {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    d_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    alpha_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    theta_offset_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    origin: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis: Option<[f64; 3]>,
    min_deg: f64,
    max_deg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_speed_deg_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_accel_deg_s2: Option<f64>,
}

impl TryFrom<JointFields> for JointDescription {
    type Error = String;
    fn try_from(f: JointFields) -> Result<Self, String> {
        let dh =
            [("d_mm", f.d_mm), ("a_mm", f.a_mm), ("alpha_deg", f.alpha_deg), ("theta_offset_deg", f.theta_offset_deg)];
        let geometry = match f.origin {
            Some(origin) => {
                if let Some((field, _)) = dh.iter().find(|(_, v)| v.is_some()) {
                    return Err(format!(
                        "joint `{}`: `{field}` is a DH number, and `origin` makes this a general chain's joint: give one or the other",
                        f.name
                    ));
                }
                let axis = f.axis.ok_or_else(|| {
                    format!("joint `{}`: a general chain's joint needs `axis` beside `origin`", f.name)
                })?;
                JointGeometry::General { origin, axis }
            }
            None => {
                let missing = dh[..3].iter().find(|(_, v)| v.is_none());
                if let Some((field, _)) = missing {
                    return Err(format!(
                        "joint `{}`: missing `{field}` (a DH row needs d_mm, a_mm and alpha_deg; a general chain's joint, origin and axis)",
                        f.name
                    ));
                }
                JointGeometry::Dh {
                    d_mm: f.d_mm.unwrap_or_default(),
                    a_mm: f.a_mm.unwrap_or_default(),
                    alpha_deg: f.alpha_deg.unwrap_or_default(),
                    theta_offset_deg: f.theta_offset_deg.unwrap_or_default(),
                    axis: f.axis,
                }
            }
        };
        Ok(JointDescription {
            name: f.name,
            geometry,
            min_deg: f.min_deg,
            max_deg: f.max_deg,
            max_speed_deg_s: f.max_speed_deg_s.unwrap_or(DEFAULT_SPEED_DEG_S),
            max_accel_deg_s2: f.max_accel_deg_s2.unwrap_or(DEFAULT_ACCEL_DEG_S2),
        })
    }
}

impl From<JointDescription> for JointFields {
    fn from(j: JointDescription) -> Self {
        let mut fields = JointFields {
            name: j.name,
            d_mm: None,
            a_mm: None,
            alpha_deg: None,
            theta_offset_deg: None,
            origin: None,
            axis: None,
            min_deg: j.min_deg,
            max_deg: j.max_deg,
            max_speed_deg_s: Some(j.max_speed_deg_s),
            max_accel_deg_s2: Some(j.max_accel_deg_s2),
        };
        match j.geometry {
            JointGeometry::Dh { d_mm, a_mm, alpha_deg, theta_offset_deg, axis } => {
                (fields.d_mm, fields.a_mm, fields.alpha_deg) = (Some(d_mm), Some(a_mm), Some(alpha_deg));
                fields.theta_offset_deg = (theta_offset_deg != 0.0).then_some(theta_offset_deg);
                fields.axis = axis;
            }
            JointGeometry::General { origin, axis } => (fields.origin, fields.axis) = (Some(origin), Some(axis)),
        }
        fields
    }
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

/// The home of a description that gives none: all zeros, each clamped into its joint's
/// `(min, max)` limits (rad).
pub(crate) fn default_home(limits: &[(f64, f64); DOF]) -> JointVector {
    limits.map(|(min, max)| 0.0f64.clamp(min, max))
}

impl From<&BodyPart> for BodyPartDescription {
    fn from(b: &BodyPart) -> Self {
        BodyPartDescription {
            link: b.link.clone(),
            frame: b.frame,
            shape: b.shape,
            pose: b.pose.to_array(),
            probe_points_mm: b.probe_points_mm.iter().map(|p| (*p).into()).collect(),
            surface_mm: b.surface_mm,
        }
    }
}

/// Configurations (rad) where the local-vector model must land on the flange, besides q = 0.
const CROSS_CHECKS: [JointVector; 2] = [[0.3, -0.7, 1.1, -1.9, 0.5, 2.3], [-2.1, 1.3, -0.4, 0.8, -1.6, -0.9]];

/// How far the local-vector flange may be from the chain's, mm (and in rotation entries).
const CROSS_CHECK_TOLERANCE: f64 = 1e-6;

/// Each DH joint's `axis`, when the description gives it.
type GivenAxes = [Option<Vector3<f64>>; DOF];

/// The chain of six joints of one form, with their given base-frame axes (DH only).
fn chain_of(d: &RobotDescription, invalid: &dyn Fn(Invalid) -> KinError) -> Result<(Chain, GivenAxes), KinError> {
    let general = matches!(d.joints[0].geometry, JointGeometry::General { .. });
    if let Some((i, j)) =
        d.joints.iter().enumerate().find(|(_, j)| matches!(j.geometry, JointGeometry::General { .. }) != general)
    {
        return Err(invalid(Invalid::MixedForms { joint: i + 1, name: j.name.clone(), general: !general }));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let mut given_axes = [None; DOF];
    if general {
        if d.convention.is_some() {
            return Err(invalid(Invalid::ConventionOfGeneralChain));
        }
        let flange = d.flange.unwrap_or_default();
        if !finite(&flange) {
            return Err(invalid(Invalid::NotFinite { field: "flange" }));
        }
        let mut joints = [GeneralJoint { origin: Pose::IDENTITY, axis: Vector3::z() }; DOF];
        for (i, (j, out)) in d.joints.iter().zip(joints.iter_mut()).enumerate() {
            let JointGeometry::General { origin, axis } = j.geometry else { continue };
            if !finite(&origin) || !finite(&axis) {
                return Err(invalid(Invalid::JointNotFinite {
                    joint: i + 1,
                    name: j.name.clone(),
                    field: "origin/axis",
                }));
            }
            if Vector3::from(axis).norm() < 1e-9 {
                return Err(invalid(Invalid::ZeroAxis { joint: i + 1, name: j.name.clone() }));
            }
            *out = GeneralJoint { origin: Pose::from_array(origin), axis: Vector3::from(axis) };
        }
        let chain = GeneralChain::new(joints, Pose::from_array(flange))
            .ok_or_else(|| invalid(Invalid::NotFinite { field: "joint origins and axes" }))?;
        return Ok((Chain::General(chain), given_axes));
    }
    if d.flange.is_some() {
        return Err(invalid(Invalid::FlangeOfDhTable));
    }
    let mut rows = [DhRow::new(0.0, 0.0, 0.0, 0.0); DOF];
    for (i, (j, row)) in d.joints.iter().zip(rows.iter_mut()).enumerate() {
        let JointGeometry::Dh { d_mm, a_mm, alpha_deg, theta_offset_deg, axis } = j.geometry else { continue };
        let numbers =
            [("d_mm", d_mm), ("a_mm", a_mm), ("alpha_deg", alpha_deg), ("theta_offset_deg", theta_offset_deg)];
        if let Some((field, _)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
            return Err(invalid(Invalid::JointNotFinite { joint: i + 1, name: j.name.clone(), field }));
        }
        if let Some(axis) = axis.map(Vector3::from) {
            if axis.iter().any(|v| !v.is_finite()) || axis.norm() < 1e-9 {
                return Err(invalid(Invalid::ZeroAxis { joint: i + 1, name: j.name.clone() }));
            }
            given_axes[i] = Some(axis.normalize());
        }
        *row = DhRow::new(d_mm, a_mm, alpha_deg.to_radians(), theta_offset_deg.to_radians());
    }
    Ok((Chain::Dh { convention: d.convention.unwrap_or_default(), rows }, given_axes))
}

impl Robot {
    /// Validates a description into a robot; `origin` (its file) names it in errors.
    pub fn from_description(d: RobotDescription, origin: &str) -> Result<Robot, KinError> {
        let invalid = |problem| KinError::Invalid { origin: origin.to_string(), problem };
        for (field, values) in [("home_deg", &d.home_deg.unwrap_or_default()), ("base", &d.base), ("tool", &d.tool)] {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid(Invalid::NotFinite { field }));
            }
        }
        if d.joints.len() != DOF {
            return Err(invalid(Invalid::JointCount { found: d.joints.len() }));
        }
        let (chain, given_axes) = chain_of(&d, &invalid)?;
        let mut joints = Vec::with_capacity(DOF);
        for (i, j) in d.joints.into_iter().enumerate() {
            let (joint, name) = (i + 1, j.name.clone());
            if let Some((field, _)) =
                [("min_deg", j.min_deg), ("max_deg", j.max_deg)].iter().find(|(_, v)| !v.is_finite())
            {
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
            if joints.iter().any(|other: &Joint| other.name == j.name) {
                return Err(invalid(Invalid::DuplicateJoint { name }));
            }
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

        let body = d.body.into_iter().map(|b| body_part(b, &invalid)).collect::<Result<Vec<_>, _>>()?;
        let home = match d.home_deg {
            Some(home_deg) => {
                let home = home_deg.map(f64::to_radians);
                for (i, (joint, &q)) in joints.iter().zip(&home).enumerate() {
                    if !joint.within_limits(q) {
                        return Err(invalid(Invalid::HomeOutOfLimits {
                            joint: i + 1,
                            value_deg: home_deg[i],
                            min_deg: joint.min_rad.to_degrees(),
                            max_deg: joint.max_rad.to_degrees(),
                        }));
                    }
                }
                home
            }
            None => default_home(&joints.each_ref().map(|j| (j.min_rad, j.max_rad))),
        };
        let own_ignore_pairs = d.ignore_pairs.len();
        let closed_form = crate::ik::closed_form(&chain);
        let mut robot = Robot {
            name: d.name,
            description: d.description,
            joints,
            chain,
            home,
            mounting: Mounting { base: Pose::from_array(d.base), tool: Pose::from_array(d.tool) },
            axes: [Vector3::z(); DOF],
            points,
            body_generated: body.is_empty(),
            body,
            ignore_pairs: d.ignore_pairs.into_iter().map(|[a, b]| (a, b)).collect(),
            own_ignore_pairs,
            notes: Vec::new(),
            zero_flange_rotation: nalgebra::Matrix3::identity(),
            closed_form,
        };
        robot.refresh_caches();
        robot.check_axes(&given_axes).map_err(invalid)?;
        robot.check_points().map_err(invalid)?;
        Ok(robot)
    }

    /// Given axes must be the chain's own.
    fn check_axes(&self, given: &[Option<Vector3<f64>>; DOF]) -> Result<(), Invalid> {
        for (i, (given, derived)) in given.iter().zip(&self.axes).enumerate() {
            if let Some(axis) = given
                && (axis - derived).norm() > 1e-9
            {
                return Err(Invalid::AxisDisagrees {
                    joint: i + 1,
                    name: self.joints[i].name.clone(),
                    derived: [derived.x, derived.y, derived.z].map(|v| (v * 1e9).round() / 1e9 + 0.0),
                });
            }
        }
        Ok(())
    }

    /// The local-vector model must end on the flange (§4.3), at q = 0 and elsewhere.
    fn check_points(&self) -> Result<(), Invalid> {
        if self.points.is_empty() {
            return Ok(());
        }
        for q in std::iter::once([0.0; DOF]).chain(CROSS_CHECKS) {
            let (dh, lv) = (self.flange_pose(&q), self.local_vector_flange_pose(&q));
            let distance_mm = (dh.position_mm - lv.position_mm).norm();
            if distance_mm > CROSS_CHECK_TOLERANCE || (dh.rotation - lv.rotation).abs().max() > CROSS_CHECK_TOLERANCE {
                return Err(Invalid::PointsMissTheFlange {
                    point: self.points.last().map(|p| p.name.clone()).unwrap_or_default(),
                    distance_mm,
                });
            }
        }
        Ok(())
    }

    /// The description this robot is (its current mounting, limits and chain included): every
    /// default written out, except a generated body, which is left out so that the
    /// description generates it again.
    pub fn to_description(&self) -> RobotDescription {
        let deg = f64::to_degrees;
        let (convention, flange) = match &self.chain {
            Chain::Dh { convention, .. } => (Some(*convention), None),
            Chain::General(g) => (None, Some(g.flange().to_array())),
        };
        let with_axes = !self.points.is_empty();
        let joints = self
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                let geometry = match &self.chain {
                    Chain::Dh { rows, .. } => JointGeometry::Dh {
                        d_mm: rows[k].d_mm(),
                        a_mm: rows[k].a_mm(),
                        alpha_deg: deg(rows[k].alpha_rad()),
                        theta_offset_deg: deg(rows[k].theta_offset_rad()),
                        axis: with_axes.then(|| self.axes[k].into()),
                    },
                    Chain::General(g) => {
                        let joint = &g.joints()[k];
                        JointGeometry::General { origin: joint.origin.to_array(), axis: joint.axis.into() }
                    }
                };
                JointDescription {
                    name: j.name.clone(),
                    geometry,
                    min_deg: deg(j.min_rad),
                    max_deg: deg(j.max_rad),
                    max_speed_deg_s: deg(j.max_speed_rad_s),
                    max_accel_deg_s2: deg(j.max_accel_rad_s2),
                }
            })
            .collect();
        let body = if self.body_generated { &[][..] } else { &self.body[..] };
        RobotDescription {
            name: self.name.clone(),
            description: self.description.clone(),
            convention,
            home_deg: Some(self.home.map(deg)),
            base: self.mounting.base.to_array(),
            tool: self.mounting.tool.to_array(),
            flange,
            ignore_pairs: self.ignore_pairs[..self.own_ignore_pairs]
                .iter()
                .map(|(a, b)| [a.clone(), b.clone()])
                .collect(),
            joints,
            points: self
                .points
                .iter()
                .map(|p| PointDescription {
                    name: p.name.clone(),
                    parent: p.parent.map(|i| self.points[i].name.clone()),
                    frame: p.frame,
                    vector_mm: p.vector_mm.into(),
                })
                .collect(),
            body: body.iter().map(BodyPartDescription::from).collect(),
        }
    }
}

impl Robot {
    /// The description as a TOML file ([`Robot::to_description`]), headed by comments that
    /// say where it came from and what its reader left out ([`Robot::notes`]).
    pub fn to_toml(&self) -> Result<String, KinError> {
        let body = toml::to_string(&self.to_description())
            .map_err(|e| KinError::Unwritable { robot: self.name.clone(), message: e.to_string() })?;
        let mut text = format!("# {}: {}\n", self.name, self.description);
        for note in &self.notes {
            text.push_str(&format!("# note: {note}\n"));
        }
        if self.body_generated {
            text.push_str("# No [[body]]: the body is generated from the links when the file is read.\n");
        }
        text.push('\n');
        text.push_str(&body);
        Ok(text)
    }
}

/// A validated `[[body]]` part.
fn body_part(b: BodyPartDescription, invalid: &dyn Fn(Invalid) -> KinError) -> Result<BodyPart, KinError> {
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
    Ok(BodyPart {
        link: b.link,
        frame: b.frame,
        shape: b.shape,
        pose: Pose::from_array(b.pose),
        probe_points_mm: b.probe_points_mm.into_iter().map(Vector3::from).collect(),
        surface_mm: b.surface_mm,
    })
}
