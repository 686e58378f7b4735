//! CMK, the supervisor's pages: operators, the control lock and its heartbeats, every command
//! of the supervisor, the master-arm panel, and the live state (a WebSocket, or one read).
//!
//! Every command carries the operator's token; all but taking the lock and the emergency stop
//! carry the lock's too. The supervisor checks them: the others watch. The emergency stop needs
//! neither: whoever holds the console's token stops the arm, always (an operator's token, when
//! it names one, is recorded with it).
//!
//! An operator lives while a page's WebSocket names it (the page sends `{"operator": TOKEN}`
//! on it) or for the lease after its last request, and leaves with `{"op": "leave"}` (the page
//! sends it as it goes): see [`crate::cmk::Operators`].

use std::path::PathBuf;
use std::sync::Arc;

use axum::Json;
use axum::extract::State;
use axum::extract::ws::{WebSocket, WebSocketUpgrade};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tokio::sync::watch;
use trajeto_control::access::{LockToken, OperatorId, OperatorToken};
use trajeto_control::calibration::{Calibration, CalibrationWizard};
use trajeto_control::selftest::SelfTestOptions;
use trajeto_control::state::{GripperAction, Jog, Mode, Velocity};
use trajeto_control::{ControlError, RunItem, RunOptions};
use trajeto_plan::trajectory::Trajectory;

use crate::api::{Body, blocking, same_origin, send};
use crate::cmk::{Cmk, GamepadSettings, MasterTarget, velocity_from_axes};
use crate::error::{ApiError, ConsoleError};
use crate::state::App;

/// A calibration step averages this many samples (one holds a count or two of noise).
const CALIBRATION_SAMPLES: usize = 25;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Join {
    /// Shown to the other operators; none: "operador N".
    #[serde(default)]
    pub name: Option<String>,
}

#[derive(Debug, Serialize)]
pub struct Joined {
    pub operator: String,
    pub name: String,
}

/// `POST /api/cmk/operators`: a new operator (each CMK tab is one).
pub async fn join(State(app): State<App>, Body(join): Body<Join>) -> Result<Json<Joined>, ApiError> {
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    let (token, name) = cmk.add_operator(join.name.as_deref()).map_err(|e| app.fail(e))?;
    Ok(Json(Joined { operator: token.expose().to_string(), name }))
}

/// One trajectory of an automatic run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskItem {
    /// A `.ref` in the root.
    pub path: String,
    /// The gripper instruction after it.
    #[serde(default)]
    pub gripper: Option<GripperAction>,
}

fn default_speed() -> f64 {
    RunOptions::default().speed_percent
}

fn default_change() -> f64 {
    0.5
}

/// What an operator asks for.
#[derive(Debug, Deserialize)]
#[serde(tag = "op", rename_all = "snake_case")]
pub enum Command {
    /// Takes the control lock (free, lapsed or already this operator's); answers its token.
    TakeLock,
    Heartbeat,
    ReleaseLock,
    /// Idle, master-slave, keyboard, space mouse or animation (automatic: `run`; self-test:
    /// `self_test`).
    SetMode {
        mode: Mode,
    },
    Jog {
        jog: Jog,
    },
    Velocity {
        velocity: Velocity,
    },
    /// A gamepad's sticks as the browser reads them, as a space mouse's velocity.
    Gamepad {
        axes: Vec<f64>,
        #[serde(default)]
        settings: GamepadSettings,
    },
    Gripper {
        action: GripperAction,
    },
    /// The tasks in automatic mode, one after the other.
    Run {
        tasks: Vec<TaskItem>,
        #[serde(default = "default_speed")]
        speed_percent: f64,
    },
    SelfTest {
        #[serde(default)]
        tolerance_lsb: Option<f64>,
    },
    StartRecording {
        path: String,
    },
    StopRecording,
    RecordPosition {
        path: String,
    },
    RecordPoint {
        path: String,
    },
    RecordTrajectory {
        path: String,
        #[serde(default = "default_change")]
        min_change_deg: f64,
    },
    StopTrajectory,
    Acknowledge,
    ResetEmergency,
    /// Anyone with the console's token: operator or not, lock or not.
    EmergencyStop,
    /// The operator's page goes: forgotten now, with a lock they held.
    Leave,
    CalibrationStart,
    /// Records the wizard's current step from the A/D voltages.
    CalibrationRecord,
    CalibrationBack,
    CalibrationCancel,
    /// Computes the calibration, saves it as JSON and puts it in force.
    CalibrationFinish {
        path: String,
    },
    /// Loads a saved calibration and puts it in force.
    CalibrationLoad {
        path: String,
    },
    /// Moves the virtual master arm.
    Master {
        target: MasterTarget,
    },
    /// The virtual master's pressure-cut switch (an emergency stop when pressed).
    MasterCut {
        pressed: bool,
    },
}

