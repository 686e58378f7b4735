//! Trajeto: Cartesian task planning, joint interpolation and filters, timing and trajectory
//! files (thesis §5, §8, Annexes VIII.1, X, XI).

mod error;
pub mod generator;
mod orientation;
pub mod path;
pub mod task;
pub mod trajectory;

pub use error::PlanError;
pub use generator::{plan, Failure, Plan, PlanOptions, SegmentOutcome};
pub use orientation::{OrientationInterpolation, OrientationPath};
pub use task::{Parameters, Segment, Task, Unreachable};
