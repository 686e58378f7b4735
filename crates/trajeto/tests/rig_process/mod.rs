//! A `trajeto rig` process for the issue 15 tests, its `rig: …` notices collected from stderr;
//! the pymodbus poller; a bare Modbus request. Everything is bounded in time and killed when
//! dropped. The test files that use it declare `mod common;` too.

#![allow(dead_code)] // each test file uses its own part of these helpers
#![allow(clippy::unwrap_used)] // a failure in a helper is the test failing

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::common::root;

/// The test-only Python (`scripts/pyenv` makes it), or a failure that says how to make it.
pub fn python() -> PathBuf {
    let python = root().join("target/pyenv/bin/python");
    assert!(python.is_file(), "the test-only Python environment is missing: run scripts/pyenv");
    python
}

pub fn py_script(name: &str) -> PathBuf {
    root().join("crates/trajeto/tests/py").join(name)
}

/// A child process killed (SIGKILL) and reaped when dropped.
pub struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// What a process wrote on stderr so far, read on a thread of its own so that it never blocks.
#[derive(Clone, Default)]
pub struct Collected(Arc<Mutex<String>>);

impl Collected {
    fn drain(stream: impl Read + Send + 'static) -> Self {
        let text = Self::default();
        let into = text.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                let mut text = into.0.lock().unwrap();
                text.push_str(&line);
                text.push('\n');
            }
        });
        text
    }

    pub fn text(&self) -> String {
        self.0.lock().unwrap().clone()
    }

    /// Waits up to `within` for a line containing `piece`.
    pub fn wait_for(&self, piece: &str, within: Duration) -> bool {
        self.wait_until(within, |text| text.contains(piece))
    }

    /// Waits up to `within` for the text to satisfy `until`.
    pub fn wait_until(&self, within: Duration, until: impl Fn(&str) -> bool) -> bool {
        let end = Instant::now() + within;
        while Instant::now() < end {
            if until(&self.text()) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        until(&self.text())
    }
}

/// `trajeto rig` on a free port (for at most a minute), optionally under `prlimit`.
pub struct RigProcess {
    pub process: Killed,
    pub address: SocketAddr,
    pub stderr: Collected,
}

impl RigProcess {
    pub fn start(args: &[&str]) -> Self {
        Self::spawn(Command::new(env!("CARGO_BIN_EXE_trajeto")), args)
    }

    /// Under `prlimit --nofile=N:N`: at most `n` file descriptors.
    pub fn with_nofile(n: u32, args: &[&str]) -> Self {
        let mut command = Command::new("prlimit");
        command.arg(format!("--nofile={n}:{n}")).arg(env!("CARGO_BIN_EXE_trajeto"));
        Self::spawn(command, args)
    }

    fn spawn(mut command: Command, args: &[&str]) -> Self {
        let mut child = command
            .args(["rig", "--bind", "127.0.0.1:0", "--duration", "60"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the rig starts");
        let stderr = Collected::drain(child.stderr.take().unwrap());
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let address = line.split_whitespace().last().and_then(|a| a.parse().ok());
        let address = address.unwrap_or_else(|| panic!("no address in {line:?}; stderr: {}", stderr.text()));
        Self { process: Killed(child), address, stderr }
    }

    pub fn url(&self) -> String {
        format!("modbus://{}", self.address)
    }

    pub fn host_port(&self) -> (String, String) {
        (self.address.ip().to_string(), self.address.port().to_string())
    }
}

/// The pymodbus poller (`rig_masters.py poll`): reads the coils every `period_ms` and reports
/// each change, with when the test read it.
pub struct Poller {
    _process: Killed,
    changes: Receiver<(Instant, u16)>,
}

impl Poller {
    pub fn start(rig: &RigProcess, period_ms: u32) -> Self {
        let (host, port) = rig.host_port();
        let mut child = Command::new(python())
            .arg(py_script("rig_masters.py"))
            .args(["poll", &host, &port, &period_ms.to_string(), "60"])
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("python runs");
        let stdout = child.stdout.take().unwrap();
        let (tx, changes) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Some(coils) = line.strip_prefix("coils ").and_then(|c| c.parse().ok()) {
                    let _ = tx.send((Instant::now(), coils));
                }
            }
        });
        Self { _process: Killed(child), changes }
    }

    /// When the poller saw coils for which `until` holds, within `within`.
    pub fn wait_for(&self, within: Duration, until: impl Fn(u16) -> bool) -> Option<Instant> {
        let end = Instant::now() + within;
        loop {
            match self.changes.recv_timeout(end.saturating_duration_since(Instant::now())) {
                Ok((seen, coils)) if until(coils) => return Some(seen),
                Ok(_) => {}
                Err(_) => return None,
            }
        }
    }
}

/// One read of the input registers on a new connection: answered within `within`.
pub fn answers(address: SocketAddr, within: Duration) -> bool {
    let ask = || -> std::io::Result<bool> {
        let mut stream = TcpStream::connect_timeout(&address, within)?;
        stream.set_read_timeout(Some(within))?;
        stream.write_all(&[0, 9, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 16])?;
        let mut answer = [0u8; 9 + 32];
        stream.read_exact(&mut answer)?;
        Ok(answer[..9] == [0, 9, 0, 0, 0, 35, 1, 0x04, 32])
    };
    ask().unwrap_or(false)
}

/// [`answers`] at last, trying again for up to `within` (a rig that is recovering).
pub fn answers_again(address: SocketAddr, within: Duration) -> bool {
    let end = Instant::now() + within;
    while Instant::now() < end {
        if answers(address, Duration::from_secs(2)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}