/// A command with the operator's credentials (none needed for the emergency stop).
#[derive(Debug, Deserialize)]
pub struct Request {
    #[serde(default)]
    pub operator: Option<String>,
    #[serde(default)]
    pub lock: Option<String>,
    #[serde(flatten)]
    pub command: Command,
}

/// What a command answers: a message for the page, and what it made.
#[derive(Debug, Default, Serialize)]
pub struct Answer {
    pub message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lock: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
}

impl Answer {
    fn say(message: impl Into<String>) -> Self {
        Self { message: message.into(), ..Self::default() }
    }
}

/// `POST /api/cmk/command`.
pub async fn command(State(app): State<App>, Body(request): Body<Request>) -> Result<Json<Answer>, ApiError> {
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    let operator = request.operator.as_deref().map(OperatorToken::from_text);
    if let Command::EmergencyStop = request.command {
        // Before any check that could refuse it, and on this thread: an atomic store.
        cmk.supervisor().emergency_stop(operator.as_ref());
        return Ok(Json(Answer::say("emergency stop")));
    }
    let operator = operator.ok_or_else(|| app.fail(ControlError::NotAuthenticated.into()))?;
    cmk.operator(&operator).map_err(|e| app.fail(e))?;
    let lock = request.lock.as_deref().map(LockToken::from_text);
    let access = cmk.supervisor().access();
    // The panel is async I/O beside the loop; everything else is the supervisor's.
    match &request.command {
        Command::Leave => {
            cmk.leave(&operator).map_err(|e| app.fail(e))?;
            return Ok(Json(Answer::say("you left")));
        }
        Command::Master { target } => {
            let held = lock.as_ref().ok_or(ControlError::NotHolder).and_then(|l| access.check(l));
            held.map_err(|e| app.fail(e.into()))?;
            cmk.master().move_to(target).await.map_err(|e| app.fail(e))?;
            return Ok(Json(Answer::say("the master moves")));
        }
        Command::MasterCut { pressed } => {
            cmk.master().press_cut(*pressed).await.map_err(|e| app.fail(e))?;
            return Ok(Json(Answer::say(if *pressed { "master switch pressed" } else { "master switch released" })));
        }
        _ => {}
    }
    let shared = app.clone();
    let answer = blocking(&app, move || {
        let cmk = shared.cmk()?;
        execute(&shared, cmk, &operator, lock, request.command)
    })
    .await?;
    Ok(Json(answer))
}

/// A path from the page inside the root, with the extension its file must have.
fn output(app: &App, path: &str, extension: &str) -> Result<PathBuf, ConsoleError> {
    let resolved = app.resolve(path)?;
    if !resolved.extension().is_some_and(|e| e.eq_ignore_ascii_case(extension)) {
        return Err(ConsoleError::bad_request(format!("this file must be a .{extension}")));
    }
    Ok(resolved)
}

