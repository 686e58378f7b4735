//! The feed: a thread that reads the loop's snapshots and events (it is their only reader) and
//! sends the pages one state message at most 20 times a second, with every number they show.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde::Serialize;
use serde_json::json;
use tokio::sync::watch;
use trajeto_control::access::Holder;
use trajeto_control::calibration::CalibrationStep;
use trajeto_control::io::bit;
use trajeto_control::io::map::{AD_RANGE, di};
use trajeto_control::selftest::SelfTestReport;
use trajeto_control::state::{AnimationModel, Event, Lifecycle, Mode, RunSummary, Snapshot, TimedEvent};
use trajeto_control::{ControlError, Supervisor};

use super::{Desk, EventLine};
use trajeto_control::mutex::lock;

/// Between two state messages.
const PERIOD: Duration = Duration::from_millis(50);

/// Events each state message carries, the newest.
const EVENTS_SENT: usize = 32;

/// The stop in force, as the pages show it.
#[derive(Debug, Serialize)]
struct StopView {
    /// Latched until reset (otherwise a protective stop, until acknowledged).
    emergency: bool,
    text: String,
    time_s: f64,
}

/// The lines the pages name, from the digital inputs.
#[derive(Debug, Serialize)]
struct Lines {
    pressure_ok: bool,
    kmc_computer: bool,
    loopback: bool,
    master_cut: bool,
}

#[derive(Debug, Serialize)]
struct WizardView {
    step: Option<CalibrationStep>,
    /// Readings recorded, of `steps`.
    done: usize,
    steps: usize,
    instruction: String,
}

#[derive(Debug, Serialize)]
struct CalibrationView {
    wizard: Option<WizardView>,
    /// The file the calibration in force came from; none: the nominal lines.
    file: Option<String>,
}

/// What the pages name the I/O and the guarded cell by.
#[derive(Debug)]
pub struct Names {
    pub io: String,
    pub cell: String,
}

/// The message: `{"type": "cmk", …}`.
#[derive(Debug, Serialize)]
struct View<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    io: &'a str,
    /// The cell the collision guard checks against.
    cell: &'a str,
    /// Operators registered now.
    operators: usize,
    snapshot: Option<&'a Snapshot>,
    mode: Option<Mode>,
    holder: Option<Holder>,
    stop: Option<StopView>,
    lines: Option<Lines>,
    /// The A/D channels' range, V: the bars' ends.
    ad_range_v: (f64, f64),
    /// The arm's joint limits, deg: the master panel's sliders' ends.
    limits_deg: [[f64; 2]; trajeto_kin::DOF],
    animation: Option<AnimationModel>,
    /// The newest [`EVENTS_SENT`] events, oldest first (the rest: `GET /api/cmk/events`).
    events: Vec<&'a EventLine>,
    /// The newest event's number: a page that missed some fetches them.
    events_last_seq: u64,
    self_test: Option<&'a SelfTestReport>,
    self_test_tolerance_lsb: f64,
    run: Option<&'a RunSummary>,
    recording: Option<&'a str>,
    trajectory_recording: Option<&'a str>,
    calibration: CalibrationView,
    master_panel: Option<bool>,
}

/// The tag serde gives `value` under `tag` (a stop's reason, a fault, a run's end).
fn tag(value: &impl Serialize, tag: &str) -> serde_json::Value {
    serde_json::to_value(value).ok().and_then(|v| v.get(tag).cloned()).unwrap_or_default()
}

/// An event as a line of the pages' list (numbered when kept): its kind and params for the
/// page to word, its English text, and whether it is an alarm.
fn describe(event: &TimedEvent) -> EventLine {
    let line =
        |kind, params, text: String, alarm| EventLine { seq: 0, time_s: event.time_s, kind, params, text, alarm };
    match &event.event {
        Event::ModeChanged { from, to } => line(
            "mode_changed",
            json!({ "from": from.name(), "to": to.name() }),
            format!("mode {} → {}", name(*from), name(*to)),
            false,
        ),
        Event::Lifecycle { from, to } => line(
            "lifecycle",
            json!({ "from": from.name(), "to": to.name() }),
            format!("lifecycle {} → {}", from.name(), to.name()),
            *to == Lifecycle::Error,
        ),
        Event::Link { connected, connections } => line(
            "link",
            json!({ "connected": connected, "connections": connections }),
            match connected {
                true => format!("link up (connection {connections})"),
                false => "link down".into(),
            },
            // A reconnect, or the link going down, is worth an operator's eye.
            !connected || *connections > 1,
        ),
        Event::Stopped { stop } => {
            let text = stop.reason.to_string();
            line(
                "stopped",
                json!({ "reason": tag(&stop.reason, "reason"), "text": text }),
                format!("stopped: {text}"),
                true,
            )
        }
        Event::StopCleared => line("stop_cleared", json!({}), "stop cleared".into(), false),
        Event::Refused { command, reason } => line(
            "refused",
            json!({ "command": command, "reason_kind": reason.id() }),
            format!("{command} refused: {reason}"),
            true,
        ),
        Event::RunFinished { summary } => {
            let params =
                json!({ "end": tag(&summary.end, "end"), "points": summary.points, "duration_s": summary.duration_s });
            match summary.end.reason() {
                None => line(
                    "run_finished",
                    params,
                    format!("run completed: {} points in {:.1} s", summary.points, summary.duration_s),
                    false,
                ),
                Some(reason) => line("run_finished", params, format!("run ended: {reason}"), true),
            }
        }
        Event::SelfTestFinished { report } => line(
            "self_test_finished",
            json!({ "ok": report.ok }),
            if report.ok { "self-test passed" } else { "self-test FAILED" }.into(),
            !report.ok,
        ),
        Event::Unreachable => {
            line("unreachable", json!({}), "the tool cannot reach that: the step was not taken".into(), true)
        }
        Event::ChannelFault { channel, fault } => line(
            "channel_fault",
            json!({ "channel": channel.0, "joint": channel.signal(), "fault": tag(fault, "fault") }),
            format!("{channel} reads badly; the arm goes on"),
            true,
        ),
    }
}

