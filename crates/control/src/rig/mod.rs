//! The virtual rig (`trajeto rig`): a Modbus TCP device that simulates the Kraft cell — the
//! slave arm and its hydraulic servo, the master arm, the KMC, the potentiometers and the I/O
//! board with its watchdog — on its own clock, so that the real driver path runs in tests and
//! in the demo.
//!
//! The master arm is moved through the rig's own registers ([`crate::io::map::rig`]) or, in
//! process, through [`Rig::set_master`] and its siblings. `--log` writes one JSON line per
//! request received (with what was answered) and per thing the rig did by itself.

mod fault;
mod model;
mod service;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde_json::json;
use tokio_modbus::prelude::{ExceptionCode, Request, Response};
use tokio_modbus::server::tcp::Server;
use trajeto_kin::{DOF, Robot};

pub use fault::{Fault, NOISY_LSB};
pub use model::{Happening, Model, RigState};

use crate::ControlError;
use crate::calibration::Calibration;

/// The rig's clock ticks this often.
const TICK: Duration = Duration::from_millis(1);
/// Longest time one tick catches up on (in 2 ms steps) after the clock's thread was held up;
/// beyond it the cell slows down rather than jumps.
const MAX_TICK_S: f64 = 0.05;
/// Its log is flushed this often.
const FLUSH_EVERY: Duration = Duration::from_millis(100);

/// How the virtual cell behaves.
#[derive(Debug, Clone, PartialEq)]
pub struct RigConfig {
    /// Without a request for this long, every coil drops. Default 500 ms.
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
            drift_deg_s: [0.02, -0.03, 0.03, -0.02, 0.02, -0.02],
            master_speed_deg_s: 90.0,
            start_deg: robot.home().map(f64::to_degrees),
            pots: Calibration::nominal(robot),
        }
    }
}

/// The shared state: the model and the log.
#[derive(Debug)]
pub(crate) struct Core {
    pub model: Model,
    log: Option<BufWriter<File>>,
}

impl Core {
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
    running: Arc<AtomicBool>,
    stop_server: Option<tokio::sync::oneshot::Sender<()>>,
    threads: Vec<JoinHandle<()>>,
}

impl Rig {
    /// Starts a rig for `robot` listening on `bind` (port 0 picks a free port: see
    /// [`Rig::address`]), logging to `log` if given.
    pub fn start(bind: SocketAddr, robot: &Robot, config: RigConfig, log: Option<&Path>) -> Result<Rig, ControlError> {
        let log = match log {
            Some(path) => Some(BufWriter::new(File::create(path).map_err(|e| trajeto_io::FileError::write(path, e))?)),
            None => None,
        };
        let listener = std::net::TcpListener::bind(bind)
            .and_then(|l| l.set_nonblocking(true).map(|()| l))
            .map_err(|source| ControlError::Bind { address: bind.to_string(), source })?;
        let address =
            listener.local_addr().map_err(|source| ControlError::Bind { address: bind.to_string(), source })?;
        let faults = config.faults.clone();
        let mut core = Core { model: Model::new(robot, config), log };
        core.log(json!({ "t_s": 0.0, "event": "start", "address": address.to_string(), "faults": faults }));
        let core = Arc::new(Mutex::new(core));
        let running = Arc::new(AtomicBool::new(true));
        let (stop_server, stopped) = tokio::sync::oneshot::channel::<()>();
        let server = {
            let core = core.clone();
            std::thread::Builder::new()
                .name("trajeto-rig-server".into())
                .spawn(move || serve(listener, core, stopped))
                .map_err(ControlError::Thread)?
        };
        let clock = {
            let (core, running) = (core.clone(), running.clone());
            std::thread::Builder::new()
                .name("trajeto-rig-clock".into())
                .spawn(move || tick(core, running))
                .map_err(ControlError::Thread)?
        };
        Ok(Rig { address, core, running, stop_server: Some(stop_server), threads: vec![server, clock] })
    }

    /// The address the rig listens on.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    fn core(&self) -> MutexGuard<'_, Core> {
        self.core.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The cell's true state.
    pub fn state(&self) -> RigState {
        self.core().model.state()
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
    let mut last = Instant::now();
    let mut flushed = last;
    while running.load(Ordering::Relaxed) {
        std::thread::sleep(TICK);
        let now = Instant::now();
        let mut left_s = now.duration_since(last).as_secs_f64().min(MAX_TICK_S);
        last = now;
        let mut core = core.lock().unwrap_or_else(|p| p.into_inner());
        while left_s > 0.0 {
            let dt_s = left_s.min(0.002);
            left_s -= dt_s;
            if let Some(happening) = core.model.step(dt_s) {
                let t_s = core.model.time_s();
                let state = core.model.state();
                core.log(json!({ "t_s": t_s, "event": happening, "slave_deg": state.slave_deg, "coils": state.coils }));
            }
        }
        if now.duration_since(flushed) >= FLUSH_EVERY {
            flushed = now;
            if let Some(out) = &mut core.log {
                let _ = out.flush();
            }
        }
    }
}

/// The Modbus server, until told to stop.
fn serve(listener: std::net::TcpListener, core: Arc<Mutex<Core>>, stopped: tokio::sync::oneshot::Receiver<()>) {
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        return;
    };
    runtime.block_on(async move {
        let Ok(listener) = tokio::net::TcpListener::from_std(listener) else {
            return;
        };
        let server = Server::new(listener);
        let on_connected = |stream: tokio::net::TcpStream, _peer: SocketAddr| {
            let core = core.clone();
            async move {
                if core.lock().unwrap_or_else(|p| p.into_inner()).model.link_down() {
                    return Ok(None);
                }
                stream.set_nodelay(true)?;
                Ok(Some((service::RigService { core }, stream)))
            }
        };
        let _ = server
            .serve_until(&on_connected, |_error| {}, async move {
                let _ = stopped.await;
            })
            .await;
    });
}
