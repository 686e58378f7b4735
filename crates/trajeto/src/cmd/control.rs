//! The supervisor's commands (CMK): `rig`, the virtual Kraft cell as a Modbus TCP device;
//! `run`, a trajectory in automatic mode; `selftest`, the hardware self-test.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use serde::Serialize;
use trajeto_app::{Given, Project};
use trajeto_control::io::parse_modbus_url;
use trajeto_control::rig::{Fault, Rig, RigConfig, Servo};
use trajeto_control::selftest::SelfTestOptions;
use trajeto_control::state::{GripperAction, RunEnd};
use trajeto_control::{Connection, LifecycleStep, RunItem, RunOptions, run_once, self_test_once};
use trajeto_io::Disk;
use trajeto_kin::Robot;
use trajeto_plan::trajectory::Trajectory;

use crate::Outcome;
use crate::args::{RealtimeArgs, TrajectoryInput};
use crate::error::CliResult;
use crate::output::Out;

#[derive(Debug, Args)]
pub struct RigArgs {
    /// Address to listen on; port 0 picks a free one (the line printed gives it).
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:1502")]
    bind: std::net::SocketAddr,
    /// Without an output write from the controlling master for this long, every coil drops (the
    /// I/O module's watchdog), ms. Its notices (accept errors, refused connections and masters,
    /// malformed frames, watchdog trips) go to stderr as `rig: …` lines.
    #[arg(long, value_name = "MS", default_value_t = 500)]
    watchdog_ms: u64,
    /// A fault to inject: link-drop-after=SECONDS, broken-channel=N, stuck-pot=JOINT,
    /// noisy-channel=N. May be repeated.
    #[arg(long, value_name = "KIND=VALUE")]
    fault: Vec<Fault>,
    /// The joints' servo model: `hydraulic` (spool overlap, stiction and friction, a flow the
    /// supply pressure bounds, at their documented defaults) or `ideal` (a linear valve: the
    /// rig's model before issue 18, whose tracking is optimistic).
    #[arg(long, default_value = "hydraulic", value_parser = servo())]
    servo: Servo,
    /// Record every request received and what the rig did, as JSON lines.
    #[arg(long, value_name = "FILE.jsonl")]
    log: Option<PathBuf>,
    /// Stop after this many seconds (default: run until killed).
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
}

pub fn rig(args: RigArgs, out: &mut Out) -> CliResult<Outcome> {
    let robot = Robot::builtin("kraft")?;
    let config = RigConfig {
        watchdog_ms: args.watchdog_ms,
        faults: args.fault,
        servo: args.servo,
        ..RigConfig::for_robot(&robot)
    };
    let rig = Rig::start(args.bind, &robot, config, args.log.as_deref())?;
    let notices = rig.take_notices();
    writeln!(out, "rig listening on {}", rig.address())?;
    out.flush()?;
    let end = args.duration.map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0)));
    let poll = Duration::from_millis(50);
    while end.is_none_or(|end| Instant::now() < end) {
        let wait = end.map_or(poll, |end| end.saturating_duration_since(Instant::now()).min(poll));
        match notices.as_ref().map(|notices| notices.recv_timeout(wait)) {
            Some(Ok(notice)) => crate::output::note(&format!("rig: {notice}")),
            Some(Err(RecvTimeoutError::Timeout)) => {}
            None | Some(Err(RecvTimeoutError::Disconnected)) => std::thread::sleep(wait),
        }
    }
    rig.stop();
    Ok(Outcome::Success)
}

/// The I/O device.
#[derive(Debug, Clone, Args)]
pub struct Io {
    /// The remote I/O module or the rig: modbus://HOST:PORT.
    #[arg(long, value_name = "modbus://HOST:PORT")]
    io: String,
    /// The link budget, ms: the longest the arm moves on a stale sample. A late or lost answer
    /// holds the outputs last approved; no valid sample for this long stops the arm (a
    /// connection known down stops it at once).
    #[arg(long, value_name = "MS", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    io_timeout_ms: u64,
    #[command(flatten)]
    realtime: RealtimeArgs,
}