fn execute(
    app: &App,
    cmk: &Cmk,
    operator: &OperatorToken,
    lock: Option<LockToken>,
    command: Command,
) -> Result<Answer, ConsoleError> {
    let supervisor = cmk.supervisor();
    let access = supervisor.access();
    let held = || lock.clone().ok_or(ControlError::NotHolder);
    Ok(match command {
        Command::TakeLock => {
            let lock = access.acquire(operator)?;
            Answer { lock: Some(lock.expose().to_string()), ..Answer::say("you hold the control lock") }
        }
        Command::Heartbeat => {
            access.heartbeat(&held()?)?;
            Answer::default()
        }
        Command::ReleaseLock => {
            access.release(&held()?)?;
            Answer::say("the control lock is free")
        }
        Command::SetMode { mode } => {
            supervisor.set_mode(&held()?, mode)?;
            Answer::default()
        }
        Command::Jog { jog } => {
            supervisor.jog(&held()?, jog)?;
            Answer::default()
        }
        Command::Velocity { velocity } => {
            supervisor.velocity(&held()?, velocity)?;
            Answer::default()
        }
        Command::Gamepad { axes, settings } => {
            supervisor.velocity(&held()?, velocity_from_axes(&axes, &settings)?)?;
            Answer::default()
        }
        Command::Gripper { action } => {
            supervisor.gripper(&held()?, action)?;
            Answer::default()
        }
        Command::Run { tasks, speed_percent } => {
            let lock = held()?;
            if tasks.is_empty() {
                return Err(ConsoleError::bad_request("the task list is empty"));
            }
            let items = tasks
                .iter()
                .map(|task| {
                    let path = app.resolve(&task.path)?;
                    let trajectory = Trajectory::read_ref_from(app.source().as_ref(), &path)?;
                    Ok(RunItem::new(app.shown(&path), &trajectory, task.gripper))
                })
                .collect::<Result<Vec<_>, ConsoleError>>()?;
            let n = items.len();
            supervisor.run(&lock, items, RunOptions { speed_percent })?;
            Answer::say(format!("running the task list ({n})"))
        }
        Command::SelfTest { tolerance_lsb } => {
            let options = SelfTestOptions {
                tolerance_lsb: tolerance_lsb.unwrap_or(SelfTestOptions::default().tolerance_lsb),
                ..SelfTestOptions::default()
            };
            if !(options.tolerance_lsb.is_finite() && options.tolerance_lsb > 0.0) {
                return Err(ConsoleError::bad_request("the tolerance must be above 0 counts"));
            }
            supervisor.self_test(&held()?, options)?;
            cmk.desk().self_test_tolerance_lsb = options.tolerance_lsb;
            Answer::say("self-test started")
        }
        Command::StartRecording { path } => {
            let path = output(app, &path, "mcap")?;
            supervisor.start_recording(&held()?, &path)?;
            cmk.desk().recording = Some(app.shown(&path));
            Answer::say(format!("recording into {}", app.shown(&path)))
        }
        Command::StopRecording => {
            let summary = supervisor.stop_recording(&held()?)?;
            cmk.desk().recording = None;
            let message = format!(
                "{}: {} states, {} commands, {} faults",
                app.shown(&summary.path),
                summary.states,
                summary.commands,
                summary.faults
            );
            Answer::say(message)
        }
        Command::RecordPosition { path } => {
            let path = output(app, &path, "ref")?;
            supervisor.record_position(&held()?, &path)?;
            Answer { points: Some(1), ..Answer::say(format!("position saved in {}", app.shown(&path))) }
        }
        Command::RecordPoint { path } => {
            let path = output(app, &path, "ref")?;
            let n = supervisor.record_point(&held()?, &path)?;
            Answer { points: Some(n), ..Answer::say(format!("{n} points in {}", app.shown(&path))) }
        }
        Command::RecordTrajectory { path, min_change_deg } => {
            let path = output(app, &path, "ref")?;
            supervisor.record_trajectory(&held()?, &path, min_change_deg)?;
            cmk.desk().trajectory_recording = Some(app.shown(&path));
            Answer::say(format!("recording the trajectory into {}", app.shown(&path)))
        }
        Command::StopTrajectory => {
            let n = supervisor.stop_trajectory(&held()?)?;
            let path = cmk.desk().trajectory_recording.take().unwrap_or_default();
            Answer { points: Some(n), ..Answer::say(format!("{n} points in {path}")) }
        }
        Command::Acknowledge => {
            supervisor.acknowledge(&held()?)?;
            Answer::default()
        }
        Command::ResetEmergency => {
            supervisor.reset_emergency(&held()?)?;
            Answer::default()
        }
        Command::CalibrationStart => {
            access.check(&held()?)?;
            let mut desk = cmk.desk();
            desk.wizard = Some(CalibrationWizard::new(cmk.robot(), desk.calibration));
            Answer::say("calibration started")
        }
        Command::CalibrationRecord => {
            access.check(&held()?)?;
            let volts = supervisor.mean_analog_in(CALIBRATION_SAMPLES).ok_or(ControlError::NotRunning)?;
            let mut desk = cmk.desk();
            desk.wizard.as_mut().ok_or_else(no_wizard)?.record(&volts)?;
            Answer::say("recorded")
        }
        Command::CalibrationBack => {
            access.check(&held()?)?;
            cmk.desk().wizard.as_mut().ok_or_else(no_wizard)?.back();
            Answer::default()
        }
        Command::CalibrationCancel => {
            access.check(&held()?)?;
            cmk.desk().wizard = None;
            Answer::say("calibration cancelled")
        }
        Command::CalibrationFinish { path } => {
            let lock = held()?;
            let path = output(app, &path, "json")?;
            let calibration = cmk.desk().wizard.as_ref().ok_or_else(no_wizard)?.finish()?;
            calibration.save(&path)?;
            put_in_force(app, cmk, &lock, calibration, &path)?;
            cmk.desk().wizard = None;
            Answer::say(format!("calibration saved in {} and in force", app.shown(&path)))
        }
        Command::CalibrationLoad { path } => {
            let lock = held()?;
            let path = app.resolve(&path)?;
            let calibration = Calibration::load_from(app.source().as_ref(), &path)?;
            put_in_force(app, cmk, &lock, calibration, &path)?;
            Answer::say(format!("calibration from {} in force", app.shown(&path)))
        }
        Command::Master { .. } | Command::MasterCut { .. } | Command::EmergencyStop | Command::Leave => {
            return Err(ConsoleError::Internal { what: "answered before the supervisor's commands" });
        }
    })
}

