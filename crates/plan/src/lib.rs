//! Trajeto: Cartesian task planning, joint interpolation and filters, timing and trajectory
//! files (thesis §5, §8, Annexes VIII.1, X, XI).

pub mod check;
mod error;
pub mod generator;
pub mod interp;
mod orientation;
pub mod path;
pub mod report;
pub mod task;
pub mod timing;
pub mod trajectory;

pub use check::{CheckOptions, TrajectoryCheck, check_trajectory};
pub use error::PlanError;
pub use generator::{Failure, Plan, PlanOptions, SegmentOutcome, plan};
pub use orientation::{OrientationInterpolation, OrientationPath};
pub use report::{CollisionInterval, PlanReport, SegmentReport};
pub use task::{Parameters, Segment, Task, Unreachable};
