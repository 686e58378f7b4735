//! The errors of the kinematics crate.

/// What can go wrong when loading a robot or computing its kinematics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinError {
    /// No built-in robot has this name.
    #[error("unknown robot `{name}` (built-in robots: {known})")]
    UnknownRobot { name: String, known: String },

    /// A description file could not be read.
    #[error("cannot read robot description {file}: {reason}")]
    Io { file: String, reason: String },

    /// A description file is not valid TOML or does not fit the format.
    #[error("{file}:{line}:{column}: {message}")]
    Description { file: String, line: usize, column: usize, message: String },

    /// A description file is well formed but describes an impossible robot.
    #[error("{file}: {message}")]
    InvalidRobot { file: String, message: String },

    /// A joint vector does not have one value per joint.
    #[error("expected {expected} joint values, got {got}")]
    WrongJointCount { expected: usize, got: usize },

    /// A value is NaN or infinite.
    #[error("{what} is not a finite number ({value})")]
    NotFinite { what: String, value: f64 },

    /// A joint value lies outside its limits.
    #[error("joint {joint} = {value_deg:.4}° is outside its limits [{min_deg}°, {max_deg}°]")]
    OutOfLimit { joint: usize, value_deg: f64, min_deg: f64, max_deg: f64 },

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

    /// The robot has no closed-form inverse (no spherical wrist).
    #[error("robot `{robot}` has no analytic inverse kinematics: {reason}; use the numeric method")]
    NoAnalyticSolution { robot: String, reason: String },
}
