//! The error of the planning crate, and the problems it reports.

use trajeto_io::{ErrorCode, ErrorKind, FileError, Short};
use trajeto_kin::KinError;
use trajeto_scene::SceneError;

use crate::interp::InterpError;
use crate::job::Stop;
use crate::path::PathProblem;
use crate::timing::TimingError;
use crate::trajectory::{EditError, TrajectoryFileError};

/// What can go wrong when reading, planning, checking, editing or writing.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    #[error(transparent)]
    File(#[from] FileError),

    #[error(transparent)]
    Robot(#[from] KinError),

    #[error(transparent)]
    Scene(#[from] SceneError),

    /// The task file is not valid TOML or does not fit the format.
    #[error("{file}:{line}:{column}: {message}")]
    TaskSyntax { file: String, line: usize, column: usize, message: String },

    /// The task file is well formed but asks for something impossible.
    #[error("{file}: {place}: {problem}")]
    InvalidTask { file: String, place: Place, problem: TaskProblem },

    /// The task's `[joint_limits]` do not fit its robot.
    #[error("{file}: [joint_limits]")]
    JointLimits { file: String, source: KinError },

    /// The task's start joints are outside the robot's limits.
    #[error("start_deg")]
    Start { source: KinError },

    /// A segment's path cannot be built (1-based segment).
    #[error("segment {segment}: {problem}")]
    Segment { segment: usize, problem: PathProblem },

    /// An option outside its range (see the options' `validate`).
    #[error("{option}: {range}")]
    BadOption { option: &'static str, range: &'static str },

    /// A job was cancelled or reached a limit where nothing partial is of use.
    #[error("stopped: {0}")]
    Stopped(Stop),

    #[error(transparent)]
    TrajectoryFile(#[from] TrajectoryFileError),

    #[error(transparent)]
    Edit(#[from] EditError),

    #[error(transparent)]
    Interp(#[from] InterpError),

    #[error(transparent)]
    Timing(#[from] TimingError),
}

impl PlanError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            PlanError::File(e) => e.kind(),
            PlanError::Robot(e) | PlanError::JointLimits { source: e, .. } | PlanError::Start { source: e } => e.kind(),
            PlanError::Scene(e) => e.kind(),
            PlanError::Edit(EditError::NoSuchPoint { .. }) => ErrorKind::NotFound,
            PlanError::Stopped(_) => ErrorKind::Refused,
            _ => ErrorKind::BadInput,
        }
    }

    /// Its id and params: a file that does not read as a task or a trajectory is `bad_file`.
    pub fn code(&self) -> ErrorCode {
        let whole = self.to_string();
        match self {
            PlanError::File(e) => e.code(),
            PlanError::Robot(e) | PlanError::JointLimits { source: e, .. } | PlanError::Start { source: e } => e.code(),
            PlanError::Scene(e) => e.code(),
            PlanError::TaskSyntax { file, line, .. } => ErrorCode::bad_file(file, Some(*line), &whole),
            PlanError::InvalidTask { file, place, problem } => {
                ErrorCode::new("bad_task").text("path", file).text("place", place).text("problem", problem)
            }
            PlanError::Segment { segment, problem } => {
                ErrorCode::new("bad_segment").count("segment", *segment).text("problem", problem)
            }
            PlanError::BadOption { option, range } => {
                ErrorCode::new("bad_option").text("option", option).text("range", range)
            }
            PlanError::Stopped(stop) => ErrorCode::new("stopped").text("reason", stop),
            PlanError::TrajectoryFile(e) => {
                let (file, line) = match e {
                    TrajectoryFileError::OtherRobot { file, named, given } => {
                        return ErrorCode::new("other_robot")
                            .path("path", file)
                            .text("named", trajeto_io::excerpt(named))
                            .text("given", trajeto_io::excerpt(given));
                    }
                    TrajectoryFileError::NotATrajectory { file }
                    | TrajectoryFileError::BadHeaderValue { file, .. }
                    | TrajectoryFileError::NonFiniteValue { file, .. } => (file, None),
                    TrajectoryFileError::Header { file, line, .. }
                    | TrajectoryFileError::Truncated { file, line, .. }
                    | TrajectoryFileError::MissingValue { file, line, .. }
                    | TrajectoryFileError::ColumnCount { file, line, .. }
                    | TrajectoryFileError::BadNumber { file, line, .. }
                    | TrajectoryFileError::NonFinite { file, line, .. }
                    | TrajectoryFileError::BadMark { file, line, .. } => (file, Some(*line)),
                };
                ErrorCode::bad_file(&file.display().to_string(), line, &whole)
            }
            PlanError::Edit(EditError::NoSuchPoint { number, len }) => {
                ErrorCode::new("no_point").count("number", *number).count("len", *len)
            }
            PlanError::Edit(e) => ErrorCode::new("bad_edit").text("problem", e),
            PlanError::Interp(e) => ErrorCode::new("bad_interp").text("problem", e),
            PlanError::Timing(e) => ErrorCode::new("bad_timing").text("problem", e),
        }
    }
}

/// Where in a task a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    Parameters,
    Start,
    /// 1-based.
    Segment(usize),
    JointLimits,
    Task,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Parameters => f.write_str("[parameters]"),
            Place::Start => f.write_str("start_deg"),
            Place::Segment(i) => write!(f, "segment {i}"),
            Place::JointLimits => f.write_str("[joint_limits]"),
            Place::Task => f.write_str("the task"),
        }
    }
}

/// Why a task asks for something impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TaskProblem {
    #[error("the task has no [[segment]]")]
    NoSegments,
    #[error("`{field}` = {} is out of range: {range}", Short(*.value))]
    OutOfRange { field: &'static str, value: f64, range: &'static str },
    #[error("`{field}` holds a value that is not a finite number")]
    NotFinite { field: &'static str },
    #[error("`{joint}` needs finite [min, max] with min <= max")]
    Limits { joint: String },
}
