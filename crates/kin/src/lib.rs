#![doc = include_str!("../README.md")]

mod chain;
mod description;
mod error;
mod fk;
pub mod ik;
mod jacobian;
mod local_vectors;
mod number;
pub mod pinv;
mod pose;
mod robot;

pub use chain::{Chain, Convention, DhRow, dh_transform};
pub use description::{BodyPartDescription, JointDescription, PointDescription, RobotDescription};
pub use error::{Invalid, KinError, NoClosedForm};
pub use ik::{AnalyticSolution, Configuration, Elbow, IkOptions, IkSolution, Inverse, LimitPolicy, Shoulder, Wrist};
pub use jacobian::{pose_error, rotation_angle, rotation_error, twist_to_frame};
pub use number::{Number, PoseData, triple};
pub use pose::{MAX_COORDINATE_MM, Pose, PoseProblem, ROTATION_TOLERANCE, rpy_from_matrix, rpy_matrix};
pub use robot::{BodyPart, BodyShape, Joint, Mounting, PointOfInterest, Robot};

/// Number of joints of the arms trajeto handles.
pub const DOF: usize = 6;

/// Joint angles in radians (degrees only at the edges: files, CLI, JSON).
pub type JointVector = [f64; DOF];

#[cfg(test)]
mod tests {
    /// A server and a control loop share these across threads.
    #[test]
    fn library_types_are_send_and_sync() {
        fn shareable<T: Send + Sync>() {}
        shareable::<crate::Robot>();
        shareable::<crate::Pose>();
        shareable::<crate::IkOptions>();
        shareable::<crate::IkSolution>();
        shareable::<crate::AnalyticSolution>();
        shareable::<crate::KinError>();
        shareable::<crate::RobotDescription>();
    }
}
