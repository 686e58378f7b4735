//! The console's errors, and the one place they become HTTP answers: a status from the
//! error's [`ErrorKind`] and a JSON body with a readable message. No handler picks a status of
//! its own, and no answer carries a file's contents: messages come from the error types, which
//! quote at most a short excerpt of a bad token.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use trajeto_app::AppError;
use trajeto_control::ControlError;
use trajeto_io::{ErrorKind, FileError, message_chain};
use trajeto_plan::PlanError;
use trajeto_scene::SceneError;
use trajeto_sim::SimError;

/// Longest message sent to the page, characters.
const MESSAGE_CHARS: usize = 600;

/// What a request or the server's start can fail with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConsoleError {
    #[error(transparent)]
    Sim(#[from] SimError),

    #[error(transparent)]
    App(#[from] AppError),

    #[error(transparent)]
    File(#[from] FileError),

    #[error(transparent)]
    Plan(#[from] PlanError),

    #[error(transparent)]
    Scene(#[from] SceneError),

    #[error(transparent)]
    Control(#[from] ControlError),

    /// A CMK request to a console started without a supervisor.
    #[error(
        "this console runs no supervisor: start it with `trajeto serve` (a virtual rig) or `--io modbus://HOST:PORT`"
    )]
    NoSupervisor,

    /// The master-arm panel on a device that is not the virtual rig, or a rig that did not
    /// answer.
    #[error("the master-arm panel: {problem}")]
    MasterPanel { problem: &'static str },

    /// A body that is not the JSON the endpoint takes (serde's message: what and where).
    #[error("bad request: {message}")]
    BadJson { message: String },

    /// A request that is well formed but makes no sense here.
    #[error("{message}")]
    BadRequest { message: String },

    /// A session id the server does not hold (never made, or expired).
    #[error("no such session: it may have expired after being left idle; reload the page")]
    NoSession,

    /// Every session slot is held by a tab that is still open.
    #[error("too many sessions open at once ({max}): close a tab and reload")]
    TooManySessions { max: usize },

    /// A primitive edited in the browser with a number out of its range.
    #[error("{part}: {field} = {value} is out of range ({range})")]
    BadPrimitive { part: String, field: &'static str, value: f64, range: &'static str },

    /// A path that is neither a page nor an endpoint.
    #[error("nothing at {path}")]
    NoPage { path: String },

    /// A WebSocket opened from another site's page.
    #[error("the console's live state is only for its own pages")]
    CrossOrigin,

    /// The tab already runs a plan or a check.
    #[error("a job is already running in this tab: wait for it or cancel it")]
    Busy,

    /// A request that ran past the server's time limit.
    #[error("the request took longer than {limit_s} s and was dropped")]
    TimedOut { limit_s: u64 },

    /// The token file could not be used.
    #[error("{}: {problem}", path.display())]
    TokenFile { path: std::path::PathBuf, problem: &'static str },

    /// The address could not be bound, or the server failed.
    #[error("{what}: {source}")]
    Io { what: String, source: std::io::Error },

    /// Something that cannot happen did (a worker thread panicked).
    #[error("internal error: {what}")]
    Internal { what: &'static str },
}

impl ConsoleError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            ConsoleError::Sim(e) => e.kind(),
            ConsoleError::App(e) => e.kind(),
            ConsoleError::File(e) => e.kind(),
            ConsoleError::Plan(e) => e.kind(),
            ConsoleError::Scene(e) => e.kind(),
            ConsoleError::Control(e) => e.kind(),
            ConsoleError::BadJson { .. }
            | ConsoleError::BadRequest { .. }
            | ConsoleError::BadPrimitive { .. }
            | ConsoleError::TokenFile { .. } => ErrorKind::BadInput,
            ConsoleError::NoSession | ConsoleError::NoPage { .. } | ConsoleError::NoSupervisor => ErrorKind::NotFound,
            ConsoleError::MasterPanel { .. } => ErrorKind::Conflict,
            ConsoleError::CrossOrigin => ErrorKind::Refused,
            ConsoleError::TooManySessions { .. } | ConsoleError::Busy => ErrorKind::Conflict,
            ConsoleError::TimedOut { .. } | ConsoleError::Io { .. } | ConsoleError::Internal { .. } => {
                ErrorKind::Internal
            }
        }
    }

    pub fn bad_request(message: impl Into<String>) -> Self {
        ConsoleError::BadRequest { message: message.into() }
    }
}

/// The status a kind of error answers with.
pub fn status_of(kind: ErrorKind) -> StatusCode {
    match kind {
        ErrorKind::BadInput => StatusCode::BAD_REQUEST,
        ErrorKind::NotFound => StatusCode::NOT_FOUND,
        ErrorKind::Refused => StatusCode::FORBIDDEN,
        ErrorKind::Conflict => StatusCode::CONFLICT,
        _ => StatusCode::INTERNAL_SERVER_ERROR,
    }
}

/// The JSON body of every error answer.
#[derive(Debug, Serialize)]
struct ErrorBody<'a> {
    /// `bad input`, `not found`, `refused`, `conflict`, `internal` or `unauthorized`.
    kind: &'a str,
    /// The error and its causes on one line, paths relative to the root.
    message: &'a str,
}

/// An error ready to answer with: its message has the root taken out of its paths.
#[derive(Debug, Clone)]
pub struct ApiError {
    status: StatusCode,
    kind: &'static str,
    message: String,
}

impl ApiError {
    /// `error` as the page sees it; `root` (the console's root, with its separator) is taken
    /// out of the paths in the message, which then read as the page names files.
    pub fn new(error: &ConsoleError, root: &str) -> Self {
        let message = message_chain(error).replace(root, "");
        let short: String = message.chars().take(MESSAGE_CHARS).collect();
        let message = if short.len() < message.len() { format!("{short}…") } else { short };
        let kind = error.kind();
        Self { status: status_of(kind), kind: kind.name(), message }
    }

    /// A request without the console's token.
    pub fn unauthorized() -> Self {
        Self {
            status: StatusCode::UNAUTHORIZED,
            kind: "unauthorized",
            message: "this console needs its token: open the address it printed at start".into(),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = ErrorBody { kind: self.kind, message: &self.message };
        (self.status, axum::Json(body)).into_response()
    }
}
