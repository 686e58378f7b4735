//! The error of the control crate. Stops of the arm are not errors: they are states the
//! snapshots and events report ([`crate::StopReason`]).

use std::path::PathBuf;

use trajeto_app::AppError;
use trajeto_io::{ErrorCode, ErrorKind, FileError};
use trajeto_kin::KinError;
use trajeto_plan::PlanError;
use trajeto_scene::SceneError;

use crate::state::{Mode, Refusal};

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

    /// The system refused a real-time request ([`crate::Realtime`]).
    #[error("{what} was refused by the system ({why}); to allow it, {allow}")]
    Realtime { what: String, why: String, allow: &'static str },

    #[error("{what} is {}; it must be {range}", trajeto_io::Short(*.value))]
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

    #[error("{command} needs {} mode", needs.name())]
    WrongMode { command: &'static str, needs: Mode },

    /// The loop refused the command (an event says so too).
    #[error("{command} refused: {refusal}")]
    Refused { command: &'static str, refusal: Refusal },

    /// The loop did not answer within a second: the command may still be carried out.
    /// `cycles`: how many the loop ran meanwhile (none: it is blocked, not slow).
    #[error("{command}: the controller did not answer within a second (its loop ran {cycles} cycles meanwhile)")]
    NoVerdict { command: &'static str, cycles: usize },

    /// A mode `set_mode` does not select.
    #[error("set_mode selects idle, master_slave, keyboard, space_mouse or animation, not {} (run and self_test have commands of their own)", mode.name())]
    NotAMode { mode: Mode },

    #[error("a {what} recording is already under way")]
    AlreadyRecording { what: &'static str },

    #[error("no {what} recording is under way")]
    NotRecording { what: &'static str },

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
            | ControlError::Calibration { .. }
            | ControlError::NotAMode { .. } => ErrorKind::BadInput,
            ControlError::Refused { refusal, .. } => match refusal {
                Refusal::Unreachable | Refusal::BeyondLimit { .. } | Refusal::NoJoint { .. } => ErrorKind::BadInput,
                _ => ErrorKind::Conflict,
            },
            ControlError::NotAuthenticated | ControlError::NotHolder | ControlError::Realtime { .. } => {
                ErrorKind::Refused
            }
            ControlError::LockHeld { .. }
            | ControlError::OperatorName { .. }
            | ControlError::Stopped { .. }
            | ControlError::Busy
            | ControlError::AlreadyRecording { .. }
            | ControlError::NotRecording { .. }
            | ControlError::WrongMode { .. } => ErrorKind::Conflict,
            ControlError::NoVerdict { .. } => ErrorKind::Internal,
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

    /// Its id and params (the console's README lists them); `command` is the op's snake_case
    /// name.
    pub fn code(&self) -> ErrorCode {
        let code = ErrorCode::new;
        match self {
            ControlError::BadAddress { url, problem } => code("bad_address").text("url", url).text("problem", problem),
            ControlError::Connect { address, .. } => code("cannot_connect").text("address", address),
            ControlError::Bind { address, .. } => code("cannot_listen").text("address", address),
            ControlError::Thread(_) => code("internal"),
            ControlError::Realtime { what, why, allow } => {
                code("realtime_refused").text("what", what).text("why", why).text("allow", allow)
            }
            ControlError::BadValue { what, value, range } => {
                code("bad_value").text("field", what).number("value", *value).text("range", range)
            }
            ControlError::BadFault { text, problem } => code("bad_fault").text("text", text).text("problem", problem),
            ControlError::BadFile { path, problem } => ErrorCode::bad_file(&path.display().to_string(), None, problem),
            ControlError::OperatorName { name } => code("name_taken").text("name", name),
            ControlError::NotAuthenticated => code("not_authenticated"),
            ControlError::LockHeld { holder } => code("lock_held").text("holder", holder),
            ControlError::NotHolder => code("not_holder"),
            ControlError::NotRunning => code("not_running"),
            ControlError::Busy => code("queue_full"),
            ControlError::WrongMode { command, needs } => {
                code("wrong_mode").text("command", command).text("needs", needs.name())
            }
            ControlError::Refused { command, refusal } => {
                let refused = code(refusal.id()).text("command", command);
                match *refusal {
                    Refusal::WrongMode { needs } => refused.text("needs", needs.name()),
                    Refusal::BeyondLimit { joint, value_deg, min_deg, max_deg } => {
                        ErrorCode::beyond_limit(joint, value_deg, min_deg, max_deg).text("command", command)
                    }
                    Refusal::NoJoint { joint } => refused.count("joint", joint + 1),
                    _ => refused,
                }
            }
            ControlError::NoVerdict { command, cycles } => {
                code("no_verdict").text("command", command).count("cycles", *cycles)
            }
            ControlError::NotAMode { mode } => code("bad_value")
                .text("field", "mode")
                .text("value", mode.name())
                .text("range", "idle, master_slave, keyboard, space_mouse or animation"),
            ControlError::AlreadyRecording { what } => code("already_recording").text("what", what),
            ControlError::NotRecording { what } => code("not_recording").text("what", what),
            ControlError::Stopped { reason } => code("run_stopped").text("reason", reason),
            ControlError::Unplanned { reason } => code("unplanned").text("reason", reason),
            ControlError::BaseIdentification { problem } => code("base_identification").text("problem", problem),
            ControlError::Calibration { problem } => code("bad_calibration").text("problem", problem),
            ControlError::Recording { path, .. } => code("cannot_record").path("path", path),
            ControlError::SpaceMouse { path, .. } => code("space_mouse").path("path", path),
            ControlError::File(e) => e.code(),
            ControlError::Robot(e) => e.code(),
            ControlError::Plan(e) => e.code(),
            ControlError::Scene(e) => e.code(),
            ControlError::App(e) => e.code(),
        }
    }
}
