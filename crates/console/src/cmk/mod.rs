//! The supervisor behind the CMK pages: a [`Supervisor`] on the configured I/O (an in-process
//! virtual rig reached over loopback Modbus TCP, or a device's address) guarding the Kraft in
//! its cell ([`guard_cell`]), the operators the pages register ([`Operators`]), what the
//! console keeps beside the loop (the calibration wizard, the last
//! self-test and run, the recordings under way), and the feed that turns the loop's snapshots
//! and events into the pages' state.
//!
//! It belongs to the console's state; [`Cmk::shutdown`] (or dropping it) stops the feed, then
//! the loop (whose last write drops every line), then the rig.

mod feed;
mod gamepad;
mod master;
mod operators;

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use tokio::sync::watch;
use trajeto_app::Project;
use trajeto_control::access::{AccessControl, OperatorId, OperatorToken};
use trajeto_control::calibration::{Calibration, CalibrationWizard};
use trajeto_control::rig::{Rig, RigConfig};
use trajeto_control::selftest::SelfTestReport;
use trajeto_control::state::RunSummary;
use trajeto_control::{Connection, ControlError, Supervisor};
use trajeto_io::Source;
use trajeto_kin::Robot;
use trajeto_scene::Cell;

pub use gamepad::{GamepadSettings, velocity_from_axes};
pub use master::{MasterPanel, MasterTarget};
pub use operators::Operators;

use crate::config::{CmkConfig, IoLink};
use crate::error::ConsoleError;
use trajeto_control::mutex::lock;

/// The supervisor drives the Kraft: the arm the CMK was built for.
const ROBOT: &str = "kraft";

/// Longest an operator's name may be, characters.
const MAX_NAME_CHARS: usize = 40;

/// Events kept for the pages (`GET /api/cmk/events`), newest last.
pub const EVENTS_KEPT: usize = 1000;

/// One line of the pages' event list.
#[derive(Debug, Clone, serde::Serialize)]
pub struct EventLine {
    /// 1 for the first event of the run, one more for each next.
    pub seq: u64,
    /// Since the controller started, s.
    pub time_s: f64,
    /// `mode_changed`, `stopped`, `stop_cleared`, `refused`, `run_finished`,
    /// `self_test_finished`, `unreachable` or `channel_fault` (README, "CMK events").
    pub kind: &'static str,
    pub params: serde_json::Value,
    /// In English.
    pub text: String,
    /// A stop, or a refusal: the page shows it in red.
    pub alarm: bool,
}

/// What the console keeps beside the loop, for the pages to show.
#[derive(Debug)]
pub struct Desk {
    pub events: VecDeque<EventLine>,
    /// The number of the newest event (0 before the first).
    pub events_last_seq: u64,
    pub self_test: Option<SelfTestReport>,
    /// The tolerance the last self-test was run with, A/D counts.
    pub self_test_tolerance_lsb: f64,
    pub run: Option<RunSummary>,
    /// The MCAP recording under way, relative to the root.
    pub recording: Option<String>,
    /// The "record trajectory" under way, relative to the root.
    pub trajectory_recording: Option<String>,
    pub wizard: Option<CalibrationWizard>,
    /// The calibration the loop runs with, and the file it came from (relative to the root).
    pub calibration: Calibration,
    pub calibration_file: Option<String>,
    /// Whether the device answers the rig's master-arm registers (unknown until probed).
    pub master_panel: Option<bool>,
    pub operators: Operators,
}

impl Desk {
    /// Keeps `line` (numbered next), forgetting the oldest beyond [`EVENTS_KEPT`].
    pub fn note(&mut self, mut line: EventLine) {
        if self.events.len() == EVENTS_KEPT {
            self.events.pop_front();
        }
        self.events_last_seq += 1;
        line.seq = self.events_last_seq;
        self.events.push_back(line);
    }

    /// The kept events numbered after `after`, oldest first.
    pub fn events_after(&self, after: u64) -> Vec<EventLine> {
        self.events.iter().filter(|e| e.seq > after).cloned().collect()
    }
}

/// The supervisor, its I/O and what the pages share.
#[derive(Debug)]
pub struct Cmk {
    supervisor: Arc<Supervisor>,
    robot: Robot,
    /// The in-process rig, when the I/O is one; stopped after the loop.
    rig: Mutex<Option<Rig>>,
    io_name: String,
    master: MasterPanel,
    desk: Arc<Mutex<Desk>>,
    /// The latest state; the feed holds the sender, so a stopped feed closes every page's
    /// stream.
    state: watch::Receiver<Arc<str>>,
    feed: Mutex<Option<feed::Feed>>,
}

