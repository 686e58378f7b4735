//! What a viewer needs from a session, as JSON: the scene once ([`SceneModel`]), then the
//! state after every change ([`Snapshot`]). Poses are 4×4 matrices in column-major order
//! (three.js's `Matrix4.fromArray`), in mm; the viewer composes nothing and computes no
//! kinematics.

use std::path::PathBuf;

use serde::Serialize;
use trajeto_app::Project;
use trajeto_kin::{DOF, Pose};
use trajeto_plan::CheckOptions;
use trajeto_scene::{Contact, Role, Shape};

use crate::jog::JogState;

/// A pose as 16 numbers, column by column.
pub fn column_major(pose: &Pose) -> [f64; 16] {
    let m = pose.to_matrix4();
    std::array::from_fn(|i| m[(i % 4, i / 4)])
}

/// One solid to draw: its name (as contacts name it), shape and role (`None`: the robot).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartModel {
    pub name: String,
    pub shape: Shape,
    pub role: Option<Role>,
    /// For a static part, its world pose; moving parts get theirs in every [`Snapshot`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pose: Option<[f64; 16]>,
}

/// The scene of a session, sent once.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneModel {
    pub robot: String,
    pub joint_names: Vec<String>,
    /// `[min, max]` per joint, deg.
    pub limits_deg: [[f64; 2]; DOF],
    /// The robot's body parts, then the tool's.
    pub moving: Vec<PartModel>,
    pub statics: Vec<PartModel>,
    /// The cell file, if the cell came from one.
    pub cell_file: Option<PathBuf>,
    /// The tool model: flange to tool centre point, `[x, y, z, ψ, θ, φ]` (mm, deg).
    pub flange_to_tcp: [f64; 6],
    pub check: CheckOptions,
}

impl SceneModel {
    pub fn of(project: &Project, check: &CheckOptions) -> Self {
        let robot = project.robot();
        let checker = project.checker();
        Self {
            robot: robot.name().to_string(),
            joint_names: robot.joints().iter().map(|j| j.name.clone()).collect(),
            limits_deg: robot.joints().clone().map(|j| [j.min_rad.to_degrees(), j.max_rad.to_degrees()]),
            moving: checker
                .moving_parts()
                .map(|p| PartModel { name: p.name.to_string(), shape: p.shape, role: p.role, pose: None })
                .collect(),
            statics: checker
                .static_parts()
                .map(|(p, pose)| PartModel {
                    name: p.name.to_string(),
                    shape: p.shape,
                    role: p.role,
                    pose: Some(column_major(pose)),
                })
                .collect(),
            cell_file: project.cell_file().cloned(),
            flange_to_tcp: project.cell().mounting.tool.to_array(),
            check: check.clone(),
        }
    }
}

/// A session's state after a change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// The current point, 1-based as `check` numbers points; `None` when there are none.
    pub point_index: Option<usize>,
    pub point_count: usize,
    /// False once a jog has moved the arm off the current point.
    pub on_point: bool,
    pub joints_deg: [f64; DOF],
    /// `[x, y, z, ψ, θ, φ]`, mm and deg.
    pub tcp: [f64; 6],
    /// The tool centre point's frame in the world, column-major (the viewer draws it as is).
    pub tcp_pose: [f64; 16],
    /// Joints sitting at a limit.
    pub at_limit: [bool; DOF],
    /// True when the selected tests find a contact where the arm is.
    pub collision: bool,
    pub contacts: Vec<Contact>,
    /// The moving parts' world poses, in [`SceneModel::moving`] order.
    pub moving_poses: Vec<[f64; 16]>,
    /// Indices into [`SceneModel::moving`] of the parts in contact.
    pub colliding_moving: Vec<usize>,
    /// Indices into [`SceneModel::statics`] of the parts in contact.
    pub colliding_static: Vec<usize>,
    pub jog: JogState,
    /// Edited since it was opened or saved.
    pub dirty: bool,
    pub can_undo: bool,
    pub can_redo: bool,
    pub name: Option<String>,
    pub path: Option<PathBuf>,
}
