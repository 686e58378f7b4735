//! The geometry of jogging the tool centre point: a displacement along and about the axes of
//! the world's frame or the tool's. Simula's jog keys and the supervisor's keyboard and
//! space-mouse modes move the same way, so they share this.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::Pose;

/// The frame a Cartesian jog moves along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JogFrame {
    /// The world's axes.
    #[default]
    World,
    /// The tool's own axes: "forward along the tool" is `z`.
    Tool,
}

/// `pose` moved by `linear_mm` and turned by `angular_rad` (a rotation vector) along and about
/// the axes of `frame`, through the TCP: world axes move and turn the tool about the world's
/// x, y, z; tool axes in its own frame.
pub fn displaced(pose: &Pose, linear_mm: &Vector3<f64>, angular_rad: &Vector3<f64>, frame: JogFrame) -> Pose {
    let turn = *Rotation3::from_scaled_axis(*angular_rad).matrix();
    match frame {
        JogFrame::World => Pose::from_parts(turn * pose.rotation, pose.position_mm + linear_mm),
        JogFrame::Tool => Pose::from_parts(pose.rotation * turn, pose.position_mm + pose.rotation * linear_mm),
    }
}

/// `pose` moved by `amount` (mm or deg) along Cartesian coordinate `axis` (x, y, z, ψ, θ, φ;
/// 0 … 5) of `frame`.
pub fn moved(pose: &Pose, axis: usize, amount: f64, frame: JogFrame) -> Pose {
    let unit = Vector3::ith(axis % 3, 1.0);
    match axis < 3 {
        true => displaced(pose, &(unit * amount), &Vector3::zeros(), frame),
        false => displaced(pose, &Vector3::zeros(), &(unit * amount.to_radians()), frame),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_and_tool_moves() {
        let pose = Pose::from_xyz_rpy(100.0, 0.0, 0.0, 0.0, 90.0, 0.0); // tool z along world +x
        let along_tool_z = moved(&pose, 2, 10.0, JogFrame::Tool);
        assert!((along_tool_z.position_mm - Vector3::new(110.0, 0.0, 0.0)).norm() < 1e-12);
        let along_world_z = moved(&pose, 2, 10.0, JogFrame::World);
        assert!((along_world_z.position_mm - Vector3::new(100.0, 0.0, 10.0)).norm() < 1e-12);
        let turned = moved(&Pose::IDENTITY, 5, 30.0, JogFrame::World);
        assert!((turned.rpy()[2] - 30.0).abs() < 1e-12);
        // About the tool's x, the tool turns in its own frame: its z leaves world +x.
        let about_tool_x = moved(&pose, 3, 90.0, JogFrame::Tool);
        assert!((about_tool_x.rotation.column(2) - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    }
}
