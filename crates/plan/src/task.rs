//! Task programs (TOML): the start joints, the planning parameters and the segments.
//!
//! ```toml
//! robot = "manutec-r3"            # built-in name or path to a description
//! start_deg = [0, 0, 0, 0, 0, 0]
//! cell = "cells/simulation3.toml" # optional: adds the environment collision tests
//!
//! [parameters]                    # all optional; defaults shown
//! divisions = 30
//! position_tolerance_mm = 0.5
//! orientation_tolerance_deg = 0.1
//! max_iterations = 100            # per intermediate pose
//! orientation = "slerp"           # or "nsa-linear" (the thesis's eq. 5.2)
//! unreachable = "stop"            # or "continue": keep the best attempt, as the thesis
//! max_step_deg = 5.0              # per iteration; inf = unlimited, as the thesis
//!
//! [[segment]]
//! to = [950.0, -250.0, 1430.0, 0.0, 25.0, 30.0]   # x y z mm, psi theta phi deg
//! path = "linear"
//!
//! [[segment]]
//! to = [850.0, 0.0, 1495.0, 10.0, 0.0, 30.0]
//! path = { semicircle = { plane = "xy", direction = "+" } }
//! divisions = 60                  # each segment may override divisions and tolerances
//! ```
//!
//! A `[joint_limits]` table may narrow or widen joints' limits for this task, by joint name:
//! `R2 = [-45.0, 190.0]` (deg). The examples of the thesis's tasks use it where the thesis's
//! own results need a joint beyond its Table 4.1 range; `trajeto check --tests limits` then
//! flags those points against the robot's own limits.
//!
//! Other paths: `{ arc = { via = [x, y, z] } }` and
//! `{ circle = { centre = [x, y, z], plane = "yz", direction = "+" } }`.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;
use trajeto_kin::Pose;

use crate::path::{Direction, PathKind, Plane};
use crate::{OrientationInterpolation, PlanError};

/// Most divisions a segment may have: a guard against a typo that would plan for hours.
pub const MAX_DIVISIONS: usize = 1_000_000;

/// Most iterations an intermediate pose may take.
pub const MAX_ITERATIONS: usize = 100_000;

/// Planning parameters (thesis §5.1.3 defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// Intermediate poses per segment, m. Default 30.
    pub divisions: usize,
    /// Default 0.5 mm.
    pub position_tolerance_mm: f64,
    /// Default 0.1°.
    pub orientation_tolerance_deg: f64,
    /// Iterations allowed per intermediate pose. Default 100.
    pub max_iterations: usize,
    /// Default slerp.
    pub orientation: OrientationInterpolation,
    /// What to do with an intermediate pose that cannot be reached. Default stop.
    pub unreachable: Unreachable,
    /// Largest change of any joint in one iteration, deg; a larger Newton step is scaled down
    /// as a whole. Default 5. `inf` gives the thesis's unlimited step, which at the Manutec's
    /// wrist singularity spins joints 4 and 6 by up to a half turn per iteration.
    pub max_step_deg: f64,
}

/// What the generator does when an intermediate pose cannot be reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Unreachable {
    /// Stop the task at that segment; the trajectory up to there is kept, marked incomplete.
    #[default]
    Stop,
    /// Keep the best attempt and go on to the next pose, as the thesis's Trajeto does after
    /// its N iterations. The stored points then leave the commanded path; the report counts
    /// the poses missed and shows the deviation.
    Continue,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            divisions: 30,
            position_tolerance_mm: 0.5,
            orientation_tolerance_deg: 0.1,
            max_iterations: 100,
            orientation: OrientationInterpolation::Slerp,
            unreachable: Unreachable::Stop,
            max_step_deg: 5.0,
        }
    }
}

/// One segment: where to go and along which path, with its own parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub target: Pose,
    /// The target as written: x y z (mm), ψ θ φ (deg).
    pub target_xyz_rpy: [f64; 6],
    pub path: PathKind,
    pub parameters: Parameters,
}

