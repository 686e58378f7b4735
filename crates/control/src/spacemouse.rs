//! The space mouse (§3.2.1.2, mode 3) through spacenavd's Unix-socket protocol (version 0: the
//! daemon sends each event as eight native-endian 32-bit integers — type, then for a motion
//! x y z rx ry rz and the period in ms, for a button its number). Each motion becomes a plain
//! [`Velocity`] command with a deadband and a scale, the same command a gamepad in the console
//! sends.

use std::io::Read;
use std::os::unix::net::UnixStream;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use trajeto_kin::JogFrame;

use crate::ControlError;
use crate::state::Velocity;

/// spacenavd's event types.
const MOTION: i32 = 0;
const PRESS: i32 = 1;
const RELEASE: i32 = 2;

/// How the space mouse's raw axes become a velocity (the thesis's "Parâmetros", Fig. XII.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpaceMouseOptions {
    /// The daemon's socket. Default `/var/run/spnav.sock`.
    pub socket: PathBuf,
    /// Raw values within ± this are zero. Default 30.
    pub deadband: i32,
    /// The raw value of a full deflection. Default 350 (a SpaceNavigator's).
    pub full_scale: f64,
    /// Speeds at full deflection, mm/s and deg/s. Defaults 100 and 20.
    pub linear_mm_s: f64,
    pub angular_deg_s: f64,
    /// The axes the velocity is along. Default the tool's.
    pub frame: JogFrame,
}

impl Default for SpaceMouseOptions {
    fn default() -> Self {
        Self {
            socket: PathBuf::from("/var/run/spnav.sock"),
            deadband: 30,
            full_scale: 350.0,
            linear_mm_s: 100.0,
            angular_deg_s: 20.0,
            frame: JogFrame::Tool,
        }
    }
}

/// What the space mouse did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpaceMouseEvent {
    Motion(Velocity),
    Button { number: i32, pressed: bool },
}

impl SpaceMouseOptions {
    /// The velocity of a motion's six raw axes: the deadband taken off (so speeds start at
    /// zero at its edge), scaled, clamped to full deflection.
    pub fn velocity(&self, raw: [i32; 6]) -> Velocity {
        let span = (self.full_scale - f64::from(self.deadband)).max(1.0);
        let axis = |v: i32| {
            let beyond = (v.abs() - self.deadband).max(0);
            (f64::from(beyond) / span).min(1.0) * f64::from(v.signum())
        };
        Velocity {
            linear_mm_s: std::array::from_fn(|i| axis(raw[i]) * self.linear_mm_s),
            angular_deg_s: std::array::from_fn(|i| axis(raw[i + 3]) * self.angular_deg_s),
            frame: self.frame,
        }
    }

    /// One event from its eight words; `None` for the types not used here.
    pub fn event(&self, words: [i32; 8]) -> Option<SpaceMouseEvent> {
        match words[0] {
            MOTION => Some(SpaceMouseEvent::Motion(self.velocity(std::array::from_fn(|i| words[i + 1])))),
            PRESS | RELEASE => Some(SpaceMouseEvent::Button { number: words[1], pressed: words[0] == PRESS }),
            _ => None,
        }
    }
}

/// A thread reading the daemon's socket until stopped.
#[derive(Debug)]
pub struct SpaceMouseReader {
    running: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl SpaceMouseReader {
    /// Connects to the daemon and hands every event to `sink`.
    pub fn start(
        options: SpaceMouseOptions,
        mut sink: impl FnMut(SpaceMouseEvent) + Send + 'static,
    ) -> Result<Self, ControlError> {
        let fail = |source| ControlError::SpaceMouse { path: options.socket.clone(), source };
        let mut stream = UnixStream::connect(&options.socket).map_err(fail)?;
        // A short timeout lets the thread notice it was stopped.
        stream.set_read_timeout(Some(Duration::from_millis(100))).map_err(fail)?;
        let running = Arc::new(AtomicBool::new(true));
        let flag = running.clone();
        let thread = std::thread::Builder::new()
            .name("trajeto-spacemouse".into())
            .spawn(move || {
                let mut buf = [0u8; 32];
                let mut filled = 0;
                while flag.load(Ordering::Relaxed) {
                    match stream.read(&mut buf[filled..]) {
                        Ok(0) => break,
                        Ok(n) => filled += n,
                        Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
                            continue;
                        }
                        Err(_) => break,
                    }
                    if filled == buf.len() {
                        filled = 0;
                        let words = std::array::from_fn(|i| {
                            i32::from_ne_bytes([buf[4 * i], buf[4 * i + 1], buf[4 * i + 2], buf[4 * i + 3]])
                        });
                        if let Some(event) = options.event(words) {
                            sink(event);
                        }
                    }
                }
                // The daemon went away: the velocity falls back to zero by the dead man's timer.
            })
            .map_err(ControlError::Thread)?;
        Ok(Self { running, thread: Some(thread) })
    }

    pub fn stop(mut self) {
        self.halt();
    }

    fn halt(&mut self) {
        self.running.store(false, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for SpaceMouseReader {
    fn drop(&mut self) {
        self.halt();
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write;
    use std::os::unix::net::UnixListener;
    use std::sync::mpsc;

    use super::*;

    #[test]
    fn deadband_and_scale() {
        let o = SpaceMouseOptions { frame: JogFrame::World, ..SpaceMouseOptions::default() };
        let v = o.velocity([20, -30, 350, 1000, 190, -190]);
        assert_eq!(v.linear_mm_s[..2], [0.0, 0.0]);
        assert!((v.linear_mm_s[2] - 100.0).abs() < 1e-9);
        assert!((v.angular_deg_s[0] - 20.0).abs() < 1e-9, "clamped at full deflection");
        assert!((v.angular_deg_s[1] - 10.0).abs() < 1e-9 && (v.angular_deg_s[2] + 10.0).abs() < 1e-9);
    }

    #[test]
    fn reads_a_daemons_events() {
        let dir = tempfile::tempdir().unwrap();
        let socket = dir.path().join("spnav.sock");
        let listener = UnixListener::bind(&socket).unwrap();
        let (tx, rx) = mpsc::channel();
        let reader = SpaceMouseReader::start(SpaceMouseOptions { socket, ..SpaceMouseOptions::default() }, move |e| {
            let _ = tx.send(e);
        })
        .unwrap();
        let (mut daemon, _) = listener.accept().unwrap();
        let mut bytes = Vec::new();
        for word in [MOTION, 0, 0, 350, 0, 0, 0, 16, PRESS, 1, 0, 0, 0, 0, 0, 0] {
            bytes.extend_from_slice(&i32::to_ne_bytes(word));
        }
        // Split mid-event: the reader must put it back together.
        daemon.write_all(&bytes[..20]).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        daemon.write_all(&bytes[20..]).unwrap();
        let Ok(SpaceMouseEvent::Motion(v)) = rx.recv_timeout(Duration::from_secs(5)) else { panic!("no motion") };
        assert!((v.linear_mm_s[2] - 100.0).abs() < 1e-9);
        assert_eq!(
            rx.recv_timeout(Duration::from_secs(5)).unwrap(),
            SpaceMouseEvent::Button { number: 1, pressed: true }
        );
        reader.stop();
    }
}
