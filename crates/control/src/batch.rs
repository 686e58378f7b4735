//! One-shot sessions for a command line: connect to a device, take the control lock as the only
//! operator, do one thing (run trajectories, the self-test), heartbeat while waiting, disconnect.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::Serialize;
use trajeto_app::Project;

use crate::access::{AccessControl, LockToken};
use crate::io::{ModbusBoard, ModbusOptions};
use crate::modes::{RunItem, RunOptions};
use crate::selftest::{SelfTestOptions, SelfTestReport};
use crate::state::{Event, Lifecycle, Mode, RunEnd, RunSummary, TimedEvent};
use crate::{ControlError, ControllerConfig, Supervisor};

/// How often a one-shot session sends its heartbeat.
const HEARTBEAT: Duration = Duration::from_millis(100);

/// The device, the robot in its cell, and the controller's settings.
#[derive(Debug, Clone)]
pub struct Connection {
    pub io: SocketAddr,
    pub options: ModbusOptions,
    pub project: Project,
    pub config: ControllerConfig,
}

impl Connection {
    /// The device at `io` with the link budget `budget`, for `project`'s robot with the default
    /// settings at `rate_hz`. The budget is the longest the arm moves on a stale sample: the
    /// safety layer's sample age limit, and the longest the client waits for one answer before
    /// it starts the connection over. The loop waits for a sample at most 35 % of its period,
    /// and as long again for its write (the rest is the cycle's own work); a later answer is
    /// the next cycle's.
    pub fn new(io: SocketAddr, budget: Duration, project: Project, rate_hz: f64) -> Self {
        let mut config = ControllerConfig { rate_hz, ..ControllerConfig::for_robot(project.robot()) };
        config.safety.max_sample_age_ms = budget.as_secs_f64() * 1e3;
        let cycle_wait = Duration::from_secs_f64(0.35 / rate_hz.max(1.0)).min(budget);
        let options = ModbusOptions { request_timeout: budget, cycle_wait, ..ModbusOptions::default() };
        Self { io, options, project, config }
    }

    /// Connects to the device, the client's thread at the loop's priority (the loop waits on
    /// it: a client starved by what the loop outranks would starve the loop).
    pub fn board(&self) -> Result<ModbusBoard, ControlError> {
        let priority = self.config.realtime.priority.filter(|&p| p > 0);
        ModbusBoard::connect(self.io, ModbusOptions { priority, ..self.options })
    }
}

/// A run as a command line reports it: its summary, and the loop's lifecycle from the
/// connection to the run's end.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    pub summary: RunSummary,
    pub lifecycle: Vec<LifecycleStep>,
}

/// A change of the loop's lifecycle, at `time_s` on the loop's clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LifecycleStep {
    pub time_s: f64,
    pub from: Lifecycle,
    pub to: Lifecycle,
}

impl LifecycleStep {
    fn of(event: &TimedEvent) -> Option<Self> {
        match event.event {
            Event::Lifecycle { from, to } => Some(Self { time_s: event.time_s, from, to }),
            _ => None,
        }
    }
}

/// A supervisor whose only operator holds the lock.
struct Alone {
    supervisor: Supervisor,
    lock: LockToken,
}

impl Alone {
    fn open(connection: Connection) -> Result<Self, ControlError> {
        let board = connection.board()?;
        let access = AccessControl::new(Duration::from_secs(1));
        let operator = access.add_operator("command line")?;
        let lock = access.acquire(&operator)?;
        let supervisor = Supervisor::start(connection.project, Box::new(board), connection.config, access)?;
        supervisor.wait_ready(Duration::from_secs(5)).ok_or(ControlError::NotRunning)?;
        Ok(Self { supervisor, lock })
    }