impl Cmk {
    /// Starts the rig (for [`IoLink::VirtualRig`]), connects the Modbus driver, starts the
    /// loop (idle, pressure off) guarding against `cell` (see [`guard_cell`]) and the feed.
    /// `source` is the console's bounded disk.
    pub fn start(config: &CmkConfig, source: Arc<dyn Source>, cell: GuardCell) -> Result<Self, ConsoleError> {
        let robot = Robot::builtin(ROBOT).map_err(ControlError::from)?;
        let (rig, io, io_name) = match config.io {
            IoLink::VirtualRig => {
                let loopback = SocketAddr::from(([127, 0, 0, 1], 0));
                let rig = Rig::start(loopback, &robot, RigConfig::for_robot(&robot), None)?;
                let address = rig.address();
                (Some(rig), address, format!("virtual rig at modbus://{address}"))
            }
            IoLink::Modbus(address) => (None, address, format!("modbus://{address}")),
        };
        let project = Project::new(source, ROBOT, robot.clone(), cell.cell);
        let mut connection = Connection::new(io, config.request_timeout, project, config.rate_hz);
        connection.config.realtime = config.realtime;
        connection.config.recording.ros = config.ros;
        connection.config.spin_us = config.spin_us;
        let board = connection.board()?;
        let access = AccessControl::new(config.heartbeat_timeout);
        let calibration = connection.config.calibration;
        let supervisor = Arc::new(Supervisor::start(connection.project, Box::new(board), connection.config, access)?);
        // Ready for a mode before the pages come (or stopped, and the pages say why).
        supervisor.wait_ready(Duration::from_secs(5)).ok_or(ControlError::NotRunning)?;
        let desk = Arc::new(Mutex::new(Desk {
            events: VecDeque::with_capacity(EVENTS_KEPT),
            events_last_seq: 0,
            self_test: None,
            self_test_tolerance_lsb: 0.0,
            run: None,
            recording: None,
            trajectory_recording: None,
            wizard: None,
            calibration,
            calibration_file: None,
            master_panel: None,
            operators: Operators::new(config.max_operators, config.operator_lease),
        }));
        let names = feed::Names { io: io_name.clone(), cell: cell.name };
        let (state, feed) = feed::start(supervisor.clone(), desk.clone(), names)?;
        let master = MasterPanel::new(io, config.request_timeout, limits_deg(&robot));
        Ok(Self { supervisor, robot, rig: Mutex::new(rig), io_name, master, desk, state, feed: Mutex::new(Some(feed)) })
    }

    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The I/O as the pages name it.
    pub fn io_name(&self) -> &str {
        &self.io_name
    }

    pub fn desk(&self) -> MutexGuard<'_, Desk> {
        lock(&self.desk)
    }

    pub fn master(&self) -> &MasterPanel {
        &self.master
    }

    /// The pages' state: the latest now, each next one as it comes.
    pub fn subscribe(&self) -> watch::Receiver<Arc<str>> {
        self.state.clone()
    }

    /// Asks the device whether it answers the master-arm registers, for the page to offer
    /// the panel or not.
    pub async fn probe_master(&self) {
        let answers = self.master.probe().await;
        self.desk().master_panel = Some(answers);
    }

    /// Registers an operator: `name`, or "operador N".
    pub fn add_operator(&self, name: Option<&str>) -> Result<(OperatorToken, String), ConsoleError> {
        let mut desk = self.desk();
        let name = match name.map(str::trim).filter(|n| !n.is_empty()) {
            Some(n) if n.chars().count() > MAX_NAME_CHARS || n.chars().any(char::is_control) => {
                return Err(ConsoleError::BadName { max: MAX_NAME_CHARS });
            }
            Some(n) => n.to_string(),
            None => format!("operador {}", desk.operators.next_number()),
        };
        let token = desk.operators.add(self.supervisor.access(), &name)?;
        Ok((token, name))
    }

    /// The registered operator `token` names (its lease renewed), or refused.
    pub fn operator(&self, token: &OperatorToken) -> Result<OperatorId, ConsoleError> {
        let id = self.supervisor.access().authenticate(token)?;
        self.desk().operators.seen(id);
        Ok(id)
    }

    /// A page's WebSocket names `token`'s operator: it lives while the socket is open.
    pub fn attach(&self, token: &OperatorToken) -> Option<OperatorId> {
        let id = self.supervisor.access().authenticate(token).ok()?;
        self.desk().operators.attach(id).then_some(id)
    }

    /// A WebSocket [`attach`](Self::attach)ed to `id` closed.
    pub fn detach(&self, id: OperatorId) {
        self.desk().operators.detach(id);
    }

    /// The operator leaves: forgotten now, with a lock they held.
    pub fn leave(&self, token: &OperatorToken) -> Result<(), ConsoleError> {
        let id = self.supervisor.access().authenticate(token)?;
        self.desk().operators.remove(self.supervisor.access(), id);
        Ok(())
    }

    /// Stops the feed, the loop (its last write drops every line) and the rig; idempotent.
    pub fn shutdown(&self) {
        if let Some(feed) = lock(&self.feed).take() {
            feed.stop();
        }
        self.supervisor.shutdown();
        if let Some(rig) = lock(&self.rig).take() {
            rig.stop();
        }
    }
}

impl Drop for Cmk {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// `robot`'s joint limits, deg.
pub fn limits_deg(robot: &Robot) -> [[f64; 2]; trajeto_kin::DOF] {
    robot.joints().each_ref().map(|j| [j.min_rad, j.max_rad].map(f64::to_degrees))
}

/// The cell the supervisor's collision guard checks against, and its name for the pages.
#[derive(Debug, Clone)]
pub struct GuardCell {
    pub cell: Cell,
    pub name: String,
}

/// The console's `cell` (a file inside the root) when it is a Kraft cell (its robot is the
/// Kraft); otherwise (none, or another robot's cell) the built-in Kraft cell
/// ([`trajeto_app::kraft_cell`]). `shown` names a file as the pages do.
pub fn guard_cell(
    source: &dyn Source,
    cell: Option<&Path>,
    shown: impl Fn(&Path) -> String,
) -> Result<GuardCell, ConsoleError> {
    if let Some(path) = cell {
        let loaded = Cell::load_from(source, path)?;
        if loaded.robot_from(source)?.name() == ROBOT {
            return Ok(GuardCell { cell: loaded, name: shown(path) });
        }
    }
    let cell = trajeto_app::kraft_cell()?;
    Ok(GuardCell { cell, name: format!("{} (built in)", trajeto_app::KRAFT_CELL) })
}
