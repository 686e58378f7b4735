#![doc = include_str!("../README.md")]

mod chain;
mod description;
mod dh_table;
mod error;
mod fk;
pub mod generated_body;
mod geometry;
pub mod ik;
mod jacobian;
pub mod jog;
mod local_vectors;
mod number;
pub mod pinv;
mod pose;
mod robot;
pub mod urdf;

pub use chain::{Chain, Convention, DhRow, GeneralChain, GeneralJoint, dh_transform};
pub use description::{
    BodyPartDescription, DEFAULT_ACCEL_DEG_S2, DEFAULT_SPEED_DEG_S, JointDescription, JointGeometry, PointDescription,
    RobotDescription,
};
pub use dh_table::{FLANGE_TOLERANCE, FLANGE_TOLERANCE_MM};
pub use error::{Invalid, KinError, NoClosedForm, UrdfProblem};
pub use generated_body::RADIUS_FRACTIONS;
pub use ik::{AnalyticSolution, Configuration, Elbow, IkOptions, IkSolution, Inverse, LimitPolicy, Shoulder, Wrist};
pub use jacobian::{pose_error, rotation_angle, rotation_error, twist_to_frame};
pub use jog::JogFrame;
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
