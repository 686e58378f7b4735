//! The supervisor's commands against `trajeto rig` processes on loopback ports: the register map
//! checked by a foreign Modbus client (pymodbus), `selftest` and `run` with their exit codes, and
//! a recording read back by the reference Python MCAP reader.
//!
//! The Python side runs in the test-only environment `scripts/pyenv` makes (`.ci/run` makes
//! it); without it these tests fail, saying so.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

use common::{plan_rectangle, root, run_in, stderr, stdout};

/// The test-only Python, or a failure that says how to make it.
fn python() -> PathBuf {
    let python = root().join("target/pyenv/bin/python");
    assert!(
        python.is_file(),
        "the test-only Python environment is missing: run scripts/pyenv (it makes target/pyenv with the pinned pymodbus and mcap)"
    );
    python
}

fn py(script: &str, args: &[&str]) -> Output {
    let script = root().join("crates/trajeto/tests/py").join(script);
    Command::new(python()).arg(script).args(args).output().expect("python runs")
}

/// A `trajeto rig` process on a free port, killed when dropped (and bounded in time anyway);
/// its watchdog is four times the default, as the link timeout below.
struct RigProcess {
    child: Child,
    address: String,
}

impl RigProcess {
    fn start(faults: &[&str]) -> Self {
        let mut args = vec!["rig", "--bind", "127.0.0.1:0", "--duration", "60", "--watchdog-ms", "2000"];
        for f in faults {
            args.extend(["--fault", f]);
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_trajeto"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the rig starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().expect("stdout")).read_line(&mut line).expect("the rig's address");
        let address = line.split_whitespace().last().expect("an address").to_string();
        Self { child, address }
    }

    fn url(&self) -> String {
        format!("modbus://{}", self.address)
    }
}

/// The Modbus timeout of these tests, ms: the tests share two cores with others, and a
/// late-scheduled thread must not pass for a cut cable.
const IO_TIMEOUT_MS: &str = "400";

/// `trajeto ARGS… --io URL --io-timeout-ms …` in `dir`.
fn cli(dir: &Path, args: &[&str], url: &str) -> Output {
    let mut all = args.to_vec();
    all.extend(["--io", url, "--io-timeout-ms", IO_TIMEOUT_MS]);
    run_in(dir, &all, "")
}

impl Drop for RigProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn a_foreign_modbus_client_finds_the_register_map() {
    let rig = RigProcess::start(&[]);
    let (host, port) = rig.address.rsplit_once(':').expect("host:port");
    let o = py("modbus_map.py", &[host, port]);
    assert!(o.status.success(), "the register map is wrong:\n{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("0 failed"));
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(stdout(o).trim()).unwrap_or_else(|e| panic!("{e}: {}{}", stdout(o), stderr(o)))
}

#[test]
fn run_completes_a_planned_trajectory_and_its_recording_reads_back() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let trajectory = plan_rectangle(dir.path());
    let rig = RigProcess::start(&[]);
    let url = rig.url();
    let o = run_in(
        dir.path(),
        &[
            "run",
            trajectory.to_str().expect("utf-8"),
            "--io",
            &url,
            "--speed",
            "100",
            "--gripper",
            "close",
            "--record",
            "run.mcap",
            "--json",
        ],
        "",
    );
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let j = json(&o);
    assert_eq!(j["result"], "completed");
    assert!(j["reason"].is_null());
    assert_eq!(j["points"], 153);
    // The guard checked against the cell the plan named (the Kraft's gripper and panel).
    assert!(j["cell"].as_str().is_some_and(|c| c.ends_with("kraft.toml")), "{j}");
    let errors = j["max_tracking_error_deg"].as_array().expect("six errors");
    assert_eq!(errors.len(), 6);
    assert!(errors.iter().all(|e| e.as_f64().is_some_and(|e| e < 6.0)), "{j}");
    assert!(j["duration_s"].as_f64().is_some_and(|t| t > 3.0));
    // The lifecycle from the connection to the run's end (issue 18, item 4).
    let steps: Vec<(&str, &str)> = j["lifecycle"]
        .as_array()
        .expect("the lifecycle's changes")
        .iter()
        .map(|c| (c["from"].as_str().unwrap_or("?"), c["to"].as_str().unwrap_or("?")))
        .collect();
    assert_eq!(steps, [("unconfigured", "inactive"), ("inactive", "active")], "{j}");
    let o = py("mcap_read.py", &[dir.path().join("run.mcap").to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let counts: serde_json::Value = serde_json::from_str(stdout(&o).trim()).expect("counts");
    assert!(counts["/cmk/state"].as_u64().is_some_and(|n| n > 300), "{counts}");
    assert!(counts["/cmk/command"].as_u64().is_some_and(|n| n >= 2), "{counts}");
}

#[test]
fn selftest_and_run_exit_codes_on_a_good_and_a_faulty_rig() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let good = RigProcess::start(&[]);
    let o = cli(dir.path(), &["selftest", "--json"], &good.url());
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let j = json(&o);
    assert_eq!(j["ok"], true);
    assert_eq!(j["analog"].as_array().map(Vec::len), Some(16));
    assert_eq!(j["digital"].as_array().map(Vec::len), Some(16));
    assert_eq!(j["analog"][0]["channel"], 0);
    assert!(j["analog"][0]["max_error_lsb"].is_number());

    let broken = RigProcess::start(&["broken-channel=4"]);
    let o = cli(dir.path(), &["selftest", "--json"], &broken.url());
    assert_eq!(o.status.code(), Some(6), "{}{}", stdout(&o), stderr(&o));
    let j = json(&o);
    assert_eq!(j["ok"], false);
    let failing: Vec<u64> = j["analog"]
        .as_array()
        .expect("channels")
        .iter()
        .filter(|a| a["ok"] == false)
        .filter_map(|a| a["channel"].as_u64())
        .collect();
    assert_eq!(failing, [4]);

    let trajectory = plan_rectangle(dir.path());
    let o = cli(dir.path(), &["run", trajectory.to_str().expect("utf-8"), "--json"], &broken.url());
    assert_eq!(o.status.code(), Some(5), "{}{}", stdout(&o), stderr(&o));
    let j = json(&o);
    assert_eq!(j["result"], "stopped");
    assert!(j["reason"].as_str().is_some_and(|r| r.contains("A/D channel 4")), "{j}");
    let last = j["lifecycle"].as_array().and_then(|l| l.last()).map(|c| c["to"].clone());
    assert_eq!(last, Some(serde_json::json!("error")), "a stopped run ends in error: {j}");

    // No device is a failed self-test too (issue 15, item 8): exit 6, and JSON that says why.
    let o = run_in(dir.path(), &["selftest", "--io", "modbus://127.0.0.1:1"], "");
    assert_eq!(o.status.code(), Some(6), "no device: {}", stderr(&o));
    assert!(stdout(&o).contains("cannot connect"), "{}", stdout(&o));
    let o = run_in(dir.path(), &["selftest", "--json", "--io", "modbus://127.0.0.1:1"], "");
    assert_eq!(o.status.code(), Some(6), "no device: {}", stderr(&o));
    let j = json(&o);
    assert_eq!(j["ok"], false);
    assert!(j["reason"].as_str().is_some_and(|r| r.contains("cannot connect")), "{j}");
}

#[test]
fn a_run_whose_header_names_no_cell_is_guarded_by_the_built_in_kraft_cell() {
    use trajeto_plan::trajectory::{Header, RefStyle, Trajectory};
    let dir = tempfile::tempdir().expect("a temporary directory");
    let home = [0.0, 60.0, -100.0, 40.0, 0.0, 0.0];
    let mut nudged = home;
    nudged[0] = 5.0;
    let bare = Trajectory::new(Header::named("bare"), vec![home, nudged]);
    bare.write_ref(&dir.path().join("bare.ref"), RefStyle::Legacy).expect("written");
    let rig = RigProcess::start(&[]);
    let o = cli(dir.path(), &["run", "bare.ref", "--speed", "100", "--json"], &rig.url());
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let j = json(&o);
    assert_eq!(j["cell"], "examples/cells/kraft.toml (built in)", "{j}");
}
