//! The virtual rig (`trajeto rig`): a Modbus TCP device that simulates the Kraft cell — the
//! slave arm and its hydraulic servo, the master arm, the KMC, the potentiometers and the I/O
//! board with its watchdog — on its own clock, so that the real driver path runs in tests and
//! in the demo.
//!
//! The master arm is moved through the rig's own registers ([`crate::io::map::rig`]) or, in
//! process, through [`Rig::set_master`] and its siblings. `--log` writes one JSON line per
//! request received (with what was answered), per thing the rig did by itself and per
//! [`Notice`] of its server, which [`Rig::take_notices`] also hands out.
//!
//! As a module with connection-loss detection, the rig fails safe: only the controlling
//! master's output writes feed its watchdog, and the controller's connection closing drops
//! every coil (`service.rs`). Its server survives what clients do to it (`server.rs`, `frame.rs`).

mod fault;
mod frame;
mod model;
mod notice;
mod server;
mod service;
mod servo;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde_json::json;
use tokio_modbus::prelude::{ExceptionCode, Request, Response};
use trajeto_kin::{DOF, Robot};

pub use fault::{Fault, NOISY_LSB};
pub use model::{Happening, Model, RigState};
pub use notice::Notice;
pub use server::MAX_CONNECTIONS;
pub use servo::{Hydraulics, Servo};

use crate::ControlError;
use crate::calibration::Calibration;
use crate::mutex::lock;

/// The rig's clock ticks this often.
const TICK: Duration = Duration::from_millis(1);
/// Longest time the cell catches up on at once (in 2 ms steps) after every thread of the rig
/// was held up; beyond it the cell slows down rather than jumps. Under half the watchdog's
/// time: writes queued meanwhile are answered after the catch-up, and must not find the
/// watchdog expired by time the rig itself lost.
const MAX_CATCH_UP_S: f64 = 0.2;
/// One step of the cell's model, s.
const STEP_S: f64 = 0.002;
/// Its log is flushed this often.
const FLUSH_EVERY: Duration = Duration::from_millis(100);
/// Notices held for [`Rig::take_notices`]'s reader; past them, new ones are dropped (from the
/// channel only: the log has them all), so that a slow reader never holds the server up.
pub const NOTICES_QUEUED: usize = 256;

/// How the virtual cell behaves.
#[derive(Debug, Clone, PartialEq)]
pub struct RigConfig {
    /// Without an output write from the controlling master for this long, every coil drops.
    /// Default 500 ms.
    pub watchdog_ms: u64,
    pub faults: Vec<Fault>,
    /// A/D noise, ± counts (triangular). Default 1.5.
    pub noise_lsb: f64,
    /// Seed of the noise. Default 1.
    pub seed: u64,
    /// The MSC's proportional gain: joint speed per degree of error, 1/s. Default 15.
    pub servo_gain_per_s: f64,
    /// The servo valves' first-order lag, s. Default 0.03.
    pub valve_lag_s: f64,
    /// The joints' valves and actuators behind the MSC. Default [`Servo::Hydraulic`] with
    /// [`Hydraulics::default`]; [`Servo::Ideal`] is the linear model of before.
    pub servo: Servo,
    /// Each joint's drift under pressure (leaking valves), deg/s. Default a few hundredths.
    pub drift_deg_s: [f64; DOF],
    /// How fast the master arm moves to its targets, deg/s. Default 90.
    pub master_speed_deg_s: f64,
    /// Where slave and master start, deg. Default the robot's home.
    pub start_deg: [f64; DOF],
    /// The potentiometers' true lines. Default [`Calibration::nominal`].
    pub pots: Calibration,
}

