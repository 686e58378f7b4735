#![doc = include_str!("../README.md")]

mod dh;
mod error;
pub mod ik;
mod jacobian;
mod local_vectors;
pub mod pinv;
mod pose;
mod robot;
pub mod source;

pub use dh::dh_transform;
pub use error::KinError;
pub use ik::{AnalyticSolution, Configuration, Elbow, IkOptions, IkSolution, Inverse, LimitPolicy, Shoulder, Wrist};
pub use jacobian::{pose_error, rotation_angle, rotation_error, twist_to_frame};
pub use pose::{Pose, rpy_from_matrix, rpy_matrix};
pub use robot::{BodyPart, BodyShape, DhRow, Joint, PointOfInterest, Robot};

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
    }
}
