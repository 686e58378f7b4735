//! The error of the control crate. Stops of the arm are not errors: they are states the
//! snapshots and events report ([`crate::StopReason`]).

use std::path::PathBuf;

use trajeto_app::AppError;
use trajeto_io::{ErrorKind, FileError};
use trajeto_kin::KinError;
use trajeto_plan::PlanError;
use trajeto_scene::SceneError;

/// What can go wrong when setting up, commanding or recording the controller.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    #[error("`{url}` is not a Modbus device address: {problem}")]
    BadAddress { url: String, problem: &'static str },

    #[error("cannot connect to the I/O device at {address}")]
    Connect { address: String, source: std::io::Error },

    #[error("cannot listen on {address}")]
    Bind { address: String, source: std::io::Error },

    #[error("a thread could not be started")]
    Thread(#[source] std::io::Error),

    #[error("{what} is {value}; it must be {range}")]
    BadValue { what: &'static str, value: f64, range: &'static str },

    #[error("`{text}` is not a fault: {problem}")]
    BadFault { text: String, problem: &'static str },

    #[error("{}: {problem}", path.display())]
    BadFile { path: PathBuf, problem: String },

    #[error("the operator name `{name}` is empty or taken")]
    OperatorName { name: String },

    #[error("no operator has this token")]
    NotAuthenticated,

    #[error("the control lock is held by `{holder}`")]
    LockHeld { holder: String },

    #[error("this operator does not hold the control lock")]
    NotHolder,

    #[error("the controller is not running")]
    NotRunning,

    #[error("the controller's command queue is full; try again")]
    Busy,

    #[error("{command} needs {needs}")]
    WrongMode { command: &'static str, needs: &'static str },

    #[error("the arm was stopped: {reason}")]
    Stopped { reason: String },

    #[error("the line cannot be planned: {reason}")]
    Unplanned { reason: String },

    #[error("base identification: {problem}")]
    BaseIdentification { problem: &'static str },

    #[error("calibration: {problem}")]
    Calibration { problem: String },

    #[error("recording {}", path.display())]
    Recording { path: PathBuf, source: mcap::McapError },

    #[error("the space mouse's socket {}", path.display())]
    SpaceMouse { path: PathBuf, source: std::io::Error },

    #[error(transparent)]
    File(#[from] FileError),

    #[error(transparent)]
    Robot(#[from] KinError),

    #[error(transparent)]
    Plan(#[from] PlanError),

    #[error(transparent)]
    Scene(#[from] SceneError),

    #[error(transparent)]
    App(#[from] AppError),
}

impl ControlError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            ControlError::BadAddress { .. }
            | ControlError::BadValue { .. }
            | ControlError::BadFault { .. }
            | ControlError::BadFile { .. }
            | ControlError::BaseIdentification { .. }
            | ControlError::Unplanned { .. }
            | ControlError::Calibration { .. } => ErrorKind::BadInput,
            ControlError::NotAuthenticated | ControlError::NotHolder => ErrorKind::Refused,
            ControlError::LockHeld { .. }
            | ControlError::OperatorName { .. }
            | ControlError::Stopped { .. }
            | ControlError::Busy
            | ControlError::WrongMode { .. } => ErrorKind::Conflict,
            ControlError::Connect { .. } | ControlError::SpaceMouse { .. } => ErrorKind::NotFound,
            ControlError::Bind { .. }
            | ControlError::Thread(_)
            | ControlError::NotRunning
            | ControlError::Recording { .. } => ErrorKind::Internal,
            ControlError::File(e) => e.kind(),
            ControlError::Robot(e) => e.kind(),
            ControlError::Plan(e) => e.kind(),
            ControlError::Scene(e) => e.kind(),
            ControlError::App(e) => e.kind(),
        }
    }
}
