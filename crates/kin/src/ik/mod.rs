//! Inverse kinematics (§4.4): the thesis's numeric "recursive method" for any robot, and a
//! closed form with every configuration for robots with a spherical wrist.

mod analytic;
mod numeric;
mod subproblems;

pub use analytic::{AnalyticSolution, Configuration, Elbow, Shoulder, Wrist};
pub(crate) use analytic::{ClosedForm, closed_form};
pub use numeric::{IkOptions, IkSolution, Inverse, LimitPolicy, MAX_ITERATIONS, MAX_RESTARTS, RESTART_STEP_DEG};
