//! The errors of the kinematics crate. Names from a description file are quoted as short
//! excerpts: a file may hold a name of a mebibyte.

use trajeto_io::{ErrorKind, FileError, excerpt};

use crate::pose::PoseProblem;

/// What can go wrong when loading a robot, editing it or computing its kinematics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KinError {
    /// No built-in robot has this name, and no file either.
    #[error("unknown robot `{}` (built-in robots: {}; or give a description file)", excerpt(.name), known.join(", "))]
    UnknownRobot { name: String, known: Vec<&'static str> },

    #[error(transparent)]
    File(#[from] FileError),

    /// A description file is not valid TOML or does not fit the format.
    #[error("{file}:{line}:{column}: {message}")]
    Description { file: String, line: usize, column: usize, message: String },

    /// A description (or an edit of a robot) that describes an impossible robot; `origin`
    /// is the description file or the robot's name.
    #[error("{origin}: {problem}")]
    Invalid { origin: String, problem: Invalid },

    /// A joint vector does not have one value per joint.
    #[error("expected {expected} joint values, got {got}")]
    WrongJointCount { expected: usize, got: usize },

    /// A joint value is NaN or infinite (1-based joint).
    #[error("joint {joint} is not a finite number ({value})")]
    JointNotFinite { joint: usize, value: f64 },

    /// A target or placement that is not a rigid pose.
    #[error("not a pose: {problem}")]
    NotAPose { problem: PoseProblem },

    /// A joint value lies outside its limits (1-based joint).
    #[error("joint {joint} = {:.4}° is outside its limits [{min_deg}°, {max_deg}°]", trajeto_io::Short(*.value_deg))]
    OutOfLimit { joint: usize, value_deg: f64, min_deg: f64, max_deg: f64 },

    /// A joint index (0-based) beyond the sixth joint.
    #[error("there is no joint {}: the arm has 6", index + 1)]
    NoJoint { index: usize },

    /// A joint name that the robot does not have.
    #[error("robot `{}` has no joint `{}` (its joints: {})", excerpt(.robot), excerpt(.name), excerpt(&valid.join(", ")))]
    UnknownJoint { robot: String, name: String, valid: Vec<String> },

    /// An option outside its range (see the options' `validate`).
    #[error("{option}: {problem}")]
    BadOption { option: &'static str, problem: String },

    /// The inverse kinematics did not reach the target.
    #[error(
        "pose not reached after {iterations} iterations: best attempt is {position_error_mm:.3} mm and \
         {orientation_error_deg:.3}° away from the target"
    )]
    Unreachable { iterations: usize, position_error_mm: f64, orientation_error_deg: f64 },

    /// The wrist centre lies outside the arm's reach (analytic solver).
    #[error("pose out of reach: the wrist centre is {distance_mm:.3} mm outside the arm's workspace")]
    OutOfReach { distance_mm: f64 },

    /// Every closed-form solution violates a joint limit.
    #[error("no solution within the joint limits ({outside} solutions exist outside them)")]
    NoSolutionWithinLimits { outside: usize },

    /// The robot has no closed-form inverse.
    #[error("robot `{}` has no analytic inverse kinematics: {reason}; use the numeric method", excerpt(.robot))]
    NoAnalyticSolution { robot: String, reason: NoClosedForm },
}

impl KinError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            KinError::UnknownRobot { .. } => ErrorKind::NotFound,
            KinError::File(e) => e.kind(),
            _ => ErrorKind::BadInput,
        }
    }
}

/// Why a description or an edit describes an impossible robot. Joints are 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Invalid {
    #[error("expected 6 [[joint]] tables, found {found}")]
    JointCount { found: usize },
    #[error("`{field}` must be finite numbers")]
    NotFinite { field: &'static str },
    #[error("joint {joint} `{}`: `{field}` is not a finite number", excerpt(.name))]
    JointNotFinite { joint: usize, name: String, field: &'static str },
    #[error("joint {joint} `{}`: min {min_deg}° is above max {max_deg}°", excerpt(.name))]
    LimitsReversed { joint: usize, name: String, min_deg: f64, max_deg: f64 },
    #[error("joint {joint} `{}`: `{field}` must be positive", excerpt(.name))]
    NotPositive { joint: usize, name: String, field: &'static str },
    #[error("joint {joint} `{}`: `axis` must be a non-zero vector", excerpt(.name))]
    ZeroAxis { joint: usize, name: String },
    #[error("two joints are named `{}`", excerpt(.name))]
    DuplicateJoint { name: String },
    #[error("home_deg: joint {joint} = {}° is outside its limits [{min_deg}°, {max_deg}°]", trajeto_io::Short(*.value_deg))]
    HomeOutOfLimits { joint: usize, value_deg: f64, min_deg: f64, max_deg: f64 },
    #[error("at least one [[point]] (the base origin) is required")]
    NoPoints,
    #[error("point `{}` needs a parent", excerpt(.point))]
    PointNeedsParent { point: String },
    #[error("point `{}`: parent `{}` must be defined before it", excerpt(.point), excerpt(.parent))]
    PointParentUndefined { point: String, parent: String },
    #[error("point `{}`: frame {frame} is not in 1..=7", excerpt(.point))]
    PointFrame { point: String, frame: usize },
    #[error("body part of `{}`: frame {frame} is not in 0..=6", excerpt(.link))]
    BodyFrame { link: String, frame: usize },
    #[error(
        "body part of `{}`: dimensions and surface_mm must be finite and non-negative, pose and probe points finite",
        excerpt(.link)
    )]
    BodyDimension { link: String },
}

/// Why a robot has no closed-form inverse kinematics here. Joints are 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoClosedForm {
    #[error("the closed form is written for standard DH tables")]
    Convention,
    #[error("joint {joint} has α = {alpha_deg}°, the closed form needs {needed_deg}°")]
    Twist { joint: usize, alpha_deg: f64, needed_deg: f64 },
    #[error("joint {joint} has a = {a_mm} mm (an elbow or wrist offset)")]
    LinkOffset { joint: usize, a_mm: f64 },
    #[error("joint {joint} has d = {d_mm} mm (a shoulder or wrist offset)")]
    JointOffset { joint: usize, d_mm: f64 },
    #[error("the upper arm or the forearm has zero length")]
    ZeroLink,
}