/// A task program.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Robot name or description path (relative paths resolved against the task file).
    pub robot: String,
    /// Start joints, deg.
    pub start_deg: [f64; 6],
    /// Cell file, resolved against the task file.
    pub cell: Option<PathBuf>,
    pub parameters: Parameters,
    pub segments: Vec<Segment>,
    /// Joint limits overridden for this task: (joint name, [min, max] deg).
    pub joint_limits_deg: Vec<(String, [f64; 2])>,
}

impl Task {
    /// The task's robot with the task's joint limits applied.
    pub fn load_robot(&self) -> Result<trajeto_kin::Robot, PlanError> {
        let mut robot = trajeto_kin::Robot::load(&self.robot)?;
        self.apply_joint_limits(&mut robot)?;
        Ok(robot)
    }

    /// Applies the task's `[joint_limits]` to `robot`.
    pub fn apply_joint_limits(&self, robot: &mut trajeto_kin::Robot) -> Result<(), PlanError> {
        for (name, [min, max]) in &self.joint_limits_deg {
            let joint = robot.joints.iter_mut().find(|j| &j.name == name).ok_or_else(|| PlanError::InvalidTask {
                file: String::new(),
                message: format!("[joint_limits]: robot `{}` has no joint `{name}`", robot.name),
            })?;
            joint.min_rad = min.to_radians();
            joint.max_rad = max.to_radians();
        }
        Ok(())
    }

    /// Reads a task file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Task, PlanError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| PlanError::Io { file: path.display().to_string(), reason: e.to_string() })?;
        let mut task = Self::from_toml_str(&text, &path.display().to_string())?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if task.robot.ends_with(".toml") && Path::new(&task.robot).is_relative() {
            task.robot = dir.join(&task.robot).display().to_string();
        }
        task.cell = task.cell.map(|c| if c.is_relative() { dir.join(c) } else { c });
        Ok(task)
    }

    /// Parses a task; `file` names it in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Task, PlanError> {
        let raw: raw::TaskFile = toml::from_str(text).map_err(|e| {
            let (line, column) = trajeto_kin::source::toml_error_position(text, &e);
            PlanError::Task { file: file.to_string(), line, column, message: e.message().to_string() }
        })?;
        raw.into_task(file)
    }
}

/// The on-disk layout, validated into [`Task`].
mod raw {
    use super::*;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct TaskFile {
        robot: String,
        start_deg: [f64; 6],
        cell: Option<PathBuf>,
        #[serde(default)]
        parameters: ParameterTable,
        segment: Vec<SegmentTable>,
        #[serde(default)]
        joint_limits: std::collections::BTreeMap<String, [f64; 2]>,
    }