impl RigConfig {
    /// The defaults for `robot` (the Kraft).
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            watchdog_ms: 500,
            faults: Vec::new(),
            noise_lsb: 1.5,
            seed: 1,
            servo_gain_per_s: 15.0,
            valve_lag_s: 0.03,
            servo: Servo::default(),
            drift_deg_s: [0.02, -0.03, 0.03, -0.02, 0.02, -0.02],
            master_speed_deg_s: 90.0,
            start_deg: robot.home().map(f64::to_degrees),
            pots: Calibration::nominal(robot),
        }
    }

    /// What the rig cannot run on: for now the servo's parameters.
    pub fn validate(&self) -> Result<(), ControlError> {
        self.servo.validate()
    }
}

/// The shared state: the model, who controls its outputs, and the log.
#[derive(Debug)]
pub(crate) struct Core {
    pub model: Model,
    log: Option<BufWriter<File>>,
    notices: SyncSender<Notice>,
    controller: Option<service::Controller>,
    refused_writes: u64,
    connections: usize,
    /// Where the cell's time stands on the wall clock: the clock's thread and every request
    /// bring it up to now first, so a clock thread scheduled late loses no motion (a real arm
    /// does not wait for its computer) and a write feeds the watchdog at the time it came.
    clock: Instant,
}

impl Core {
    fn new(model: Model, log: Option<BufWriter<File>>, notices: SyncSender<Notice>) -> Self {
        Self { model, log, notices, controller: None, refused_writes: 0, connections: 0, clock: Instant::now() }
    }

    /// Steps the cell up to `now` (at most [`MAX_CATCH_UP_S`] at once), checking the watchdog
    /// at every step.
    fn advance(&mut self, now: Instant) {
        let mut left_s = now.saturating_duration_since(self.clock).as_secs_f64().min(MAX_CATCH_UP_S);
        self.clock = self.clock.max(now);
        while left_s > 0.0 {
            let dt_s = left_s.min(STEP_S);
            left_s -= dt_s;
            if let Some(happening) = self.model.step(dt_s) {
                let t_s = self.model.time_s();
                let state = self.model.state();
                self.log(json!({ "t_s": t_s, "event": happening, "slave_deg": state.slave_deg, "coils": state.coils }));
            }
            self.check_watchdog();
        }
    }

    /// Logs `notice` and hands it to the notices' reader if there is room.
    fn notify(&mut self, notice: Notice) {
        if self.log.is_some() {
            let mut line = json!(notice);
            line["t_s"] = json!(self.model.time_s());
            self.log(line);
        }
        // A full queue or a reader gone: the log alone keeps it.
        let _ = self.notices.try_send(notice);
    }

    fn state(&self) -> RigState {
        RigState {
            controller: self.controller.as_ref().map(|c| c.address),
            refused_writes: self.refused_writes,
            connections: self.connections,
            ..self.model.state()
        }
    }

    fn log(&mut self, line: serde_json::Value) {
        if let Some(out) = &mut self.log {
            // A log that cannot be written is dropped rather than stopping the device.
            if writeln!(out, "{line}").is_err() {
                self.log = None;
            }
        }
    }

    fn log_request(&mut self, unit: u8, request: &Request<'_>, answer: &Result<Response, ExceptionCode>) {
        if self.log.is_none() {
            return;
        }
        let answer = match answer {
            Ok(response) => json!(format!("{response:?}")),
            Err(code) => json!({ "exception": u8::from(*code) }),
        };
        let t_s = self.model.time_s();
        self.log(json!({ "t_s": t_s, "event": "request", "unit": unit, "request": format!("{request:?}"), "answer": answer }));
    }
}

/// A running rig: its server and its clock, stopped when dropped.
#[derive(Debug)]
pub struct Rig {
    address: SocketAddr,
    core: Arc<Mutex<Core>>,
    notices: Mutex<Option<Receiver<Notice>>>,
    running: Arc<AtomicBool>,
    stop_server: Option<tokio::sync::oneshot::Sender<()>>,
    threads: Vec<JoinHandle<()>>,
}