fn name(mode: Mode) -> &'static str {
    match mode {
        Mode::Idle => "idle",
        Mode::MasterSlave => "master-slave",
        Mode::Automatic => "automatic",
        Mode::Keyboard => "keyboard",
        Mode::SpaceMouse => "space mouse",
        Mode::Animation => "animation",
        Mode::SelfTest => "self-test",
    }
}

/// Keeps what an event leaves for the pages.
fn note(desk: &mut Desk, event: &TimedEvent) {
    match &event.event {
        Event::SelfTestFinished { report } => desk.self_test = Some(*report),
        Event::RunFinished { summary } => desk.run = Some(*summary),
        _ => {}
    }
    desk.note(describe(event));
}

fn encode(supervisor: &Supervisor, desk: &Desk, names: &Names) -> Arc<str> {
    let snapshot = supervisor.snapshot();
    let wizard = desk.wizard.as_ref().map(|w| {
        let step = w.current();
        let steps = 2 * trajeto_kin::DOF;
        WizardView {
            step,
            done: step.map_or(steps, |s| 2 * s.joint + s.end as usize),
            steps,
            instruction: w.instruction(),
        }
    });
    let view = View {
        kind: "cmk",
        io: &names.io,
        cell: &names.cell,
        operators: desk.operators.len(),
        snapshot: snapshot.as_ref(),
        mode: snapshot.as_ref().map(|s| s.status.mode()),
        holder: supervisor.access().holder(),
        stop: snapshot.as_ref().and_then(|s| s.stop).map(|stop| StopView {
            emergency: stop.reason.is_emergency(),
            text: stop.reason.to_string(),
            time_s: stop.time_s,
        }),
        lines: snapshot.as_ref().map(|s| Lines {
            pressure_ok: bit(s.digital_in, di::PRESSURE_OK),
            kmc_computer: bit(s.digital_in, di::KMC_COMPUTER),
            loopback: bit(s.digital_in, di::LOOPBACK_ENGAGED),
            master_cut: bit(s.digital_in, di::MASTER_PRESSURE_CUT),
        }),
        ad_range_v: AD_RANGE.bounds_v(),
        limits_deg: super::limits_deg(supervisor.project().robot()),
        animation: supervisor.animation(),
        events: desk.events.iter().skip(desk.events.len().saturating_sub(EVENTS_SENT)).collect(),
        events_last_seq: desk.events_last_seq,
        self_test: desk.self_test.as_ref(),
        self_test_tolerance_lsb: desk.self_test_tolerance_lsb,
        run: desk.run.as_ref(),
        recording: desk.recording.as_deref(),
        trajectory_recording: desk.trajectory_recording.as_deref(),
        calibration: CalibrationView { wizard, file: desk.calibration_file.clone() },
        master_panel: desk.master_panel,
    };
    // Numbers, strings and flags: an error here is a bug.
    serde_json::to_string(&view).map_or_else(|_| Arc::from("{\"type\":\"error\"}"), Arc::from)
}

/// The feed's thread.
#[derive(Debug)]
pub struct Feed {
    running: Arc<AtomicBool>,
    thread: JoinHandle<()>,
}

impl Feed {
    /// Stops the thread; its sender drops with it, which ends every page's stream.
    pub fn stop(self) {
        self.running.store(false, Ordering::Release);
        let _ = self.thread.join();
    }
}

/// Starts the feed: the receiver the pages subscribe through, and the thread.
pub fn start(
    supervisor: Arc<Supervisor>,
    desk: Arc<Mutex<Desk>>,
    names: Names,
) -> Result<(watch::Receiver<Arc<str>>, Feed), ControlError> {
    let first = encode(&supervisor, &lock(&desk), &names);
    let (sender, receiver) = watch::channel(first);
    let running = Arc::new(AtomicBool::new(true));
    let flag = running.clone();
    let thread = std::thread::Builder::new()
        .name("trajeto-cmk-feed".into())
        .spawn(move || {
            let mut seen = 0;
            while flag.load(Ordering::Acquire) {
                let started = Instant::now();
                if let Some((n, _)) = supervisor.wait_snapshot(seen, PERIOD) {
                    seen = n;
                }
                while let Some(event) = supervisor.next_event(Duration::ZERO) {
                    note(&mut lock(&desk), &event);
                }
                let mut kept = lock(&desk);
                kept.operators.sweep(supervisor.access());
                let text = encode(&supervisor, &kept, &names);
                drop(kept);
                sender.send_replace(text);
                std::thread::sleep(PERIOD.saturating_sub(started.elapsed()));
            }
        })
        .map_err(ControlError::Thread)?;
    Ok((receiver, Feed { running, thread }))
}
