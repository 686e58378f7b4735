//! CMK, the supervisor's pages: operators, the control lock and its heartbeats, every command
//! of the supervisor, the master-arm panel, and the live state (a WebSocket, or one read).
//!
//! Every command carries the operator's token; all but taking the lock and the emergency stop
//! carry the lock's too. The supervisor checks them: the others watch. The emergency stop needs
//! neither: whoever holds the console's token stops the arm, always (an operator's token, when
//! it names one, is recorded with it).
//!
//! A command the loop refuses, or a value out of its documented range, answers 4xx with its
//! kind (the README's "Console errors"); success answers say what was done. The event log
//! keeps the last [`crate::cmk::EVENTS_KEPT`] events: the state carries the newest, and
//! `GET /api/cmk/events?after=SEQ` the rest.
//!
//! An operator lives while a page's WebSocket names it (the page sends `{"operator": TOKEN}`
//! on it) or for the lease after its last request, and leaves with `{"op": "leave"}` (the page
//! sends it as it goes): see [`crate::cmk::Operators`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use axum::Json;
use axum::extract::rejection::QueryRejection;
use axum::extract::ws::{WebSocket, WebSocketUpgrade};
use axum::extract::{Query, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tokio::sync::watch;
use trajeto_control::access::{LockToken, OperatorId, OperatorToken};
use trajeto_control::calibration::{Calibration, CalibrationWizard};
use trajeto_control::selftest::SelfTestOptions;
use trajeto_control::state::{GripperAction, Jog, Mode, Velocity};
use trajeto_control::{ControlError, RecordingSummary, RunItem, RunOptions};
use trajeto_plan::trajectory::Trajectory;

use crate::api::{Body, blocking, same_origin, send};
use crate::cmk::{Cmk, EventLine, GamepadSettings, MasterTarget, velocity_from_axes};
use crate::error::{ApiError, ConsoleError};
use crate::state::App;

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
    /// The operator's number: the state's `holder.id` when this operator holds the lock.
    pub id: OperatorId,
}