fn no_wizard() -> ConsoleError {
    ConsoleError::bad_request("start the calibration first")
}

fn put_in_force(
    app: &App,
    cmk: &Cmk,
    lock: &LockToken,
    calibration: Calibration,
    path: &std::path::Path,
) -> Result<(), ConsoleError> {
    cmk.supervisor().set_calibration(lock, calibration)?;
    let mut desk = cmk.desk();
    desk.calibration = calibration;
    desk.calibration_file = Some(app.shown(path));
    Ok(())
}

/// `GET /api/cmk/state`: the latest state, once.
pub async fn state(State(app): State<App>) -> Result<Response, ApiError> {
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    let text = cmk.subscribe().borrow().clone();
    let mut response = text.to_string().into_response();
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
    Ok(response)
}

/// `GET /api/cmk/ws`: the state as it changes (at most 20 a second). The page's own origin
/// only.
pub async fn socket(
    State(app): State<App>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    if !same_origin(&headers) {
        return Err(app.fail(ConsoleError::CrossOrigin));
    }
    let state = app.cmk().map_err(|e| app.fail(e))?.subscribe();
    Ok(upgrade.on_upgrade(move |socket| serve_socket(app, state, socket)))
}

/// What a page says on its WebSocket: the operator it is.
#[derive(Debug, Deserialize)]
struct Hello {
    operator: String,
}

/// The operator a page's socket names, detached when the socket goes.
struct Attached {
    app: App,
    id: Option<OperatorId>,
}

impl Attached {
    /// Names `text`'s operator instead of the one before (a page registered again).
    fn hello(&mut self, text: &str) {
        let Ok(hello) = serde_json::from_str::<Hello>(text) else { return };
        self.release();
        self.id = self.app.cmk().ok().and_then(|cmk| cmk.attach(&OperatorToken::from_text(&hello.operator)));
    }

    fn release(&mut self) {
        if let (Some(id), Ok(cmk)) = (self.id.take(), self.app.cmk()) {
            cmk.detach(id);
        }
    }
}

impl Drop for Attached {
    fn drop(&mut self) {
        self.release();
    }
}

/// Sends each state until the page leaves or the feed stops; the operator the page names
/// lives meanwhile.
async fn serve_socket(app: App, mut state: watch::Receiver<Arc<str>>, mut socket: WebSocket) {
    use axum::extract::ws::Message;
    let mut attached = Attached { app, id: None };
    loop {
        let text = state.borrow_and_update().clone();
        if !send(&mut socket, &text).await {
            return;
        }
        loop {
            tokio::select! {
                changed = state.changed() => match changed {
                    Ok(()) => break,
                    Err(_) => return,
                },
                incoming = socket.recv() => match incoming {
                    Some(Ok(Message::Close(_)) | Err(_)) | None => return,
                    Some(Ok(Message::Text(text))) => attached.hello(text.as_str()),
                    Some(Ok(_)) => {}
                },
            }
        }
    }
}