impl Io {
    fn connect(&self, project: Project, rate_hz: f64) -> CliResult<Connection> {
        let timeout = Duration::from_millis(self.io_timeout_ms);
        let mut connection = Connection::new(parse_modbus_url(&self.io)?, timeout, project, rate_hz);
        connection.config.realtime = self.realtime.realtime();
        connection.config.spin_us = self.realtime.spin_us(rate_hz);
        Ok(connection)
    }
}

fn servo() -> impl TypedValueParser<Value = Servo> {
    // The parser admits the names only.
    PossibleValuesParser::new(Servo::NAMES).map(|name| Servo::named(&name).unwrap_or_default())
}

fn gripper() -> impl TypedValueParser<Value = GripperAction> {
    PossibleValuesParser::new(["open", "close", "rotate"]).map(|name| match name.as_str() {
        "open" => GripperAction::Open,
        "close" => GripperAction::Close,
        _ => GripperAction::Rotate,
    })
}

#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    input: TrajectoryInput,
    #[command(flatten)]
    io: Io,
    /// The gripper instruction after the trajectory.
    #[arg(long, value_parser = gripper())]
    gripper: Option<GripperAction>,
    /// Record every sample, command, mode change and fault (MCAP, opens in Foxglove).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    /// Also record the joints as ROS 2 `/joint_states` (sensor_msgs/msg/JointState, CDR).
    #[arg(long, requires = "record")]
    ros: bool,
    /// Speed and acceleration, % of the joints' top ones (the thesis's V_it, 10 … 100).
    #[arg(long, value_name = "PERCENT", default_value_t = 50.0)]
    speed: f64,
    /// The control loop's rate, Hz (1 … 1000).
    #[arg(long, value_name = "HZ", default_value_t = 100.0)]
    rate: f64,
    /// The cell the collision guard checks against, instead of the one the trajectory's header
    /// names; with neither, the built-in Kraft cell (its gripper before a valve panel).
    #[arg(long, value_name = "CELL.toml")]
    cell: Option<PathBuf>,
    /// `{"result", "reason", "points", "max_tracking_error_deg", "duration_s", "cell",
    /// "late_cycles", "missed_cycles", "max_period_ms", "slowed_s", "lifecycle"}`.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct RunJson<'a> {
    /// The cell the run was guarded against.
    cell: String,
    result: &'static str,
    reason: Option<String>,
    points: usize,
    max_tracking_error_deg: [f64; 6],
    duration_s: f64,
    /// Cycles without a fresh sample or with a period over 1.5 × the nominal one.
    late_cycles: u64,
    /// Cycles that never ran: the deadlines long periods passed.
    missed_cycles: u64,
    max_period_ms: f64,
    /// How much longer than its timing the run took, s.
    slowed_s: f64,
    /// The loop's lifecycle from the connection to the run's end.
    lifecycle: &'a [LifecycleStep],
}

