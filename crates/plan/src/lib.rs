//! Trajeto: Cartesian task planning, joint interpolation and filters, timing and trajectory
//! files (thesis §5, §8, Annexes VIII.1, X, XI).

pub mod check;
mod error;
pub mod generator;
pub mod interp;
pub mod job;
mod orientation;
pub mod path;
pub mod report;
pub mod task;
pub mod timing;
pub mod trajectory;

pub use check::{CheckOptions, DEFAULT_SAFETY_MM, TrajectoryCheck, check_trajectory};
pub use error::{Place, PlanError, TaskProblem};
pub use generator::{Cause, Failure, Plan, PlanOptions, SegmentOutcome, plan};
pub use job::{CancelToken, Job, Limits, Progress, Stop};
pub use orientation::{OrientationInterpolation, OrientationPath};
pub use report::{CollisionInterval, PlanReport, SegmentReport};
pub use task::{Parameters, Segment, Task, Unreachable};
