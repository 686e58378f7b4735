//! The [`Supervisor`]: the handle a command line or a server drives the controller through —
//! commands in (checked against the control lock), snapshots and events out. It starts the
//! loop's thread, prepares what the loop must not (timing a run, planning a line, files,
//! recordings), and keeps the animation mode's model (the joints the operator jogs it to).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use serde_json::json;
use trajeto_app::{PlanSettings, Project, plan_task, save_trajectory};
use trajeto_kin::{DOF, Robot};
use trajeto_plan::path::PathKind;
use trajeto_plan::trajectory::{Header, RefStyle, Trajectory};
use trajeto_plan::{Job, Parameters, Segment, Task};

use crate::ControlError;
use crate::access::{AccessControl, LockToken, OperatorId, OperatorToken};
use crate::calibration::Calibration;
use crate::controller::{Controller, LoopCommand, Queued, Verdict, Wiring, run_loop};
use crate::io::IoBoard;
use crate::latest::Latest;
use crate::leftovers::{Leftovers, janitor};
use crate::modes::{ModeConfig, RunItem, RunOptions, jogged, prepare};
use crate::mutex;
use crate::realtime::Realtime;
use crate::recorder::{Clock, Context, Record, RecordOptions, Recorder, RecordingSummary};
use crate::safety::{SafetyConfig, SafetyLayer};
use crate::selftest::{SelfTest, SelfTestOptions};
use crate::state::{AnimationModel, GripperAction, Jog, Mode, Snapshot, TimedEvent, Velocity};

/// Commands waiting for the loop at most; a full queue refuses more ([`ControlError::Busy`]).
const COMMAND_QUEUE: usize = 64;
/// Events waiting to be read at most; the loop drops (and counts) the rest.
const EVENT_QUEUE: usize = 1024;
/// Longest a command waits for the loop's verdict: many cycles, on a loaded machine.
const VERDICT_WAIT: Duration = Duration::from_secs(1);
/// Largest "record trajectory" change, deg: a coarser one records nothing.
const MAX_CHANGE_DEG: f64 = 90.0;
/// Highest loop rate.
pub const MAX_RATE_HZ: f64 = 1000.0;

/// How the controller runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// Cycles per second, 1 … [`MAX_RATE_HZ`]. Default 100.
    pub rate_hz: f64,
    /// The busy wait that ends each cycle's sleep, µs (a steadier period for some CPU).
    /// Default 0.
    pub spin_us: u64,
    /// The loop thread's scheduling; refused requests fail [`Supervisor::start`].
    pub realtime: Realtime,
    pub calibration: Calibration,
    pub safety: SafetyConfig,
    pub modes: ModeConfig,
    /// How [`Supervisor::start_recording`] records (a server's recordings all alike).
    pub recording: RecordOptions,
}

impl ControllerConfig {
    /// The defaults, with `robot`'s nominal calibration.
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            rate_hz: 100.0,
            spin_us: 0,
            realtime: Realtime::default(),
            calibration: Calibration::nominal(robot),
            safety: SafetyConfig::default(),
            modes: ModeConfig::default(),
            recording: RecordOptions::default(),
        }
    }

    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.rate_hz >= 1.0 && self.rate_hz <= MAX_RATE_HZ) {
            return Err(ControlError::BadValue { what: "the loop rate", value: self.rate_hz, range: "1 to 1000 Hz" });
        }
        self.realtime.validate()?;
        self.calibration.validate()?;
        self.safety.validate()
    }
}

/// "Record trajectory" under way: a thread taking every change of the arm's joints.
#[derive(Debug)]
struct TrajectoryRecording {
    path: PathBuf,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Vec<[f64; DOF]>>,
}

/// The running controller, as its clients see it. `Send + Sync`: a server shares one.
#[derive(Debug)]
pub struct Supervisor {
    project: Project,
    config: ControllerConfig,
    access: AccessControl,
    commands: SyncSender<Queued>,
    estop: Arc<AtomicBool>,
    events: Mutex<Receiver<TimedEvent>>,
    latest: Arc<Latest<Snapshot>>,
    thread: Mutex<Option<JoinHandle<()>>>,
    recorder: Mutex<Option<(Recorder, SyncSender<Record>)>>,
    /// The loop's clock, which stamps what the supervisor records.
    clock: Clock,
    /// The calibration and the safety configuration in force, which a recording starts with.
    settings: Mutex<(Calibration, SafetyConfig)>,
    /// The animation mode's model, its joints (deg): jogs move it only while the loop's mode
    /// (the one source of truth) is animation.
    animation: Mutex<Option<[f64; DOF]>>,
    trajectory: Mutex<Option<TrajectoryRecording>>,
}