pub fn run(args: RunArgs, out: &mut Out) -> CliResult<Outcome> {
    let path = &args.input.trajectory;
    let source = Arc::new(Disk::unbounded());
    let trajectory = Trajectory::read_ref_from(source.as_ref(), path)?;
    // The supervisor is the Kraft's: a trajectory that names no robot is taken as one for it.
    let given = Given { robot: Some("kraft"), cell: args.cell.as_deref(), needs_cell: true, ..Given::default() };
    let mut project = Project::for_trajectory(source.clone(), &trajectory, path, given)?;
    // A guard against nothing protects the arm only from itself: without a cell, the Kraft's.
    let cell = match project.cell_file() {
        Some(file) => file.display().to_string(),
        None => {
            project = Project::for_cell(source, trajeto_app::kraft_cell()?)?;
            format!("{} (built in)", trajeto_app::KRAFT_CELL)
        }
    };
    let mut connection = args.io.connect(project, args.rate)?;
    connection.config.recording.ros = args.ros;
    let name = path.display().to_string();
    let items = vec![RunItem::new(name, &trajectory, args.gripper)];
    let report = run_once(connection, items, RunOptions { speed_percent: args.speed }, args.record)?;
    let summary = report.summary;
    let completed = summary.end == RunEnd::Completed;
    let result = if completed { "completed" } else { "stopped" };
    if args.json {
        let json = RunJson {
            cell,
            result,
            reason: summary.end.reason(),
            points: summary.points,
            max_tracking_error_deg: summary.max_tracking_error_deg,
            duration_s: summary.duration_s,
            late_cycles: summary.late_cycles,
            missed_cycles: summary.missed_cycles,
            max_period_ms: summary.max_period_ms,
            slowed_s: summary.slowed_s,
            lifecycle: &report.lifecycle,
        };
        writeln!(out, "{}", serde_json::to_string(&json)?)?;
    } else {
        let errors: Vec<String> = summary.max_tracking_error_deg.iter().map(|e| format!("{e:.2}")).collect();
        writeln!(out, "{result}: {} points in {:.2} s (guarded by {cell})", summary.points, summary.duration_s)?;
        if let Some(reason) = summary.end.reason() {
            writeln!(out, "reason: {reason}")?;
        }
        writeln!(out, "max tracking error J1…J6: {} °", errors.join(" "))?;
    }
    Ok(if completed { Outcome::Success } else { Outcome::Stopped })
}

#[derive(Debug, Args)]
pub struct SelfTestArgs {
    #[command(flatten)]
    io: Io,
    /// Largest error accepted per A/D channel, counts.
    #[arg(long, value_name = "N", default_value_t = SelfTestOptions::default().tolerance_lsb)]
    tolerance_lsb: f64,
    /// `{"ok", "analog": [{"channel", "max_error_lsb", "ok"}], "digital": [{"line", "ok"}]}`, or
    /// `{"ok": false, "reason"}` when the test could not run (no device, a stop).
    #[arg(long)]
    json: bool,
}

pub fn selftest(args: SelfTestArgs, out: &mut Out) -> CliResult<Outcome> {
    let connection = args.io.connect(Project::robot_alone("kraft")?, 100.0)?;
    let options = SelfTestOptions { tolerance_lsb: args.tolerance_lsb, ..SelfTestOptions::default() };
    // No answer is not a pass: a link or a stop that keeps the test from running is a failed
    // self-test (exit 6), with its reason, in JSON too.
    let report = match self_test_once(connection, options) {
        Ok(report) => report,
        Err(e) if args.json => {
            writeln!(out, "{}", serde_json::json!({ "ok": false, "reason": e.to_string() }))?;
            return Ok(Outcome::TestFailed);
        }
        Err(e) => {
            writeln!(out, "self-test FAILED: {e}")?;
            return Ok(Outcome::TestFailed);
        }
    };
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
    } else {
        writeln!(out, "A/D channel  max error (counts)  tolerance {}", args.tolerance_lsb)?;
        for a in &report.analog {
            writeln!(out, "{:>11}  {:>18.1}  {}", a.channel, a.max_error_lsb, if a.ok { "ok" } else { "FAIL" })?;
        }
        let failed: Vec<String> = report.digital.iter().filter(|d| !d.ok).map(|d| d.line.to_string()).collect();
        match failed.is_empty() {
            true => writeln!(out, "digital lines 0–15 ok")?,
            false => writeln!(out, "digital lines FAIL: {}", failed.join(", "))?,
        }
        writeln!(
            out,
            "{}",
            if report.ok { "self-test passed" } else { "self-test FAILED: check the boards and the wiring" }
        )?;
    }
    Ok(if report.ok { Outcome::Success } else { Outcome::TestFailed })
}
