//! Jogging (Simula's keys 1–6, Annex VIII.2): one joint, or one Cartesian coordinate of the
//! tool centre point through the inverse kinematics, in the world's frame or the tool's.

use serde::{Deserialize, Serialize};
use trajeto_kin::{JogFrame, Pose};

use crate::SimError;

/// What a jog moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    /// One joint (keys 1–6 pick joints 1–6).
    Joint,
    /// One coordinate of the tool centre point (keys 1–6 pick x, y, z, ψ, θ, φ).
    Cartesian,
}

/// The jog settings of a session.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JogState {
    pub space: Space,
    /// 0 … 5: joint 1 … 6, or x, y, z, ψ, θ, φ.
    pub axis: usize,
    pub frame: JogFrame,
    /// Joint step, deg. Default 1.
    pub joint_step_deg: f64,
    /// Cartesian step along x, y, z, mm. Default 10.
    pub linear_step_mm: f64,
    /// Cartesian step about ψ, θ, φ, deg. Default 1.
    pub angular_step_deg: f64,
}

impl Default for JogState {
    fn default() -> Self {
        Self {
            space: Space::Joint,
            axis: 0,
            frame: JogFrame::World,
            joint_step_deg: 1.0,
            linear_step_mm: 10.0,
            angular_step_deg: 1.0,
        }
    }
}

/// Largest jog step, mm or deg: a jog is a nudge.
pub const MAX_STEP: f64 = 1000.0;

impl JogState {
    /// Steps positive and at most [`MAX_STEP`], an axis from 0 to 5.
    pub fn validate(&self) -> Result<(), SimError> {
        for (what, value) in [
            ("the joint step", self.joint_step_deg),
            ("the linear step", self.linear_step_mm),
            ("the angular step", self.angular_step_deg),
        ] {
            if !(value > 0.0 && value <= MAX_STEP) {
                return Err(SimError::BadValue { what, value, range: "above 0 and at most 1000" });
            }
        }
        if self.axis > 5 {
            return Err(SimError::BadValue { what: "the axis", value: self.axis as f64, range: "0 to 5" });
        }
        Ok(())
    }

    /// The step of the selected axis, in its unit.
    pub fn step(&self) -> f64 {
        match (self.space, self.axis) {
            (Space::Joint, _) => self.joint_step_deg,
            (Space::Cartesian, 0..=2) => self.linear_step_mm,
            (Space::Cartesian, _) => self.angular_step_deg,
        }
    }
}

/// `pose` with its Cartesian coordinate `axis` (x, y, z in mm, ψ, θ, φ in deg, as
/// [`Pose::to_array`] gives them) set to `value`.
pub fn with_coordinate(pose: &Pose, axis: usize, value: f64) -> Pose {
    let mut v = pose.to_array();
    v[axis.min(5)] = value;
    Pose::from_array(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coordinate_is_set() {
        let pose = Pose::from_xyz_rpy(100.0, 0.0, 0.0, 0.0, 90.0, 0.0);
        assert_eq!(with_coordinate(&pose, 1, 25.0).xyz(), [100.0, 25.0, 0.0]);
    }

    #[test]
    fn steps_are_validated() {
        assert!(JogState::default().validate().is_ok());
        assert!(JogState { joint_step_deg: 0.0, ..JogState::default() }.validate().is_err());
        assert!(JogState { linear_step_mm: f64::NAN, ..JogState::default() }.validate().is_err());
        assert!(JogState { axis: 6, ..JogState::default() }.validate().is_err());
    }
}
