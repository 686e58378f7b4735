//! `trajeto serve`: one line with the address and token on standard output, a file outside
//! the root refused at start, a warning when listening beyond this machine.

#![allow(clippy::unwrap_used)] // in the helpers too: a failure there is the test failing

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};

fn trajeto() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trajeto"))
}

/// `trajeto serve` on `bind` over `root`, and the first line it printed.
fn serve(bind: &str, root: &std::path::Path) -> (Child, String) {
    let mut child = trajeto()
        .args(["serve", "--bind", bind, "--root"])
        .arg(root)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    (child, line)
}

#[test]
fn serve_prints_its_address_with_the_token_and_serves() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, line) = serve("127.0.0.1:0", dir.path());
    let url = line.trim().strip_prefix("trajeto console: http://").unwrap_or_else(|| panic!("{line}"));
    let (address, token) = url.split_once("/?token=").unwrap();
    assert_eq!(token.len(), 64, "a 256-bit token in hex");
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    write!(stream, "GET /api/info?token={token} HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n").unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    assert!(answer.contains("\"robot\":\"manutec-r3\"") && answer.contains("\"points\":813"), "the demo: {answer}");
}

#[test]
fn a_file_outside_the_root_is_refused_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let output = trajeto()
        .args(["serve", "--bind", "127.0.0.1:0", "--open", "/etc/passwd", "--root"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(output.stdout.is_empty(), "no address printed");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("/etc/passwd: outside the directory"), "{stderr}");
}

#[test]
fn listening_on_every_interface_is_said_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, line) = serve("0.0.0.0:0", dir.path());
    child.kill().unwrap();
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    child.wait().unwrap();
    assert!(stderr.contains("reachable from the network"), "{stderr}");
    assert!(line.starts_with("trajeto console: http://0.0.0.0:"), "{line}");
}
