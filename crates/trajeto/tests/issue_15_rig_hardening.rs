//! Issue 15, item 4: nothing a client does stops the `trajeto rig` process. Out of file
//! descriptors (`prlimit`), past its connection cap, or fed malformed frames and random bytes,
//! it says so on stderr (`rig: …`) and in its `--log`, never panics, and answers the next
//! well-formed request. And a foreign client (pymodbus) sees a second master refused.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;
mod rig_process;

use std::io::Write;
use std::net::TcpStream;
use std::process::Command;
use std::time::Duration;

use rig_process::{RigProcess, answers, answers_again, py_script, python};

const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// `n` connections opened (those that open) and held.
fn connections(rig: &RigProcess, n: usize) -> Vec<TcpStream> {
    (0..n).filter_map(|_| TcpStream::connect_timeout(&rig.address, CONNECT_TIMEOUT).ok()).collect()
}

fn no_panic(rig: &RigProcess) {
    assert!(!rig.stderr.text().contains("panicked"), "{}", rig.stderr.text());
}

#[test]
fn a_rig_out_of_file_descriptors_says_so_and_serves_again() {
    let rig = RigProcess::with_nofile(64, &[]);
    let held = connections(&rig, 100);
    assert!(
        rig.stderr.wait_for("rig: accepting a connection failed (Too many open files", Duration::from_secs(10)),
        "{}",
        rig.stderr.text()
    );
    drop(held);
    assert!(answers_again(rig.address, Duration::from_secs(20)), "{}", rig.stderr.text());
    no_panic(&rig);
}

#[test]
fn connections_past_the_cap_are_closed_at_once_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("rig.jsonl");
    let rig = RigProcess::start(&["--log", log.to_str().unwrap()]);
    let held = connections(&rig, 40);
    assert_eq!(held.len(), 40);
    let said = "are open, the most served";
    let over = |text: &str| text.lines().filter(|l| l.starts_with("rig: ") && l.contains(said)).count();
    assert!(rig.stderr.wait_until(Duration::from_secs(10), |text| over(text) >= 8), "{}", rig.stderr.text());
    // 40 connections against a cap of 32: exactly 8 refused while they are held.
    assert_eq!(over(&rig.stderr.text()), 8, "{}", rig.stderr.text());
    drop(held);
    // The rig may see the first probe before the held connections' ends (a loaded machine):
    // that probe is refused and said too, and the next one answered.
    assert!(answers_again(rig.address, Duration::from_secs(10)));

    // The log is flushed every 100 ms.
    let events = |event: &str| {
        let lines = std::fs::read_to_string(&log).unwrap_or_default();
        lines
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter(|e| e["event"] == event)
            .count()
    };
    let end = std::time::Instant::now() + Duration::from_secs(5);
    while events("over_capacity") < 8 && std::time::Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(events("over_capacity") >= 8, "the log says it too");
    assert!(events("request") > 0, "the requests are logged as before");
}

fn hex(text: &str) -> Vec<u8> {
    text.split_whitespace().map(|b| u8::from_str_radix(b, 16).unwrap()).collect()
}

#[test]
fn malformed_frames_and_random_bytes_never_stop_the_rig() {
    let rig = RigProcess::start(&[]);
    let frames = [
        // Function 15, 100 coils in 1 byte: tokio-modbus 0.17's decoder panics on it.
        "00 01 00 00 00 08 01 0f 00 00 00 64 01 00",
        // Function 16, quantity 40000: `quantity * 2` overflows.
        "00 01 00 00 00 04 01 10 00 00 9c 40",
        // Truncated: the header promises more than comes.
        "00 01 00 00 00 06 01 04 00",
        "00 01 00",
        // A bad protocol id, lengths 0, 1 and 255.
        "00 01 00 07 00 06 01 04 00 00 00 10",
        "00 01 00 00 00 00 01",
        "00 01 00 00 00 01 01",
        "00 01 00 00 00 ff 01",
    ];
    for frame in frames {
        let mut stream = TcpStream::connect(rig.address).unwrap();
        let _ = stream.write_all(&hex(frame));
        drop(stream);
        assert!(answers(rig.address, Duration::from_secs(5)), "after {frame}: {}", rig.stderr.text());
    }
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    for burst in 0..100 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let bytes: Vec<u8> = state.to_le_bytes().iter().cycle().take(1 + (state % 64) as usize).copied().collect();
        let mut stream = TcpStream::connect(rig.address).unwrap();
        let _ = stream.write_all(&bytes);
        drop(stream);
        if burst % 10 == 9 {
            assert!(answers_again(rig.address, Duration::from_secs(5)), "after burst {burst}");
        }
    }
    assert!(rig.stderr.wait_for("rig: malformed request (function 15)", Duration::from_secs(5)));
    assert!(rig.stderr.text().contains("rig: closed the connection from 127.0.0.1:"));
    no_panic(&rig);
}

#[test]
fn a_foreign_second_master_is_refused_while_the_first_controls() {
    let rig = RigProcess::start(&[]);
    let (host, port) = rig.host_port();
    let o = Command::new(python()).arg(py_script("rig_masters.py")).args(["masters", &host, &port]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains("0 failed"), "{out}{}", String::from_utf8_lossy(&o.stderr));
    assert!(rig.stderr.wait_for("(exception 6)", Duration::from_secs(5)), "{}", rig.stderr.text());
}