impl Supervisor {
    /// Starts the control loop for `project`'s robot in its cell on `board`, idle (pressure
    /// off) until an operator holding the lock selects a mode.
    pub fn start(
        project: Project,
        board: Box<dyn IoBoard>,
        config: ControllerConfig,
        access: AccessControl,
    ) -> Result<Self, ControlError> {
        config.validate()?;
        let (commands, command_rx) = sync_channel(COMMAND_QUEUE);
        let (event_tx, events) = sync_channel(EVENT_QUEUE);
        let latest = Arc::new(Latest::new());
        let estop = Arc::new(AtomicBool::new(false));
        let safety =
            SafetyLayer::new(config.safety, config.calibration, project.checker().clone(), project.automatic_tests());
        let clock = Clock::start();
        let (leftovers, bin) = Leftovers::new();
        let janitor = janitor(bin).map_err(ControlError::Thread)?;
        let wiring = Wiring {
            commands: command_rx,
            estop: estop.clone(),
            events: event_tx,
            latest: latest.clone(),
            lock: access.word(),
            clock,
            leftovers,
        };
        let controller = Controller::new(board, safety, config.modes, config.rate_hz, wiring);
        let period = Duration::from_secs_f64(1.0 / config.rate_hz);
        let spin = Duration::from_micros(config.spin_us);
        let realtime = config.realtime;
        realtime.apply_to_process()?;
        let (scheduled_tx, scheduled) = sync_channel(1);
        let thread = std::thread::Builder::new()
            .name("trajeto-control".into())
            .spawn(move || {
                let applied = realtime.apply_to_thread();
                let refused = applied.is_err();
                let _ = scheduled_tx.send(applied);
                match refused {
                    true => drop(controller),
                    false => run_loop(controller, period, spin),
                }
                // The controller is gone, and with it the janitor's queue: the janitor ends.
                let _ = janitor.join();
            })
            .map_err(ControlError::Thread)?;
        // The loop runs only as it was asked to (a refused priority is the caller's error).
        scheduled.recv().map_err(|_| ControlError::NotRunning)??;
        Ok(Self {
            project,
            config,
            access,
            commands,
            estop,
            events: Mutex::new(events),
            latest,
            thread: Mutex::new(Some(thread)),
            recorder: Mutex::new(None),
            clock,
            settings: Mutex::new((config.calibration, config.safety)),
            animation: Mutex::new(None),
            trajectory: Mutex::new(None),
        })
    }

    pub fn project(&self) -> &Project {
        &self.project
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    pub fn access(&self) -> &AccessControl {
        &self.access
    }

    /// The newest snapshot.
    pub fn snapshot(&self) -> Option<Snapshot> {
        self.latest.get().map(|(_, s)| s)
    }

    /// Waits up to `timeout` for a snapshot newer than number `after` (0 for any).
    pub fn wait_snapshot(&self, after: u64, timeout: Duration) -> Option<(u64, Snapshot)> {
        self.latest.wait_newer(after, timeout)
    }

    /// Waits up to `timeout` for the loop to be ready for a mode: the sensors read cleanly for
    /// a few cycles (or a stop says why not). The snapshot, or `None` at the timeout.
    pub fn wait_ready(&self, timeout: Duration) -> Option<Snapshot> {
        self.wait_until(timeout, |s| s.sensors_checked || s.stop.is_some())
    }

    /// Waits up to `timeout` for a snapshot that satisfies `until`.
    pub fn wait_until(&self, timeout: Duration, mut until: impl FnMut(&Snapshot) -> bool) -> Option<Snapshot> {
        let deadline = std::time::Instant::now() + timeout;
        let mut seen = 0;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            let (n, s) = self.latest.wait_newer(seen, left)?;
            if until(&s) {
                return Some(s);
            }
            seen = n;
        }
    }

