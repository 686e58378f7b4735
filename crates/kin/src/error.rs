//! The errors of the kinematics crate. Names from a description file are quoted as short
//! excerpts: a file may hold a name of a mebibyte.

use trajeto_io::{ErrorCode, ErrorKind, FileError, excerpt};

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

    /// A URDF that does not describe a 6R arm trajeto can take; `file` names it. (Boxed:
    /// the problems name several links and joints, and every result carries this type.)
    #[error("{file}{}: {problem}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Urdf { file: String, line: Option<usize>, problem: Box<UrdfProblem> },

    /// A robot that cannot be written as a description file.
    #[error("robot `{robot}` cannot be written as TOML: {message}")]
    Unwritable { robot: String, message: String },

    /// A tip link was given for a robot that is not a URDF.
    #[error("`{robot}` is not a URDF: a tip (`{tip}`) chooses a URDF's last link, other robots have none to choose")]
    TipOfNonUrdf { robot: String, tip: String },
}

impl KinError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            KinError::UnknownRobot { .. } => ErrorKind::NotFound,
            KinError::File(e) => e.kind(),
            _ => ErrorKind::BadInput,
        }
    }

    /// Its id and params (joints 1-based, as the message says them).
    pub fn code(&self) -> ErrorCode {
        let whole = self.to_string();
        match self {
            KinError::UnknownRobot { name, .. } => ErrorCode::new("unknown_robot").text("name", excerpt(name)),
            KinError::File(e) => e.code(),
            KinError::Description { file, line, .. } => ErrorCode::bad_file(file, Some(*line), &whole),
            KinError::Urdf { file, line, .. } => ErrorCode::bad_file(file, *line, &whole),
            KinError::Invalid { origin, problem } => {
                ErrorCode::new("bad_robot").text("robot", excerpt(origin)).text("problem", problem)
            }
            KinError::WrongJointCount { expected, got } => {
                ErrorCode::new("joint_count").count("expected", *expected).count("got", *got)
            }
            KinError::JointNotFinite { joint, value } => ErrorCode::new("bad_value")
                .text("field", format!("joint {joint}"))
                .number("value", *value)
                .text("range", "a finite number"),
            KinError::NotAPose { problem } => ErrorCode::new("not_a_pose").text("problem", problem),
            KinError::OutOfLimit { joint, value_deg, min_deg, max_deg } => {
                ErrorCode::beyond_limit(*joint, *value_deg, *min_deg, *max_deg)
            }
            KinError::NoJoint { index } => ErrorCode::new("no_joint").count("joint", index + 1),
            KinError::UnknownJoint { name, .. } => ErrorCode::new("unknown_joint").text("name", excerpt(name)),
            KinError::BadOption { option, problem } => {
                ErrorCode::new("bad_option").text("option", option).text("range", problem)
            }
            KinError::Unreachable { .. } | KinError::OutOfReach { .. } | KinError::NoSolutionWithinLimits { .. } => {
                ErrorCode::new("out_of_reach").text("problem", whole)
            }
            KinError::NoAnalyticSolution { robot, .. } => {
                ErrorCode::new("no_analytic_solution").text("robot", excerpt(robot))
            }
            KinError::Unwritable { robot, .. } => ErrorCode::new("unwritable_robot").text("robot", excerpt(robot)),
            KinError::TipOfNonUrdf { robot, .. } => ErrorCode::new("tip_of_non_urdf").text("robot", excerpt(robot)),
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
    #[error("joint {joint} `{}` is a {} but joint 1 is a {}: a chain has one form", excerpt(.name), form(*.general), form(!*.general))]
    MixedForms { joint: usize, name: String, general: bool },
    #[error("`convention` is for DH tables; this chain's joints have `origin` and `axis`")]
    ConventionOfGeneralChain,
    #[error("`flange` is for general chains; a DH table's last frame is its flange (use `tool` for a TCP)")]
    FlangeOfDhTable,
    #[error("joint {joint} `{}`: the chain is not a DH table, so it has no DH row to set", excerpt(.name))]
    NotADhTable { joint: usize, name: String },
    #[error("joint {joint} `{}`: `axis` is not the chain's axis at q = 0, {derived:?}", excerpt(.name))]
    AxisDisagrees { joint: usize, name: String, derived: [f64; 3] },
    #[error(
        "the points of interest end {distance_mm:.6} mm from the flange (at q = 0 or one of two other \
         configurations): the local-vector model must describe the same arm as the chain (§4.3; its last \
         point `{}` is the flange)",
        excerpt(.point)
    )]
    PointsMissTheFlange { point: String, distance_mm: f64 },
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