impl Rig {
    /// Starts a rig for `robot` listening on `bind` (port 0 picks a free port: see
    /// [`Rig::address`]), logging to `log` if given.
    pub fn start(bind: SocketAddr, robot: &Robot, config: RigConfig, log: Option<&Path>) -> Result<Rig, ControlError> {
        config.validate()?;
        let log = match log {
            Some(path) => Some(BufWriter::new(File::create(path).map_err(|e| trajeto_io::FileError::write(path, e))?)),
            None => None,
        };
        let listener = std::net::TcpListener::bind(bind)
            .and_then(|l| l.set_nonblocking(true).map(|()| l))
            .map_err(|source| ControlError::Bind { address: bind.to_string(), source })?;
        let address =
            listener.local_addr().map_err(|source| ControlError::Bind { address: bind.to_string(), source })?;
        let (faults, servo) = (config.faults.clone(), config.servo);
        let (notices_tx, notices) = sync_channel(NOTICES_QUEUED);
        let mut core = Core::new(Model::new(robot, config), log, notices_tx);
        core.log(
            json!({ "t_s": 0.0, "event": "start", "address": address.to_string(), "faults": faults, "servo": servo }),
        );
        let core = Arc::new(Mutex::new(core));
        let running = Arc::new(AtomicBool::new(true));
        let (stop_server, stopped) = tokio::sync::oneshot::channel::<()>();
        let server = {
            let core = core.clone();
            std::thread::Builder::new()
                .name("trajeto-rig-server".into())
                .spawn(move || server::serve(listener, core, stopped))
                .map_err(ControlError::Thread)?
        };
        let clock = {
            let (core, running) = (core.clone(), running.clone());
            std::thread::Builder::new()
                .name("trajeto-rig-clock".into())
                .spawn(move || tick(core, running))
                .map_err(ControlError::Thread)?
        };
        let notices = Mutex::new(Some(notices));
        Ok(Rig { address, core, notices, running, stop_server: Some(stop_server), threads: vec![server, clock] })
    }

    /// The address the rig listens on.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    fn core(&self) -> MutexGuard<'_, Core> {
        lock(&self.core)
    }

    /// The cell's true state, and who controls its outputs.
    pub fn state(&self) -> RigState {
        self.core().state()
    }

    /// The server's notices from the start on (at most [`NOTICES_QUEUED`] unread), for the
    /// first caller; `None` after.
    pub fn take_notices(&self) -> Option<Receiver<Notice>> {
        lock(&self.notices).take()
    }

    /// Moves the master arm towards `target_deg` at a hand's speed.
    pub fn set_master(&self, target_deg: [f64; DOF]) {
        self.core().model.set_master_target(target_deg);
    }

    /// Moves the master's gripper to `percent` open.
    pub fn set_master_gripper(&self, percent: f64) {
        self.core().model.set_master_gripper(percent);
    }

    /// Presses or releases the master's pressure-cut switch.
    pub fn press_master_cut(&self, pressed: bool) {
        self.core().model.set_master_cut(pressed);
    }

    /// Stops the server and the clock and flushes the log.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.running.store(false, Ordering::Relaxed);
        if let Some(stop) = self.stop_server.take() {
            let _ = stop.send(());
        }
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
        let mut core = self.core();
        let t_s = core.model.time_s();
        core.log(json!({ "t_s": t_s, "event": "stop" }));
        if let Some(out) = &mut core.log {
            let _ = out.flush();
        }
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// The rig's clock: steps the model by the time that passed, tick by tick.
fn tick(core: Arc<Mutex<Core>>, running: Arc<AtomicBool>) {
    let mut flushed = Instant::now();
    while running.load(Ordering::Relaxed) {
        std::thread::sleep(TICK);
        let now = Instant::now();
        let mut core = lock(&core);
        core.advance(now);
        if now.duration_since(flushed) >= FLUSH_EVERY {
            flushed = now;
            if let Some(out) = &mut core.log {
                let _ = out.flush();
            }
        }
    }
}