    /// The A/D voltages averaged over the next `samples` fresh samples (what a calibration step
    /// records: one sample holds a count or two of noise). A cycle that held an old sample or
    /// read none is left out, so neither a repeat nor a zero weighs in; `None` when a second
    /// passes without a fresh one.
    pub fn mean_analog_in(&self, samples: usize) -> Option<[f64; crate::io::ANALOG_INPUTS]> {
        let mut sum = [0.0; crate::io::ANALOG_INPUTS];
        let mut seen = self.latest.get().map_or(0, |(n, _)| n);
        let mut taken = 0;
        let mut last_fresh = std::time::Instant::now();
        while taken < samples.max(1) {
            let left = Duration::from_secs(1).saturating_sub(last_fresh.elapsed());
            let (n, s) = self.latest.wait_newer(seen, left)?;
            seen = n;
            if s.measured {
                sum.iter_mut().zip(&s.analog_in_v).for_each(|(a, v)| *a += v);
                taken += 1;
                last_fresh = std::time::Instant::now();
            }
        }
        Some(sum.map(|a| a / taken as f64))
    }

    /// The next event, waiting up to `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<TimedEvent> {
        mutex::lock(&self.events).recv_timeout(timeout).ok()
    }

    /// Records a command, stamped under the recorder's lock (so in order with the others).
    fn record_command(&self, operator: Option<OperatorId>, command: &str, detail: serde_json::Value) {
        if let Some((_, sender)) = mutex::lock(&self.recorder).as_ref() {
            let command = json!({ "command": command, "operator": operator, "detail": detail });
            // The recorder's queue is full only when the disk is far behind: the command is
            // still carried out.
            let _ = sender.try_send(Record::Command { unix_time_ns: self.clock.now_ns(), command });
        }
    }

    /// Attaches `name`.json, made by `value` only if a recording is under way.
    fn record_attachment(&self, name: &str, value: impl FnOnce() -> serde_json::Value) {
        if let Some((_, sender)) = mutex::lock(&self.recorder).as_ref() {
            let record = Record::Attachment { unix_time_ns: self.clock.now_ns(), name: name.into(), value: value() };
            let _ = sender.try_send(record);
        }
    }

    /// Checks the lock, records the command and queues it for the loop (one step under the
    /// lock's books, so a lock that lapsed and was taken meanwhile cannot slip a command in),
    /// then waits for the loop's verdict: a refusal is the caller's error.
    fn send(
        &self,
        lock: &LockToken,
        name: &'static str,
        detail: serde_json::Value,
        command: LoopCommand,
    ) -> Result<(), ControlError> {
        let (reply, verdict) = sync_channel::<Verdict>(1);
        let queued_at = self.snapshot().map_or(0, |s| s.cycle);
        self.access.while_holding(lock, |operator| {
            self.record_command(Some(operator), name, detail);
            match self.commands.try_send(Queued { command, reply: Some(reply) }) {
                Ok(()) => Ok(()),
                Err(TrySendError::Full(_)) => Err(ControlError::Busy),
                Err(TrySendError::Disconnected(_)) => Err(ControlError::NotRunning),
            }
        })?;
        match verdict.recv_timeout(VERDICT_WAIT) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(refusal)) => Err(ControlError::Refused { command: name, refusal }),
            Err(RecvTimeoutError::Timeout) => {
                let cycles = self.snapshot().map_or(0, |s| s.cycle.saturating_sub(queued_at));
                Err(ControlError::NoVerdict { command: name, cycles: usize::try_from(cycles).unwrap_or(usize::MAX) })
            }
            Err(RecvTimeoutError::Disconnected) => Err(ControlError::NotRunning),
        }
    }

    /// The loop's mode, as its newest snapshot says.
    fn mode(&self) -> Option<Mode> {
        self.snapshot().map(|s| s.status.mode())
    }

    /// Switches to idle, master-slave, keyboard, space mouse or animation.
    pub fn set_mode(&self, lock: &LockToken, mode: Mode) -> Result<(), ControlError> {
        if matches!(mode, Mode::Automatic | Mode::SelfTest) {
            return Err(ControlError::NotAMode { mode });
        }
        self.access.while_holding(lock, |_| {
            if mode == Mode::Animation {
                // The model starts where the arm is; it is used once the loop is in animation.
                *mutex::lock(&self.animation) = Some(self.snapshot().ok_or(ControlError::NotRunning)?.slave_deg);
            }
            Ok(())
        })?;
        self.send(lock, "set_mode", json!({ "mode": mode }), LoopCommand::SetMode(mode))
    }

    /// Sends trajectories in automatic mode, from where the arm is.
    pub fn run(&self, lock: &LockToken, items: Vec<RunItem>, options: RunOptions) -> Result<(), ControlError> {
        self.access.check(lock)?;
        let start = self.snapshot().ok_or(ControlError::NotRunning)?.slave_deg;
        let names: Vec<&str> = items.iter().map(|i| i.name.as_str()).collect();
        let detail = json!({ "trajectories": names, "speed_percent": options.speed_percent });
        self.record_attachment("run", || {
            let items: Vec<_> = items
                .iter()
                .map(|i| json!({ "name": i.name, "gripper_after": i.gripper_after, "points_deg": i.points_deg }))
                .collect();
            json!({ "speed_percent": options.speed_percent, "items": items })
        });
        let run = prepare(self.project.robot(), items, options, start)?;
        self.send(lock, "run", detail, LoopCommand::Run(run))
    }

    /// One jog step: the arm's in keyboard mode, the model's in animation.
    pub fn jog(&self, lock: &LockToken, jog: Jog) -> Result<(), ControlError> {
        jog.validate()?;
        if self.mode() != Some(Mode::Animation) {
            return self.send(lock, "jog", json!(jog), LoopCommand::Jog(jog));
        }
        self.access.while_holding(lock, |operator| self.jog_model(operator, jog))
    }

    /// A jog of the animation's model, refused as the keyboard mode refuses the arm's.
    fn jog_model(&self, operator: OperatorId, jog: Jog) -> Result<(), ControlError> {
        self.record_command(Some(operator), "jog model", json!(jog));
        let mut animation = mutex::lock(&self.animation);
        let joints_deg =
            animation.as_mut().ok_or(ControlError::WrongMode { command: "jog", needs: Mode::Animation })?;
        *joints_deg = jogged(self.project.robot(), joints_deg, jog)
            .map_err(|refusal| ControlError::Refused { command: "jog", refusal })?;
        Ok(())
    }

    /// The animation's model, while the loop is in animation mode.
    pub fn animation(&self) -> Option<AnimationModel> {
        let animating = self.mode() == Some(Mode::Animation);
        let joints_deg = (*mutex::lock(&self.animation)).filter(|_| animating)?;
        let tcp = self.project.robot().tcp_pose(&joints_deg.map(f64::to_radians)).to_array();
        Some(AnimationModel { joints_deg, tcp })
    }

    /// A Cartesian velocity for the space-mouse mode (a space mouse or a gamepad).
    pub fn velocity(&self, lock: &LockToken, velocity: Velocity) -> Result<(), ControlError> {
        velocity.validate()?;
        self.send(lock, "velocity", json!(velocity), LoopCommand::Velocity(velocity))
    }

    /// Opens, closes or rotates the gripper (keyboard mode).
    pub fn gripper(&self, lock: &LockToken, action: GripperAction) -> Result<(), ControlError> {
        self.send(lock, "gripper", json!(action), LoopCommand::Gripper(action))
    }

    /// Starts the hardware self-test; its report comes as an event.
    pub fn self_test(&self, lock: &LockToken, options: SelfTestOptions) -> Result<(), ControlError> {
        options.validate()?;
        self.send(lock, "self_test", json!(options), LoopCommand::SelfTest(Box::new(SelfTest::new(options))))
    }

    pub fn set_calibration(&self, lock: &LockToken, calibration: Calibration) -> Result<(), ControlError> {
        calibration.validate()?;
        self.send(lock, "set_calibration", json!(calibration), LoopCommand::SetCalibration(Box::new(calibration)))?;
        mutex::lock(&self.settings).0 = calibration;
        self.record_attachment("calibration", || json!(calibration));
        Ok(())
    }

    pub fn set_safety(&self, lock: &LockToken, config: SafetyConfig) -> Result<(), ControlError> {
        config.validate()?;
        self.send(lock, "set_safety", json!(config), LoopCommand::SetSafety(config))?;
        mutex::lock(&self.settings).1 = config;
        self.record_attachment("safety", || json!(config));
        Ok(())
    }

    /// Clears a protective stop.
    pub fn acknowledge(&self, lock: &LockToken) -> Result<(), ControlError> {
        self.send(lock, "acknowledge", json!(null), LoopCommand::Acknowledge)
    }

    /// Clears an emergency stop.
    pub fn reset_emergency(&self, lock: &LockToken) -> Result<(), ControlError> {
        self.send(lock, "reset_emergency", json!(null), LoopCommand::ResetEmergency)
    }

    /// Stops the arm: always accepted, from anyone (`by` an operator's token if they have
    /// one, recorded if it names a registered operator), lock or not; it takes effect at the
    /// next cycle, ahead of every queued command. Whoever may reach the supervisor may stop the
    /// arm: the console checks its own token before it calls this, nothing else.
    pub fn emergency_stop(&self, by: Option<&OperatorToken>) {
        self.estop.store(true, Ordering::Release);
        let id = by.and_then(|token| self.access.authenticate(token).ok());
        self.record_command(id, "emergency_stop", json!(null));
    }

    /// Starts recording every sample, command, mode change, fault and lock change into `path`
    /// (MCAP, as [`ControllerConfig::recording`] says), with the calibration and the safety
    /// configuration in force as attachments, and each run's trajectories as it starts.
    pub fn start_recording(&self, lock: &LockToken, path: &Path) -> Result<(), ControlError> {
        self.access.check(lock)?;
        let mut slot = mutex::lock(&self.recorder);
        if slot.is_some() {
            return Err(ControlError::AlreadyRecording { what: "mcap" });
        }
        let robot = self.project.robot();
        let context = Context {
            robot: self.project.robot_name().to_string(),
            joint_names: robot.joints().iter().map(|j| j.name.clone()).collect(),
            rate_hz: self.config.rate_hz,
            clock: self.clock,
        };
        let recorder = Recorder::start(path, self.config.recording, context)?;
        let own = recorder.sender();
        let for_loop = recorder.sender();
        *slot = Some((recorder, own));
        drop(slot);
        let (calibration, safety) = *mutex::lock(&self.settings);
        self.record_attachment("calibration", || json!(calibration));
        self.record_attachment("safety", || json!(safety));
        self.send(lock, "start_recording", json!({ "path": path }), LoopCommand::SetRecorder(Some(for_loop)))
    }

    /// Ends the recording and closes its file: one second after the last stop or end of a run
    /// at the earliest, so the recording shows the arm come to rest (the call waits for it).
    pub fn stop_recording(&self, lock: &LockToken) -> Result<RecordingSummary, ControlError> {
        self.send(lock, "stop_recording", json!(null), LoopCommand::SetRecorder(None))?;
        // The caller waits on this call, so is there: their lock does not lapse meanwhile.
        self.finish_recording(|| {
            let _ = self.access.heartbeat(lock);
        })
    }

    fn finish_recording(&self, meanwhile: impl Fn()) -> Result<RecordingSummary, ControlError> {
        let (recorder, own) = mutex::lock(&self.recorder).take().ok_or(ControlError::NotRecording { what: "mcap" })?;
        drop(own);
        recorder.finish(meanwhile)
    }

    fn current_deg(&self) -> Result<[f64; DOF], ControlError> {
        Ok(self.snapshot().ok_or(ControlError::NotRunning)?.slave_deg)
    }

    fn save(&self, points: Vec<[f64; DOF]>, path: &Path) -> Result<(), ControlError> {
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let trajectory = Trajectory::new(Header::named(name), points);
        Ok(save_trajectory(&self.project, &trajectory, path, RefStyle::Legacy, &[])?)
    }

    /// "Grava posição": the arm's position as a one-point `.ref`.
    pub fn record_position(&self, lock: &LockToken, path: &Path) -> Result<(), ControlError> {
        self.access.check(lock)?;
        self.save(vec![self.current_deg()?], path)
    }

    /// "Grava pontos": appends the arm's position to `path` (made at the first call); the
    /// number of points it now holds.
    pub fn record_point(&self, lock: &LockToken, path: &Path) -> Result<usize, ControlError> {
        self.access.check(lock)?;
        let mut points = match path.exists() {
            true => Trajectory::read_ref(path)?.points_deg().to_vec(),
            false => Vec::new(),
        };
        points.push(self.current_deg()?);
        let n = points.len();
        self.save(points, path)?;
        Ok(n)
    }

    /// "Grava trajetória": from now until [`Supervisor::stop_trajectory`], every change of any
    /// joint by `min_change_deg` or more.
    pub fn record_trajectory(&self, lock: &LockToken, path: &Path, min_change_deg: f64) -> Result<(), ControlError> {
        self.access.check(lock)?;
        if !(min_change_deg > 0.0 && min_change_deg <= MAX_CHANGE_DEG) {
            return Err(ControlError::BadValue {
                what: "the change",
                value: min_change_deg,
                range: "above 0° and at most 90°",
            });
        }
        let mut slot = mutex::lock(&self.trajectory);
        if slot.is_some() {
            return Err(ControlError::AlreadyRecording { what: "trajectory" });
        }
        let stop = Arc::new(AtomicBool::new(false));
        let (latest, flag) = (self.latest.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("trajeto-record-trajectory".into())
            .spawn(move || {
                let mut points: Vec<[f64; DOF]> = Vec::new();
                let mut seen = 0;
                while !flag.load(Ordering::Acquire) {
                    let Some((n, s)) = latest.wait_newer(seen, Duration::from_millis(100)) else { continue };
                    seen = n;
                    let moved = points.last().is_none_or(|last: &[f64; DOF]| {
                        (0..DOF).any(|i| (s.slave_deg[i] - last[i]).abs() >= min_change_deg)
                    });
                    if moved {
                        points.push(s.slave_deg);
                    }
                }
                points
            })
            .map_err(ControlError::Thread)?;
        *slot = Some(TrajectoryRecording { path: path.to_path_buf(), stop, thread });
        Ok(())
    }

    /// Ends "record trajectory" and writes the file; the number of points.
    pub fn stop_trajectory(&self, lock: &LockToken) -> Result<usize, ControlError> {
        self.access.check(lock)?;
        let recording =
            mutex::lock(&self.trajectory).take().ok_or(ControlError::NotRecording { what: "trajectory" })?;
        recording.stop.store(true, Ordering::Release);
        let points = recording.thread.join().map_err(|_| ControlError::NotRunning)?;
        let n = points.len();
        self.save(points, &recording.path)?;
        Ok(n)
    }

    /// "Define reta": a straight line of the tool from where joints `from_deg` put it to where
    /// `to_deg` do, planned by the thesis's generator (collision-checked in the cell), written
    /// to `path`.
    pub fn define_line(
        &self,
        lock: &LockToken,
        from_deg: [f64; DOF],
        to_deg: [f64; DOF],
        path: &Path,
    ) -> Result<Trajectory, ControlError> {
        self.access.check(lock)?;
        let robot = self.project.robot();
        let target = robot.tcp_pose(&robot.joints_from_deg(&to_deg)?).to_array();
        let task = Task {
            robot: self.project.robot_name().to_string(),
            tip: None,
            start_deg: from_deg,
            cell: None,
            parameters: Parameters::default(),
            segments: vec![Segment::new(target, PathKind::Linear)],
            joint_limits: Default::default(),
        };
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let planned = plan_task(&self.project, &task, &PlanSettings::default(), &name, &mut Job::unattended())?;
        if let Some(failure) = &planned.plan.failure {
            return Err(ControlError::Unplanned { reason: failure.cause.to_string() });
        }
        save_trajectory(&self.project, &planned.trajectory, path, RefStyle::Legacy, &[])?;
        Ok(planned.trajectory)
    }

    /// Stops the loop (its last write drops every line, as the board's watchdog would), ends
    /// any recording, and gives the last snapshot.
    pub fn shutdown(&self) -> Option<Snapshot> {
        let thread = mutex::lock(&self.thread).take()?;
        let _ = self.commands.send(Queued { command: LoopCommand::Shutdown, reply: None });
        let _ = thread.join();
        if mutex::lock(&self.recorder).is_some() {
            let _ = self.finish_recording(|| {});
        }
        if let Some(recording) = mutex::lock(&self.trajectory).take() {
            recording.stop.store(true, Ordering::Release);
            let _ = recording.thread.join();
        }
        self.snapshot()
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        self.shutdown();
    }
}