/// `POST /api/cmk/operators`: a new operator (each CMK tab is one).
pub async fn join(State(app): State<App>, Body(join): Body<Join>) -> Result<Json<Joined>, ApiError> {
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    let (token, name) = cmk.add_operator(join.name.as_deref()).map_err(|e| app.fail(e))?;
    let id = cmk.operator(&token).map_err(|e| app.fail(e))?;
    Ok(Json(Joined { operator: token.expose().to_string(), name, id }))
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

/// What a command answers: a message for the page (in English: the page words success from
/// the op it sent and the fields here), and what it made.
#[derive(Debug, Default, Serialize)]
pub struct Answer {
    pub message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lock: Option<String>,
    /// Points recorded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
    /// The file written or read, relative to the root.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// What a finished MCAP recording holds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<RecordingSummary>,
}

impl Answer {
    fn say(message: impl Into<String>) -> Self {
        Self { message: message.into(), ..Self::default() }
    }

    fn with_path(self, app: &App, path: &Path) -> Self {
        Self { path: Some(app.shown(path)), ..self }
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
    // The panel is async I/O beside the loop; everything else is the supervisor's.
    if let Some(answer) = panel(cmk, &operator, lock.as_ref(), &request.command).await {
        return answer.map(Json).map_err(|e| app.fail(e));
    }
    let shared = app.clone();
    let answer = blocking(&app, move || {
        let cmk = shared.cmk()?;
        execute(&shared, cmk, &operator, lock, request.command)
    })
    .await?;
    Ok(Json(answer))
}

/// Leaving and the master-arm panel, answered on the server's thread; `None` for the
/// supervisor's commands.
async fn panel(
    cmk: &Cmk,
    operator: &OperatorToken,
    lock: Option<&LockToken>,
    command: &Command,
) -> Option<Result<Answer, ConsoleError>> {
    Some(match command {
        Command::Leave => cmk.leave(operator).map(|()| Answer::say("you left")),
        Command::Master { target } => {
            let held = lock.ok_or(ControlError::NotHolder).and_then(|l| cmk.supervisor().access().check(l));
            match held {
                Ok(_) => cmk.master().move_to(target).await.map(|()| Answer::say("the master moves")),
                Err(e) => Err(e.into()),
            }
        }
        Command::MasterCut { pressed } => cmk
            .master()
            .press_cut(*pressed)
            .await
            .map(|()| Answer::say(if *pressed { "master switch pressed" } else { "master switch released" })),
        _ => return None,
    })
}

/// A supervisor's command, by domain: the lock, motion, runs and tests, recordings, the
/// calibration. All but taking the lock need the lock's token.
fn execute(
    app: &App,
    cmk: &Cmk,
    operator: &OperatorToken,
    lock: Option<LockToken>,
    command: Command,
) -> Result<Answer, ConsoleError> {
    let supervisor = cmk.supervisor();
    if let Command::TakeLock = command {
        let lock = supervisor.access().acquire(operator)?;
        return Ok(Answer { lock: Some(lock.expose().to_string()), ..Answer::say("you hold the control lock") });
    }
    let lock = &lock.ok_or(ControlError::NotHolder)?;
    match command {
        Command::Heartbeat => said(supervisor.access().heartbeat(lock), "heartbeat"),
        Command::ReleaseLock => said(supervisor.access().release(lock), "the control lock is free"),
        Command::SetMode { mode } => said(supervisor.set_mode(lock, mode), format!("mode {}", mode.name())),
        Command::Jog { jog } => said(supervisor.jog(lock, jog), "jogged"),
        Command::Velocity { velocity } => said(supervisor.velocity(lock, velocity), "velocity set"),
        Command::Gamepad { axes, settings } => {
            said(supervisor.velocity(lock, velocity_from_axes(&axes, &settings)?), "velocity set")
        }
        Command::Gripper { action } => said(supervisor.gripper(lock, action), "gripper instructed"),
        Command::Acknowledge => said(supervisor.acknowledge(lock), "stop acknowledged"),
        Command::ResetEmergency => said(supervisor.reset_emergency(lock), "emergency stop reset"),
        Command::Run { tasks, speed_percent } => run(app, cmk, lock, &tasks, speed_percent),
        Command::SelfTest { tolerance_lsb } => self_test(cmk, lock, tolerance_lsb),
        Command::StartRecording { path } => recording::start(app, cmk, lock, &path),
        Command::StopRecording => recording::stop(app, cmk, lock),
        Command::RecordPosition { path } => recording::position(app, cmk, lock, &path),
        Command::RecordPoint { path } => recording::point(app, cmk, lock, &path),
        Command::RecordTrajectory { path, min_change_deg } => {
            recording::trajectory(app, cmk, lock, &path, min_change_deg)
        }
        Command::StopTrajectory => recording::stop_trajectory(cmk, lock),
        Command::CalibrationStart => calibration::start(cmk, lock),
        Command::CalibrationRecord => calibration::record(cmk, lock),
        Command::CalibrationBack => calibration::back(cmk, lock),
        Command::CalibrationCancel => calibration::cancel(cmk, lock),
        Command::CalibrationFinish { path } => calibration::finish(app, cmk, lock, &path),
        Command::CalibrationLoad { path } => calibration::load(app, cmk, lock, &path),
        Command::TakeLock
        | Command::Master { .. }
        | Command::MasterCut { .. }
        | Command::EmergencyStop
        | Command::Leave => Err(ConsoleError::Internal { what: "answered before the supervisor's commands" }),
    }
}

/// A supervisor's command that makes nothing, answered with `message` once done.
fn said(done: Result<(), ControlError>, message: impl Into<String>) -> Result<Answer, ConsoleError> {
    done?;
    Ok(Answer::say(message))
}

/// The tasks in automatic mode, read from the root (or the built-in files).
fn run(app: &App, cmk: &Cmk, lock: &LockToken, tasks: &[TaskItem], speed_percent: f64) -> Result<Answer, ConsoleError> {
    if !(MIN_SPEED_PERCENT..=100.0).contains(&speed_percent) {
        return Err(ConsoleError::BadValue { field: "the speed", value: speed_percent, range: "10 to 100 %" });
    }
    if tasks.is_empty() {
        return Err(ConsoleError::BadValue { field: "the task list", value: 0.0, range: "at least one trajectory" });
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
    cmk.supervisor().run(lock, items, RunOptions { speed_percent })?;
    Ok(Answer::say(format!("running the task list ({n})")))
}

/// The hardware self-test, with the page's tolerance or the default one.
fn self_test(cmk: &Cmk, lock: &LockToken, tolerance_lsb: Option<f64>) -> Result<Answer, ConsoleError> {
    let defaults = SelfTestOptions::default();
    let options = SelfTestOptions { tolerance_lsb: tolerance_lsb.unwrap_or(defaults.tolerance_lsb), ..defaults };
    cmk.supervisor().self_test(lock, options)?;
    cmk.desk().self_test_tolerance_lsb = options.tolerance_lsb;
    Ok(Answer::say("self-test started"))
}

/// The recordings: MCAP, and positions, points and trajectories as `.ref` files.
mod recording {
    use super::*;

    pub fn start(app: &App, cmk: &Cmk, lock: &LockToken, path: &str) -> Result<Answer, ConsoleError> {
        let path = app.output(path, "mcap")?;
        cmk.supervisor().start_recording(lock, &path)?;
        cmk.desk().recording = Some(app.shown(&path));
        Ok(Answer::say(format!("recording into {}", app.shown(&path))).with_path(app, &path))
    }

    pub fn stop(app: &App, cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        let summary = cmk.supervisor().stop_recording(lock)?;
        cmk.desk().recording = None;
        let shown = app.shown(&summary.path);
        let message =
            format!("{shown}: {} states, {} commands, {} faults", summary.states, summary.commands, summary.faults);
        let summary = RecordingSummary { path: PathBuf::from(&shown), ..summary };
        Ok(Answer { path: Some(shown), summary: Some(summary), ..Answer::say(message) })
    }

    pub fn position(app: &App, cmk: &Cmk, lock: &LockToken, path: &str) -> Result<Answer, ConsoleError> {
        let path = app.output(path, "ref")?;
        cmk.supervisor().record_position(lock, &path)?;
        let answer = Answer::say(format!("position saved in {}", app.shown(&path))).with_path(app, &path);
        Ok(Answer { points: Some(1), ..answer })
    }

    pub fn point(app: &App, cmk: &Cmk, lock: &LockToken, path: &str) -> Result<Answer, ConsoleError> {
        let path = app.output(path, "ref")?;
        let n = cmk.supervisor().record_point(lock, &path)?;
        let answer = Answer::say(format!("{n} points in {}", app.shown(&path))).with_path(app, &path);
        Ok(Answer { points: Some(n), ..answer })
    }

    pub fn trajectory(
        app: &App,
        cmk: &Cmk,
        lock: &LockToken,
        path: &str,
        min_change_deg: f64,
    ) -> Result<Answer, ConsoleError> {
        let path = app.output(path, "ref")?;
        cmk.supervisor().record_trajectory(lock, &path, min_change_deg)?;
        cmk.desk().trajectory_recording = Some(app.shown(&path));
        Ok(Answer::say(format!("recording the trajectory into {}", app.shown(&path))).with_path(app, &path))
    }

    pub fn stop_trajectory(cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        let n = cmk.supervisor().stop_trajectory(lock)?;
        let path = cmk.desk().trajectory_recording.take().unwrap_or_default();
        Ok(Answer { points: Some(n), path: Some(path.clone()), ..Answer::say(format!("{n} points in {path}")) })
    }
}

/// The guided calibration (the console keeps the wizard), and calibrations saved and loaded.
mod calibration {
    use super::*;

    /// A calibration step averages this many samples (one holds a count or two of noise).
    const SAMPLES: usize = 25;

    pub fn start(cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        cmk.supervisor().access().check(lock)?;
        let mut desk = cmk.desk();
        desk.wizard = Some(CalibrationWizard::new(cmk.robot(), desk.calibration));
        Ok(Answer::say("calibration started"))
    }

    pub fn record(cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        cmk.supervisor().access().check(lock)?;
        let volts = cmk.supervisor().mean_analog_in(SAMPLES).ok_or(ControlError::NotRunning)?;
        cmk.desk().wizard.as_mut().ok_or(ConsoleError::NoWizard)?.record(&volts)?;
        Ok(Answer::say("recorded"))
    }

    pub fn back(cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        cmk.supervisor().access().check(lock)?;
        cmk.desk().wizard.as_mut().ok_or(ConsoleError::NoWizard)?.back();
        Ok(Answer::say("back one step"))
    }

    pub fn cancel(cmk: &Cmk, lock: &LockToken) -> Result<Answer, ConsoleError> {
        cmk.supervisor().access().check(lock)?;
        cmk.desk().wizard = None;
        Ok(Answer::say("calibration cancelled"))
    }

    /// Computes the calibration, saves it as JSON and puts it in force.
    pub fn finish(app: &App, cmk: &Cmk, lock: &LockToken, path: &str) -> Result<Answer, ConsoleError> {
        let path = app.output(path, "json")?;
        let calibration = cmk.desk().wizard.as_ref().ok_or(ConsoleError::NoWizard)?.finish()?;
        calibration.save(&path)?;
        put_in_force(app, cmk, lock, calibration, &path)?;
        cmk.desk().wizard = None;
        Ok(Answer::say(format!("calibration saved in {} and in force", app.shown(&path))).with_path(app, &path))
    }

    /// Loads a saved calibration and puts it in force.
    pub fn load(app: &App, cmk: &Cmk, lock: &LockToken, path: &str) -> Result<Answer, ConsoleError> {
        let path = app.resolve(path)?;
        let calibration = Calibration::load_from(app.source().as_ref(), &path)?;
        put_in_force(app, cmk, lock, calibration, &path)?;
        Ok(Answer::say(format!("calibration from {} in force", app.shown(&path))).with_path(app, &path))
    }

    fn put_in_force(
        app: &App,
        cmk: &Cmk,
        lock: &LockToken,
        calibration: Calibration,
        path: &Path,
    ) -> Result<(), ConsoleError> {
        cmk.supervisor().set_calibration(lock, calibration)?;
        let mut desk = cmk.desk();
        desk.calibration = calibration;
        desk.calibration_file = Some(app.shown(path));
        Ok(())
    }
}

/// Slowest run speed, % of the timed speed: slower looks like a stuck arm.
const MIN_SPEED_PERCENT: f64 = 10.0;

/// `GET /api/cmk/state`: the latest state, once.
pub async fn state(State(app): State<App>) -> Result<Response, ApiError> {
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    let text = cmk.subscribe().borrow().clone();
    let mut response = text.to_string().into_response();
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
    Ok(response)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventsAfter {
    /// Events numbered after this one (0: every kept event).
    #[serde(default)]
    pub after: u64,
}

#[derive(Debug, Serialize)]
pub struct Events {
    /// Oldest first.
    pub events: Vec<EventLine>,
}

/// `GET /api/cmk/events?after=SEQ`: the kept events numbered after `SEQ` (a page's backlog,
/// or the ones it missed between two states).
pub async fn events(
    State(app): State<App>,
    query: Result<Query<EventsAfter>, QueryRejection>,
) -> Result<Json<Events>, ApiError> {
    let Query(query) = query.map_err(|e| app.fail(ConsoleError::BadJson { detail: e.body_text() }))?;
    let cmk = app.cmk().map_err(|e| app.fail(e))?;
    Ok(Json(Events { events: cmk.desk().events_after(query.after) }))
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