    /// Waits (heartbeating) for the first event `pick` takes, at most `timeout`; the lifecycle's
    /// changes meanwhile go into `lifecycle`.
    fn wait_for<T>(
        &self,
        timeout: Duration,
        lifecycle: &mut Vec<LifecycleStep>,
        mut pick: impl FnMut(&Event) -> Option<T>,
    ) -> Result<T, ControlError> {
        let deadline = Instant::now() + timeout;
        while Instant::now() < deadline {
            self.supervisor.access().heartbeat(&self.lock)?;
            let Some(event) = self.supervisor.next_event(HEARTBEAT) else { continue };
            lifecycle.extend(LifecycleStep::of(&event));
            if let Some(found) = pick(&event.event) {
                return Ok(found);
            }
        }
        Err(ControlError::NotRunning)
    }

    /// The lifecycle's changes still queued once the loop has finished the cycle it is in (a
    /// stop changes it in the cycle that ends the run, after the run's event).
    fn lifecycle_after(&self, lifecycle: &mut Vec<LifecycleStep>) {
        let newest = self.supervisor.snapshot().map_or(0, |s| s.cycle);
        self.supervisor.wait_until(HEARTBEAT, |s| s.cycle > newest);
        while let Some(event) = self.supervisor.next_event(Duration::ZERO) {
            lifecycle.extend(LifecycleStep::of(&event));
        }
    }
}

/// Sends `items` in automatic mode and waits for the end of the run (recording it into
/// `record` if given). A run the loop refuses ends as stopped, with the refusal's reason.
pub fn run_once(
    connection: Connection,
    items: Vec<RunItem>,
    options: RunOptions,
    record: Option<PathBuf>,
) -> Result<RunReport, ControlError> {
    let alone = Alone::open(connection)?;
    let mut lifecycle = Vec::new();
    if let Some(path) = &record {
        alone.supervisor.start_recording(&alone.lock, path)?;
    }
    let points = items.iter().map(|i| i.points_deg.len()).sum();
    let n = items.len();
    let outcome = match alone.supervisor.run(&alone.lock, items, options) {
        // Refused because the arm is stopped: the stop's reason is the run's.
        Err(ControlError::Refused { refusal, .. }) => RunSummary {
            end: (alone.supervisor.snapshot().and_then(|s| s.stop))
                .map_or(RunEnd::Refused { reason: refusal }, |s| RunEnd::Stopped { reason: s.reason }),
            points,
            items: n,
            max_tracking_error_deg: [0.0; 6],
            duration_s: 0.0,
            late_cycles: 0,
            missed_cycles: 0,
            max_period_ms: 0.0,
            slowed_s: 0.0,
        },
        Err(e) => return Err(e),
        // A run lasts as long as its timing says; a day is a bound that only a stuck loop meets.
        Ok(()) => alone.wait_for(Duration::from_secs(86_400), &mut lifecycle, |e| match e {
            Event::RunFinished { summary } => Some(*summary),
            _ => None,
        })?,
    };
    alone.lifecycle_after(&mut lifecycle);
    if record.is_some() {
        alone.supervisor.stop_recording(&alone.lock)?;
    }
    alone.supervisor.shutdown();
    Ok(RunReport { summary: outcome, lifecycle })
}

/// Runs the hardware self-test and gives its table.
pub fn self_test_once(connection: Connection, options: SelfTestOptions) -> Result<SelfTestReport, ControlError> {
    let alone = Alone::open(connection)?;
    alone.supervisor.self_test(&alone.lock, options)?;
    // A stop before the test began (a broken channel's, say) is what the test looks into; one
    // after it began ends it.
    let mut began = false;
    let report = alone.wait_for(Duration::from_secs(60), &mut Vec::new(), |e| match e {
        Event::ModeChanged { to: Mode::SelfTest, .. } => {
            began = true;
            None
        }
        Event::Stopped { stop } if began => Some(Err(ControlError::Stopped { reason: stop.reason.to_string() })),
        Event::SelfTestFinished { report } => Some(Ok(*report)),
        _ => None,
    })??;
    alone.supervisor.shutdown();
    Ok(report)
}