fn form(general: bool) -> &'static str {
    if general { "general chain's joint (origin, axis)" } else { "DH row" }
}

/// Why a robot has no closed-form inverse kinematics here: the closed form needs a
/// spherical wrist (axes 4, 5 and 6 meeting in one point) and first three axes it can solve.
/// Axes are 1-based, as the joints; lengths are at q = 0.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoClosedForm {
    #[error("axes {first} and {second} are {distance_mm} mm apart")]
    AxesApart { first: usize, second: usize, distance_mm: f64 },
    #[error("axes {first} and {second} are parallel and {distance_mm} mm apart")]
    AxesParallel { first: usize, second: usize, distance_mm: f64 },
    #[error("axes 4 and 6 cross axis 5 at points {distance_mm} mm apart")]
    WristNotOnePoint { distance_mm: f64 },
    #[error("axes 1, 2 and 3 are parallel: the wrist centre cannot leave its plane")]
    PlanarArm,
}

/// Why a URDF is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfProblem {
    #[error("not a URDF robot (XML): {message}")]
    NotXml { message: String },
    #[error("joint `{joint}`: its {end} link `{link}` does not exist")]
    MissingLink { joint: String, end: &'static str, link: String },
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    TwoParents { link: String, first: String, second: String },
    #[error("the links form no tree with one root (roots: {})", if roots.is_empty() { "none".to_string() } else { roots.join(", ") })]
    Roots { roots: Vec<String> },
    #[error("there is no link `{tip}` to end the chain at (links: {})", links.join(", "))]
    UnknownTip { tip: String, links: Vec<String> },
    #[error(
        "links {} are each reached through {joints} movable joints and none is `tool0`: choose the tip (--tip LINK, or tip = \"…\")",
        candidates.join(", ")
    )]
    AmbiguousTip { candidates: Vec<String>, joints: usize },
    #[error("joint `{joint}` is {kind}: trajeto takes revolute joints only")]
    NotRevolute { joint: String, kind: &'static str },
    #[error("joint `{joint}` is continuous without limits: give it <limit lower=… upper=…> or make it revolute")]
    ContinuousWithoutLimits { joint: String },
    #[error("joint `{joint}` has no limits: give it <limit lower=… upper=…>")]
    NoLimits { joint: String },
    #[error("joint `{joint}` mimics `{leader}`: trajeto takes six independent joints")]
    Mimic { joint: String, leader: String },
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis { joint: String },
    #[error("joint `{joint}`: a number is not finite")]
    NotFinite { joint: String },
    #[error("joint `{joint}` is a seventh movable joint between `{root}` and `{tip}`: trajeto takes six")]
    SeventhJoint { joint: String, root: String, tip: String },
    #[error("only {found} movable joints between `{root}` and `{tip}`: trajeto takes six")]
    TooFewJoints { found: usize, root: String, tip: String },
}

impl UrdfProblem {
    /// The element the problem is about, as its tag and name (`("joint", "joint_3")`), so
    /// that the message can give its line.
    pub fn element(&self) -> Option<(&'static str, &str)> {
        match self {
            UrdfProblem::MissingLink { joint, .. }
            | UrdfProblem::NotRevolute { joint, .. }
            | UrdfProblem::ContinuousWithoutLimits { joint }
            | UrdfProblem::NoLimits { joint }
            | UrdfProblem::Mimic { joint, .. }
            | UrdfProblem::ZeroAxis { joint }
            | UrdfProblem::NotFinite { joint }
            | UrdfProblem::SeventhJoint { joint, .. } => Some(("joint", joint)),
            UrdfProblem::TwoParents { link, .. } => Some(("link", link)),
            UrdfProblem::NotXml { .. }
            | UrdfProblem::Roots { .. }
            | UrdfProblem::UnknownTip { .. }
            | UrdfProblem::AmbiguousTip { .. }
            | UrdfProblem::TooFewJoints { .. } => None,
        }
    }
}
