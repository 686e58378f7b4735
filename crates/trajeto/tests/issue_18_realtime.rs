//! `run`'s real-time options against a `trajeto rig` process: a priority the system refuses
//! stops the command with the reason and how to allow it (the arm never moves), and a granted
//! one puts the control loop's thread, and only it, under SCHED_FIFO on the CPU asked.

mod common;
mod rig_process;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{plan_rectangle, stderr};
use rig_process::{Killed, RigProcess};

/// The effective user id, from `/proc/self/status`.
fn euid() -> u32 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line = status.lines().find(|l| l.starts_with("Uid:")).expect("a Uid line");
    line.split_whitespace().nth(2).and_then(|n| n.parse().ok()).expect("an effective uid")
}

/// `trajeto ARGS…` in `dir`, without the privileges that allow real-time scheduling: no
/// real-time limit and, as root, no capabilities (so CAP_SYS_NICE does not lift the limit).
fn unprivileged(dir: &Path, args: &[&str]) -> Command {
    let mut command = Command::new("prlimit");
    if euid() == 0 {
        command = Command::new("setpriv");
        command.args(["--bounding-set=-all", "--inh-caps=-all", "prlimit"]);
    }
    command.args(["--rtprio=0:0", "--memlock=0:0", env!("CARGO_BIN_EXE_trajeto")]).args(args).current_dir(dir);
    command
}

#[test]
fn a_refused_priority_or_memory_lock_stops_the_run_with_how_to_allow_it() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let trajectory = plan_rectangle(dir.path()).display().to_string();
    let rig = RigProcess::start(&[]);
    let url = rig.url();
    let cases: [(&str, &[&str]); 2] = [
        ("--rt-priority", &["SCHED_FIFO priority 50 (--rt-priority) was refused", "ulimit -r", "CAP_SYS_NICE"]),
        ("--lock-memory", &["locking the memory (--lock-memory) was refused", "ulimit -l", "CAP_IPC_LOCK"]),
    ];
    for (option, pieces) in cases {
        let mut args = vec!["run", &trajectory, "--io", &url, "--io-timeout-ms", "400", option];
        if option == "--rt-priority" {
            args.push("50");
        }
        let o = unprivileged(dir.path(), &args).output().expect("trajeto runs");
        let text = stderr(&o);
        assert!(!o.status.success(), "{option}: a refused request must not run: {text}");
        for piece in pieces {
            assert!(text.contains(piece), "{option}: `{piece}` missing from: {text}");
        }
    }
    // The refusals are the options' own: without them, the same unprivileged run is driven
    // (it completes, or its arm is stopped by the safety layer: exit 5, not a refusal).
    let o = unprivileged(dir.path(), &["run", &trajectory, "--io", &url, "--io-timeout-ms", "400", "--speed", "100"])
        .output()
        .expect("trajeto runs");
    assert!(matches!(o.status.code(), Some(0 | 5)), "the same run at normal priority: {}", stderr(&o));
}

/// The scheduling policy and allowed CPUs of `pid`'s thread named `name`, once it exists.
fn thread_scheduling(pid: u32, name: &str, within: Duration) -> Option<(u32, String)> {
    let deadline = Instant::now() + within;
    while Instant::now() < deadline {
        for task in std::fs::read_dir(format!("/proc/{pid}/task")).ok()?.flatten() {
            let comm = std::fs::read_to_string(task.path().join("comm")).unwrap_or_default();
            if comm.trim() != name {
                continue;
            }
            // Field 41 of stat is the policy (1: SCHED_FIFO); the name in field 2 has no spaces.
            let stat = std::fs::read_to_string(task.path().join("stat")).unwrap_or_default();
            let policy = stat.split_whitespace().nth(40).and_then(|p| p.parse().ok())?;
            let status = std::fs::read_to_string(task.path().join("status")).unwrap_or_default();
            let cpus = status.lines().find_map(|l| l.strip_prefix("Cpus_allowed_list:"))?.trim().to_string();
            return Some((policy, cpus));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}

#[test]
fn a_granted_priority_runs_the_loop_thread_under_fifo_on_the_cpu_asked() {
    // Whether this machine lets this user have a real-time priority at all.
    let allowed = Command::new("chrt").args(["-f", "10", "true"]).status().is_ok_and(|s| s.success());
    let dir = tempfile::tempdir().expect("a temporary directory");
    let trajectory = plan_rectangle(dir.path()).display().to_string();
    let rig = RigProcess::start(&[]);
    let url = rig.url();
    let args = ["run", &trajectory, "--io", &url, "--io-timeout-ms", "400", "--rt-priority", "10", "--cpu", "0"];
    let child = Command::new(env!("CARGO_BIN_EXE_trajeto"))
        .args(args)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("trajeto runs");
    let mut child = Killed(child);
    let seen = thread_scheduling(child.0.id(), "trajeto-control", Duration::from_secs(20));
    let mut main_policy = None;
    if allowed {
        main_policy = thread_scheduling(child.0.id(), "trajeto", Duration::from_secs(1)).map(|(p, _)| p);
    }
    let status = child.0.wait().expect("trajeto ends");
    let mut text = String::new();
    std::io::Read::read_to_string(&mut child.0.stderr.take().expect("stderr"), &mut text).expect("stderr");
    if allowed {
        // Driven: completed, or stopped by the safety layer (exit 5), not refused.
        assert!(matches!(status.code(), Some(0 | 5)), "a granted priority must run: {text}");
        assert_eq!(seen, Some((1, "0".to_string())), "the loop thread: SCHED_FIFO (1) on CPU 0");
        assert_eq!(main_policy, Some(0), "the main thread keeps normal scheduling");
    } else {
        assert!(!status.success() && text.contains("ulimit -r"), "refused here, and said how to allow it: {text}");
    }
}