    #[derive(Debug, Default, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct ParameterTable {
        divisions: Option<usize>,
        position_tolerance_mm: Option<f64>,
        orientation_tolerance_deg: Option<f64>,
        max_iterations: Option<usize>,
        orientation: Option<OrientationName>,
        unreachable: Option<UnreachableName>,
        max_step_deg: Option<f64>,
    }

    #[derive(Debug, Clone, Copy, Deserialize)]
    #[serde(rename_all = "kebab-case")]
    enum OrientationName {
        Slerp,
        NsaLinear,
    }

    #[derive(Debug, Clone, Copy, Deserialize)]
    #[serde(rename_all = "lowercase")]
    enum UnreachableName {
        Stop,
        Continue,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct SegmentTable {
        to: [f64; 6],
        path: PathEntry,
        divisions: Option<usize>,
        position_tolerance_mm: Option<f64>,
        orientation_tolerance_deg: Option<f64>,
        max_iterations: Option<usize>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(untagged)]
    enum PathEntry {
        Name(PathName),
        Table(PathTable),
    }

    #[derive(Debug, Deserialize)]
    #[serde(rename_all = "lowercase")]
    enum PathName {
        Linear,
    }

    #[derive(Debug, Deserialize)]
    #[serde(rename_all = "lowercase", deny_unknown_fields)]
    enum PathTable {
        Semicircle { plane: PlaneName, direction: DirectionName },
        Arc { via: [f64; 3] },
        Circle { centre: [f64; 3], plane: PlaneName, direction: DirectionName },
    }

    #[derive(Debug, Clone, Copy, Deserialize)]
    #[serde(rename_all = "lowercase")]
    enum PlaneName {
        Xy,
        Xz,
        Yz,
    }

    #[derive(Debug, Clone, Copy, Deserialize)]
    enum DirectionName {
        #[serde(rename = "+")]
        Plus,
        #[serde(rename = "-", alias = "−")]
        Minus,
    }

    impl From<PlaneName> for Plane {
        fn from(p: PlaneName) -> Plane {
            match p {
                PlaneName::Xy => Plane::Xy,
                PlaneName::Xz => Plane::Xz,
                PlaneName::Yz => Plane::Yz,
            }
        }
    }

    impl From<DirectionName> for Direction {
        fn from(d: DirectionName) -> Direction {
            match d {
                DirectionName::Plus => Direction::Positive,
                DirectionName::Minus => Direction::Negative,
            }
        }
    }

    impl ParameterTable {
        fn apply(&self, base: Parameters) -> Parameters {
            Parameters {
                divisions: self.divisions.unwrap_or(base.divisions),
                position_tolerance_mm: self.position_tolerance_mm.unwrap_or(base.position_tolerance_mm),
                orientation_tolerance_deg: self.orientation_tolerance_deg.unwrap_or(base.orientation_tolerance_deg),
                max_iterations: self.max_iterations.unwrap_or(base.max_iterations),
                orientation: match self.orientation {
                    Some(OrientationName::Slerp) => OrientationInterpolation::Slerp,
                    Some(OrientationName::NsaLinear) => OrientationInterpolation::NsaLinear,
                    None => base.orientation,
                },
                unreachable: match self.unreachable {
                    Some(UnreachableName::Stop) => Unreachable::Stop,
                    Some(UnreachableName::Continue) => Unreachable::Continue,
                    None => base.unreachable,
                },
                max_step_deg: self.max_step_deg.unwrap_or(base.max_step_deg),
            }
        }
    }

    fn check_parameters(p: &Parameters, file: &str, place: &str) -> Result<(), PlanError> {
        let bad = |field: &str, why: &str| PlanError::InvalidTask {
            file: file.to_string(),
            message: format!("{place}: `{field}` {why}"),
        };
        if !(1..=MAX_DIVISIONS).contains(&p.divisions) {
            return Err(bad("divisions", &format!("must be from 1 to {MAX_DIVISIONS}")));
        }
        if !(p.position_tolerance_mm.is_finite() && p.position_tolerance_mm > 0.0) {
            return Err(bad("position_tolerance_mm", "must be a positive number"));
        }
        if !(p.orientation_tolerance_deg.is_finite() && p.orientation_tolerance_deg > 0.0) {
            return Err(bad("orientation_tolerance_deg", "must be a positive number"));
        }
        if !(1..=MAX_ITERATIONS).contains(&p.max_iterations) {
            return Err(bad("max_iterations", &format!("must be from 1 to {MAX_ITERATIONS}")));
        }
        if p.max_step_deg.is_nan() || p.max_step_deg <= 0.0 {
            return Err(bad("max_step_deg", "must be positive (inf for no limit)"));
        }
        Ok(())
    }

    fn finite<const N: usize>(values: &[f64; N], file: &str, place: &str) -> Result<(), PlanError> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(PlanError::InvalidTask {
                file: file.to_string(),
                message: format!("{place}: value {} is not a finite number ({})", i + 1, values[i]),
            }),
            None => Ok(()),
        }
    }

    impl TaskFile {
        pub(super) fn into_task(self, file: &str) -> Result<Task, PlanError> {
            let parameters = self.parameters.apply(Parameters::default());
            check_parameters(&parameters, file, "[parameters]")?;
            finite(&self.start_deg, file, "start_deg")?;
            if self.segment.is_empty() {
                return Err(PlanError::InvalidTask {
                    file: file.into(),
                    message: "the task has no [[segment]]".into(),
                });
            }
            let mut segments = Vec::with_capacity(self.segment.len());
            for (i, s) in self.segment.into_iter().enumerate() {
                let place = format!("segment {}", i + 1);
                finite(&s.to, file, &format!("{place} `to`"))?;
                let own = ParameterTable {
                    divisions: s.divisions,
                    position_tolerance_mm: s.position_tolerance_mm,
                    orientation_tolerance_deg: s.orientation_tolerance_deg,
                    max_iterations: s.max_iterations,
                    orientation: None,
                    unreachable: None,
                    max_step_deg: None,
                };
                let seg_parameters = own.apply(parameters);
                check_parameters(&seg_parameters, file, &place)?;
                let path = match s.path {
                    PathEntry::Name(PathName::Linear) => PathKind::Linear,
                    PathEntry::Table(PathTable::Semicircle { plane, direction }) => {
                        PathKind::Semicircle { plane: plane.into(), direction: direction.into() }
                    }
                    PathEntry::Table(PathTable::Arc { via }) => {
                        finite(&via, file, &format!("{place} arc `via`"))?;
                        PathKind::Arc { via_mm: Vector3::from(via) }
                    }
                    PathEntry::Table(PathTable::Circle { centre, plane, direction }) => {
                        finite(&centre, file, &format!("{place} circle `centre`"))?;
                        PathKind::Circle {
                            centre_mm: Vector3::from(centre),
                            plane: plane.into(),
                            direction: direction.into(),
                        }
                    }
                };
                segments.push(Segment {
                    target: Pose::from_array(s.to),
                    target_xyz_rpy: s.to,
                    path,
                    parameters: seg_parameters,
                });
            }
            for (name, [min, max]) in &self.joint_limits {
                if !(min.is_finite() && max.is_finite() && min <= max) {
                    return Err(PlanError::InvalidTask {
                        file: file.into(),
                        message: format!("[joint_limits] {name}: need finite [min, max] with min <= max"),
                    });
                }
            }
            Ok(Task {
                robot: self.robot,
                start_deg: self.start_deg,
                cell: self.cell,
                parameters,
                segments,
                joint_limits_deg: self.joint_limits.into_iter().collect(),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"
robot = "manutec-r3"
start_deg = [0, 0, 0, 0, 0, 0]

[parameters]
divisions = 20
orientation = "nsa-linear"

[[segment]]
to = [950.0, -250.0, 1430.0, 0.0, 25.0, 30.0]
path = "linear"

[[segment]]
to = [850.0, 0.0, 1495.0, 10.0, 0.0, 30.0]
path = { semicircle = { plane = "xy", direction = "+" } }
divisions = 60
"#;

    #[test]
    fn parses_the_documented_layout() {
        let task = Task::from_toml_str(SAMPLE, "t.toml").unwrap();
        assert_eq!(task.segments.len(), 2);
        assert_eq!(task.segments[0].parameters.divisions, 20);
        assert_eq!(task.segments[1].parameters.divisions, 60);
        assert_eq!(task.segments[1].parameters.orientation, OrientationInterpolation::NsaLinear);
        assert!(matches!(
            task.segments[1].path,
            PathKind::Semicircle { plane: Plane::Xy, direction: Direction::Positive }
        ));
    }

    #[test]
    fn unknown_path_type_names_line_and_column() {
        let text = SAMPLE.replace("path = \"linear\"", "path = \"spline\"");
        let e = Task::from_toml_str(&text, "t.toml").unwrap_err();
        let PlanError::Task { line, .. } = &e else { panic!("{e:?}") };
        assert_eq!(*line, 11, "{e}");
    }

    #[test]
    fn nan_target_is_refused() {
        let text = SAMPLE.replace("950.0, -250.0", "nan, -250.0");
        let e = Task::from_toml_str(&text, "t.toml").unwrap_err().to_string();
        assert!(e.contains("segment 1") && e.contains("not a finite"), "{e}");
    }

    #[test]
    fn zero_divisions_is_refused() {
        let text = SAMPLE.replace("divisions = 60", "divisions = 0");
        let e = Task::from_toml_str(&text, "t.toml").unwrap_err().to_string();
        assert!(e.contains("segment 2") && e.contains("divisions"), "{e}");
    }
}
