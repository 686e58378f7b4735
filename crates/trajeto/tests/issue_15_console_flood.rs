//! Issue 15, item 4 (the console's side): `trajeto serve` with its in-process rig, run with the
//! usual limit of 1,024 open files, under 1,100 half-open HTTP connections (no token needed to
//! open one). The HTTP side is bounded (a cap on connections, a header-read timeout), so the
//! supervisor's link to its rig stays up during and after them, and a fresh request is served
//! once they close. And `serve --cell` reaches the supervisor's guard only with a Kraft cell.

#![allow(clippy::unwrap_used)] // in the helpers too: a failure there is the test failing

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

const TOKEN: &str = "issue-15-token-0123456789abcdef";
const HALF_OPEN: usize = 1_100;
/// The soft limit on open files `serve` runs with (a common default).
const OPEN_FILES: usize = 1_024;

/// `trajeto serve` on a free loopback port over `root` (open files limited to
/// [`OPEN_FILES`]), with `args`; killed when dropped.
struct Serve {
    child: Child,
    address: SocketAddr,
}

impl Serve {
    fn start(root: &Path, args: &[&str]) -> Self {
        std::fs::write(root.join(".token"), TOKEN).unwrap();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -n {OPEN_FILES} && exec \"$0\" \"$@\""))
            .arg(env!("CARGO_BIN_EXE_trajeto"))
            .args(["serve", "--bind", "127.0.0.1:0", "--root"])
            .arg(root)
            .arg("--token-file")
            .arg(root.join(".token"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.trim().strip_prefix("trajeto console: http://").unwrap_or_else(|| panic!("{line}"));
        let address = url.split_once('/').unwrap().0.parse().unwrap();
        Self { child, address }
    }

    /// `GET path` with the token: the status and the body, or `None` when no answer came
    /// within `wait`.
    fn get(&self, path: &str, wait: Duration) -> Option<(u16, String)> {
        let mut stream = TcpStream::connect_timeout(&self.address, wait).ok()?;
        stream.set_read_timeout(Some(wait)).unwrap();
        let request = format!(
            "GET {path} HTTP/1.1\r\nHost: {}\r\nAuthorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n",
            self.address
        );
        stream.write_all(request.as_bytes()).ok()?;
        let mut answer = String::new();
        stream.read_to_string(&mut answer).ok()?;
        let status = answer.split(' ').nth(1)?.parse().ok()?;
        Some((status, answer.split_once("\r\n\r\n")?.1.to_string()))
    }

    /// The CMK state, waiting (bounded) for an answer.
    fn cmk_state(&self, seconds: u64) -> Value {
        let end = Instant::now() + Duration::from_secs(seconds);
        loop {
            if let Some((200, body)) = self.get("/api/cmk/state", Duration::from_secs(5)) {
                return serde_json::from_str(&body).unwrap();
            }
            assert!(Instant::now() < end, "no CMK state within {seconds} s");
        }
    }

    /// Descriptors the server holds open now.
    fn open_fds(&self) -> usize {
        std::fs::read_dir(format!("/proc/{}/fd", self.child.id())).map_or(0, |d| d.count())
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The supervisor's link is up: a sample this cycle, no link fault, no stop.
fn assert_live(state: &Value, when: &str) {
    assert!(state["snapshot"].is_object(), "{when}: no sample: {state:#}");
    assert!(state["snapshot"]["link_fault"].is_null(), "{when}: {:#}", state["snapshot"]["link_fault"]);
    assert!(state["stop"].is_null(), "{when}: {:#}", state["stop"]);
}

#[test]
fn half_open_connections_do_not_take_the_rigs_link_down() {
    let dir = tempfile::tempdir().unwrap();
    let serve = Serve::start(dir.path(), &[]);
    let before = serve.cmk_state(30);
    assert_live(&before, "before");
    let cycle = |s: &Value| s["snapshot"]["cycle"].as_u64().unwrap();

    // Half of them send nothing, half a request line and no more.
    let mut flood = Vec::with_capacity(HALF_OPEN);
    let end = Instant::now() + Duration::from_secs(120);
    while flood.len() < HALF_OPEN {
        assert!(Instant::now() < end, "{} connections opened in 120 s", flood.len());
        let Ok(mut stream) = TcpStream::connect_timeout(&serve.address, Duration::from_secs(1)) else { continue };
        if flood.len() % 2 == 1 {
            let _ = stream.write_all(b"GET /api/info HTTP/1.1\r\nHost: x\r\n");
        }
        flood.push(stream);
    }
    let fds = serve.open_fds();
    assert!(fds + 128 < OPEN_FILES, "the server holds {fds} descriptors of {OPEN_FILES}");
    let during = serve.cmk_state(120);
    assert_live(&during, "during");
    assert!(cycle(&during) > cycle(&before), "the loop runs");
    assert!(serve.open_fds() + 128 < OPEN_FILES, "the server holds {} descriptors", serve.open_fds());

    drop(flood);
    let answer = serve.get("/api/info", Duration::from_secs(30));
    assert_eq!(answer.map(|a| a.0), Some(200), "a fresh request after them");
    // The loop goes on: a later cycle within a bounded wait, the link still up.
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let after = serve.cmk_state(30);
        assert_live(&after, "after");
        if cycle(&after) > cycle(&during) {
            break;
        }
        assert!(Instant::now() < end, "the loop stands at cycle {}", cycle(&after));
    }
}

#[test]
fn serve_guards_with_a_kraft_cell_given_and_the_built_in_one_otherwise() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let examples = dir.path().join("examples/cells");
    copy_dir(&root.join("examples/cells"), &examples);
    let cases = [
        (vec![], "examples/cells/kraft.toml (built in)"),
        (vec!["--cell", "examples/cells/kraft.toml"], "examples/cells/kraft.toml"),
        (vec!["--cell", "examples/cells/simulation3.toml"], "examples/cells/kraft.toml (built in)"),
    ];
    for (args, cell) in cases {
        let serve = Serve::start(dir.path(), &args);
        assert_eq!(serve.cmk_state(30)["cell"], cell, "{args:?}");
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}
