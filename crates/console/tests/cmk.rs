//! The CMK routes over real HTTP on 127.0.0.1, against a console whose supervisor drives a
//! virtual rig through the real Modbus driver: operators and the lock, modes and jogs, the
//! emergency stop on the rig's lines, files inside the root, bad input answered 4xx, and a
//! server that stops its loop (every line dropped) when it stops.
//!
//! The loop and the rig run in real time on a shared machine: each test waits for states with
//! generous bounds, and the tests take turns.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use std::net::SocketAddr;
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::{get, post};
use serde_json::{Value, json};
use trajeto_console::{CmkConfig, Config, Console, IoLink};
use trajeto_control::rig::{Rig, RigConfig};
use trajeto_kin::Robot;

/// One real-time bench at a time: each is a rig and a control loop on their own clocks.
static BENCH: Mutex<()> = Mutex::new(());

/// The coils the loop drives: the KMC line and the pressure enable.
const DRIVEN_COILS: u16 = 0b11;

struct Bench {
    address: SocketAddr,
    rig: Rig,
    console: common::Served,
    _turn: std::sync::MutexGuard<'static, ()>,
}

impl Bench {
    /// A rig of the test's own (so the test sees its true state; its watchdog long, so that
    /// only the loop drops its lines) and a console over `root` driving it.
    fn start(root: &Path) -> Self {
        Self::start_with(root, |cmk| cmk)
    }

    /// [`Bench::start`], the supervisor's settings changed by `adjust`.
    fn start_with(root: &Path, adjust: impl FnOnce(CmkConfig) -> CmkConfig) -> Self {
        let turn = BENCH.lock().unwrap_or_else(|p| p.into_inner());
        let robot = Robot::builtin("kraft").unwrap();
        let rig_config = RigConfig { watchdog_ms: 5000, ..RigConfig::for_robot(&robot) };
        let rig = Rig::start("127.0.0.1:0".parse().unwrap(), &robot, rig_config, None).unwrap();
        let cmk = adjust(CmkConfig {
            request_timeout: Duration::from_millis(250),
            ..CmkConfig::new(IoLink::Modbus(rig.address()))
        });
        let config = Config {
            bind: "127.0.0.1:0".parse().unwrap(),
            root: root.to_path_buf(),
            cmk: Some(cmk),
            ..Config::new(common::token(root))
        };
        let console = common::Served::start(config);
        Self { address: console.address, rig, console, _turn: turn }
    }

    fn join(&self, name: &str) -> String {
        let answer = post(self.address, "/api/cmk/operators", &json!({ "name": name }).to_string());
        assert_eq!(answer.status, 200, "{}", answer.body);
        answer.json()["operator"].as_str().unwrap().to_string()
    }

    /// A command: its status and body.
    fn command(&self, operator: &str, lock: Option<&str>, command: Value) -> (u16, Value) {
        let mut body = command;
        body["operator"] = json!(operator);
        if let Some(lock) = lock {
            body["lock"] = json!(lock);
        }
        let answer = post(self.address, "/api/cmk/command", &body.to_string());
        (answer.status, answer.json())
    }

    fn ok(&self, operator: &str, lock: Option<&str>, command: Value) -> Value {
        let (status, body) = self.command(operator, lock, command.clone());
        assert_eq!(status, 200, "{command}: {body}");
        body
    }

    fn state(&self) -> Value {
        let answer = get(self.address, "/api/cmk/state");
        assert_eq!(answer.status, 200, "{}", answer.body);
        answer.json()
    }

    /// `name` joins and takes the lock: their token and the lock's.
    fn holder(&self, name: &str) -> (String, String) {
        let operator = self.join(name);
        let lock = self.ok(&operator, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
        (operator, lock)
    }

    /// `name` joins, takes the lock and switches to keyboard mode: the rig driven and
    /// pressurised. Their token and the lock's.
    fn drive(&self, name: &str) -> (String, String) {
        let (operator, lock) = self.holder(name);
        self.ok(&operator, Some(&lock), json!({ "op": "set_mode", "mode": "keyboard" }));
        self.wait(10.0, &operator, &lock, |s| s["mode"] == "keyboard" && s["lines"]["pressure_ok"] == true);
        assert_eq!(self.rig.state().coils & DRIVEN_COILS, DRIVEN_COILS, "the rig is driven and pressurised");
        (operator, lock)
    }

    /// Waits (bounded) for the rig's own lines to be down: no coil driven, no pressure.
    fn wait_rig_stopped(&self) {
        let end = Instant::now() + Duration::from_secs(10);
        while (self.rig.state().coils & DRIVEN_COILS != 0 || self.rig.state().pressurised) && Instant::now() < end {
            std::thread::sleep(Duration::from_millis(20));
        }
        let state = self.rig.state();
        assert!(state.coils & DRIVEN_COILS == 0 && !state.pressurised, "the rig's lines are down: {state:?}");
    }

    /// The first state within `seconds` that satisfies `until`, heartbeating `lock` meanwhile.
    fn wait(&self, seconds: f64, operator: &str, lock: &str, until: impl Fn(&Value) -> bool) -> Value {
        let end = Instant::now() + Duration::from_secs_f64(seconds);
        let mut last = Value::Null;
        while Instant::now() < end {
            self.command(operator, Some(lock), json!({ "op": "heartbeat" }));
            last = self.state();
            if until(&last) {
                return last;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        panic!("not within {seconds} s; last state: {last:#}");
    }

    /// Stops the server; it stops the loop on its way out.
    fn stop(&mut self) {
        self.console.stop();
    }
}

impl Drop for Bench {
    fn drop(&mut self) {
        self.stop();
    }
}

fn root() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn joint(state: &Value, i: usize) -> f64 {
    state["snapshot"]["slave_deg"][i].as_f64().unwrap()
}

#[test]
fn a_console_without_a_supervisor_says_so() {
    let dir = root();
    let config = Config {
        bind: "127.0.0.1:0".parse().unwrap(),
        root: dir.path().into(),
        ..Config::new(common::token(dir.path()))
    };
    let console = Console::new(config).unwrap();
    let address = console.address();
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        runtime.block_on(console.run()).unwrap();
    });
    let answer = get(address, "/api/cmk/state");
    assert_eq!(answer.status, 404);
    assert!(answer.body.contains("--io"), "{}", answer.body);
    assert_eq!(get(address, "/api/info").json()["cmk"], Value::Null);
}

#[test]
fn the_lock_holder_jogs_the_others_watch_and_any_operator_stops_the_arm() {
    let dir = root();
    let bench = Bench::start(dir.path());
    assert!(get(bench.address, "/api/info").json()["cmk"].as_str().unwrap().starts_with("modbus://"));
    let ana = bench.join("ana");
    let rui = bench.join("rui");
    assert_eq!(post(bench.address, "/api/cmk/operators", r#"{"name":"ana"}"#).status, 409, "names are unique");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    let (status, body) = bench.command(&rui, None, json!({ "op": "take_lock" }));
    assert_eq!(status, 409, "{body}");
    assert!(body["message"].as_str().unwrap().contains("ana"), "{body}");
    let (status, _) = bench.command(&rui, None, json!({ "op": "set_mode", "mode": "keyboard" }));
    assert_eq!(status, 403, "a watcher cannot command");

    bench.ok(&ana, Some(&lock), json!({ "op": "set_mode", "mode": "keyboard" }));
    let start = bench.wait(10.0, &ana, &lock, |s| s["mode"] == "keyboard" && s["lines"]["pressure_ok"] == true);
    assert_eq!(start["holder"]["name"], "ana");
    bench.ok(&ana, Some(&lock), json!({ "op": "jog", "jog": { "space": "joint", "joint": 0, "step_deg": 5.0 } }));
    let q0 = joint(&start, 0);
    bench.wait(15.0, &ana, &lock, |s| (joint(s, 0) - q0 - 5.0).abs() < 0.5);
    assert_eq!(bench.rig.state().coils & DRIVEN_COILS, DRIVEN_COILS, "the rig is driven and pressurised");

    // Any operator stops the arm: latched, every line down, until the holder resets it.
    bench.ok(&rui, None, json!({ "op": "emergency_stop" }));
    let stopped = bench.wait(10.0, &ana, &lock, |s| s["stop"]["emergency"] == true);
    assert!(stopped["stop"]["text"].as_str().unwrap().contains("operator"), "{stopped:#}");
    let end = Instant::now() + Duration::from_secs(5);
    while bench.rig.state().pressurised && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!bench.rig.state().pressurised, "the rig's pressure is off");
    assert!(stopped["events"].as_array().unwrap().iter().any(|e| e["alarm"] == true));
    bench.ok(&ana, Some(&lock), json!({ "op": "reset_emergency" }));
    bench.wait(10.0, &ana, &lock, |s| s["stop"].is_null());
    bench.ok(&ana, Some(&lock), json!({ "op": "release_lock" }));
    let (status, _) = bench.command(&ana, Some(&lock), json!({ "op": "heartbeat" }));
    assert_eq!(status, 403, "a released lock is void");
}

#[test]
fn serve_ros_records_the_joint_states_beside_the_json_channels() {
    let dir = root();
    let bench = Bench::start_with(dir.path(), |cmk| CmkConfig { ros: true, ..cmk });
    let ana = bench.join("ana");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    bench.ok(&ana, Some(&lock), json!({ "op": "start_recording", "path": "ros.mcap" }));
    let from = bench.wait(5.0, &ana, &lock, |s| s["recording"] == "ros.mcap")["snapshot"]["cycle"].as_u64().unwrap();
    bench.wait(5.0, &ana, &lock, |s| s["snapshot"]["cycle"].as_u64() > Some(from + 20));
    bench.ok(&ana, Some(&lock), json!({ "op": "stop_recording" }));
    let bytes = std::fs::read(dir.path().join("ros.mcap")).unwrap();
    let mut joint_states = 0;
    let mut topics = std::collections::BTreeSet::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        joint_states += usize::from(message.channel.topic == "/joint_states");
        topics.insert(message.channel.topic.clone());
    }
    assert!(joint_states >= 20, "{joint_states} joint states; topics {topics:?}");
    assert!(topics.contains("/cmk/state"), "{topics:?}");
}

#[test]
fn positions_recordings_and_runs_stay_inside_the_root() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let ana = bench.join("ana");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    let lock = lock.as_str();
    bench.ok(&ana, Some(lock), json!({ "op": "start_recording", "path": "run.mcap" }));
    bench.wait(5.0, &ana, lock, |s| s["recording"] == "run.mcap");
    bench.ok(&ana, Some(lock), json!({ "op": "record_position", "path": "here.ref" }));
    assert!(dir.path().join("here.ref").is_file());
    let answer = bench.ok(&ana, Some(lock), json!({ "op": "record_point", "path": "points.ref" }));
    assert_eq!(answer["points"], 1);
    let answer = bench.ok(&ana, Some(lock), json!({ "op": "record_point", "path": "points.ref" }));
    assert_eq!(answer["points"], 2);
    // A run of the position just recorded, with a gripper instruction after it.
    let tasks = json!([{ "path": "here.ref", "gripper": "open" }]);
    bench.ok(&ana, Some(lock), json!({ "op": "run", "tasks": tasks, "speed_percent": 50 }));
    let done = bench.wait(30.0, &ana, lock, |s| !s["run"].is_null());
    assert_eq!(done["run"]["end"]["end"], "completed", "{done:#}");
    let answer = bench.ok(&ana, Some(lock), json!({ "op": "stop_recording" }));
    assert!(answer["message"].as_str().unwrap().starts_with("run.mcap"), "{answer}");
    assert!(std::fs::metadata(dir.path().join("run.mcap")).unwrap().len() > 0);

    // Outside the root, or the wrong kind of file: refused, nothing written.
    for (op, path) in
        [("record_position", "../escaped.ref"), ("start_recording", "/tmp/escaped.mcap"), ("record_point", "x.txt")]
    {
        let (status, body) = bench.command(&ana, Some(lock), json!({ "op": op, "path": path }));
        assert!((400..500).contains(&status), "{op} {path}: {status} {body}");
    }
    assert!(!dir.path().parent().unwrap().join("escaped.ref").exists());
    let (status, _) = bench.command(&ana, Some(lock), json!({ "op": "run", "tasks": [{ "path": "missing.ref" }] }));
    assert_eq!(status, 404);
}

#[test]
fn bad_commands_are_answered_4xx_with_a_message() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let ana = bench.join("ana");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    let lock = Some(lock.as_str());
    let cases = [
        (json!({ "op": "fly" }), 400, "bad_json"),
        (json!({ "op": "set_mode", "mode": "warp" }), 400, "bad_json"),
        (json!({ "op": "set_mode", "mode": "automatic" }), 400, "bad_value"),
        (json!({ "op": "run", "tasks": [] }), 400, "bad_value"),
        (json!({ "op": "run", "tasks": [{ "path": "a.ref" }], "speed_percent": 5 }), 400, "bad_value"),
        (json!({ "op": "gamepad", "axes": [f64::MAX, 0.0], "settings": { "deadband": 2.0 } }), 400, "bad_value"),
        (json!({ "op": "gamepad", "axes": [0.0], "settings": { "linear_mm_s": 1e4 } }), 400, "bad_value"),
        (
            json!({ "op": "velocity", "velocity": { "linear_mm_s": [1e9, 0, 0], "angular_deg_s": [0, 0, 0] } }),
            400,
            "bad_value",
        ),
        (json!({ "op": "record_trajectory", "path": "t.ref", "min_change_deg": -1.0 }), 400, "bad_value"),
        (json!({ "op": "record_position", "path": "t.txt" }), 400, "wrong_extension"),
        (json!({ "op": "calibration_record" }), 400, "no_wizard"),
        (json!({ "op": "calibration_load", "path": "missing.json" }), 404, "no_file"),
        (
            json!({ "op": "master", "target": { "joints_deg": [1e9, 0, 0, 0, 0, 0], "gripper_percent": 0 } }),
            400,
            "bad_value",
        ),
        (json!({ "op": "self_test", "tolerance_lsb": -1.0 }), 400, "bad_value"),
        (json!({ "op": "self_test", "tolerance_lsb": 1000.0 }), 400, "bad_value"),
        (json!({ "op": "stop_recording" }), 409, "not_recording"),
    ];
    for (command, expected, kind) in cases {
        let (status, body) = bench.command(&ana, lock, command.clone());
        assert_eq!(status, expected, "{command}: {body}");
        assert_eq!(body["kind"], kind, "{command}: {body}");
        assert!(!body["message"].as_str().unwrap().is_empty(), "{command}: {body}");
        assert!(body["params"].is_object() && body["category"].is_string(), "{command}: {body}");
    }
    let long = "x".repeat(100);
    assert_eq!(post(bench.address, "/api/cmk/operators", &json!({ "name": long }).to_string()).status, 400);
    // The server still serves, and the arm was never stopped by any of it.
    assert!(bench.state()["stop"].is_null());
}

#[test]
fn the_master_panel_and_the_calibration_wizard_drive_the_rig() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let ana = bench.join("ana");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    let state = bench.wait(5.0, &ana, &lock, |s| s["master_panel"] == true);
    let master: Vec<f64> = (0..6).map(|i| state["snapshot"]["master_deg"][i].as_f64().unwrap()).collect();
    let mut target = master.clone();
    target[0] += 4.0;
    let move_to = json!({ "op": "master", "target": { "joints_deg": target, "gripper_percent": 50.0 } });
    bench.ok(&ana, Some(&lock), move_to);
    bench.wait(10.0, &ana, &lock, |s| (s["snapshot"]["master_deg"][0].as_f64().unwrap() - target[0]).abs() < 0.5);
    // The wizard: one step recorded, then back, then cancelled.
    bench.ok(&ana, Some(&lock), json!({ "op": "calibration_start" }));
    let started = bench.wait(5.0, &ana, &lock, |s| !s["calibration"]["wizard"].is_null());
    assert_eq!(started["calibration"]["wizard"]["done"], 0);
    bench.ok(&ana, Some(&lock), json!({ "op": "calibration_record" }));
    bench.wait(5.0, &ana, &lock, |s| s["calibration"]["wizard"]["done"] == 1);
    bench.ok(&ana, Some(&lock), json!({ "op": "calibration_back" }));
    bench.wait(5.0, &ana, &lock, |s| s["calibration"]["wizard"]["done"] == 0);
    let (status, _) = bench.command(&ana, Some(&lock), json!({ "op": "calibration_finish", "path": "cal.json" }));
    assert_eq!(status, 400, "an unfinished calibration is not saved");
    assert!(!dir.path().join("cal.json").exists());
    bench.ok(&ana, Some(&lock), json!({ "op": "calibration_cancel" }));
    // The master's pressure-cut switch is an emergency stop.
    bench.ok(&ana, None, json!({ "op": "master_cut", "pressed": true }));
    let stopped = bench.wait(10.0, &ana, &lock, |s| s["stop"]["emergency"] == true);
    assert!(stopped["stop"]["text"].as_str().unwrap().contains("switch"), "{stopped:#}");
    assert_eq!(stopped["lines"]["master_cut"], true);
}

#[test]
fn stopping_the_server_stops_the_loop_and_drops_every_line() {
    let dir = root();
    let mut bench = Bench::start(dir.path());
    let ana = bench.join("ana");
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    bench.ok(&ana, Some(&lock), json!({ "op": "set_mode", "mode": "keyboard" }));
    bench.wait(10.0, &ana, &lock, |s| s["lines"]["pressure_ok"] == true);
    assert_eq!(bench.rig.state().coils & DRIVEN_COILS, DRIVEN_COILS);
    let requests = bench.rig.state().requests;
    let started = Instant::now();
    bench.stop();
    // The loop's last write, not the rig's watchdog (5 s), dropped the lines.
    let state = bench.rig.state();
    assert_eq!(state.coils, 0, "{state:?}");
    assert!(!state.pressurised && !state.watchdog_tripped, "{state:?}");
    assert!(started.elapsed() < Duration::from_secs(4), "stopped in {:?}", started.elapsed());
    // And nothing talks to the rig after.
    let after = bench.rig.state().requests;
    assert!(after > requests);
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(bench.rig.state().requests, after, "the loop is gone");
}

/// The supervisor's cell when the console names none: the built-in Kraft cell, checked here with
/// the exact engine at the guard's margin.
struct Guarded {
    project: trajeto_app::Project,
    body: trajeto_scene::PosedBody,
    margin_mm: f64,
}

impl Guarded {
    fn new() -> Self {
        let cell = trajeto_app::kraft_cell().unwrap();
        let robot = Robot::builtin("kraft").unwrap();
        let source: std::sync::Arc<dyn trajeto_io::Source> = std::sync::Arc::new(trajeto_io::Memory::new());
        let project = trajeto_app::Project::new(source, "kraft", robot, cell);
        let margin_mm = trajeto_control::SafetyConfig::default().collision_margin_mm;
        Self { project, body: trajeto_scene::PosedBody::new(), margin_mm }
    }

    /// The arm at `q_deg` comes within the margin of the cell or itself (the exact engine).
    fn touches(&mut self, q_deg: [f64; 6]) -> bool {
        let tests = self.project.automatic_tests();
        let q = q_deg.map(f64::to_radians);
        self.project.checker().any_contact_with(
            &mut self.body,
            &q,
            &tests,
            self.margin_mm,
            trajeto_scene::Engine::Exact,
        )
    }

    /// Samples the rig's true joints until the state satisfies `until` (within `seconds`,
    /// heartbeating), asserting at each sample that the arm is clear of the cell; the last state.
    fn watch(&mut self, bench: &Bench, seconds: f64, who: (&str, &str), until: impl Fn(&Value) -> bool) -> Value {
        let end = Instant::now() + Duration::from_secs_f64(seconds);
        loop {
            let q = bench.rig.state().slave_deg;
            assert!(!self.touches(q), "the rig's arm at {q:?} is within {} mm of the cell", self.margin_mm);
            bench.command(who.0, Some(who.1), json!({ "op": "heartbeat" }));
            let state = bench.state();
            if until(&state) {
                return state;
            }
            assert!(Instant::now() < end, "not within {seconds} s; last state: {state:#}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// After a stop: the rig's arm settles (bounded), clear of the cell.
    fn settled_clear(&mut self, bench: &Bench) {
        let end = Instant::now() + Duration::from_secs(10);
        while bench.rig.state().slave_speed_deg_s.iter().any(|v| v.abs() > 0.1) && Instant::now() < end {
            let q = bench.rig.state().slave_deg;
            assert!(!self.touches(q), "the rig's arm at {q:?} came within {} mm of the cell", self.margin_mm);
            std::thread::sleep(Duration::from_millis(20));
        }
        let q = bench.rig.state().slave_deg;
        assert!(!self.touches(q), "the rig's arm rests at {q:?}, within {} mm of the cell", self.margin_mm);
    }
}

/// The stop's kind, as the snapshot serialises the reason.
fn stop_kind(state: &Value) -> &str {
    state["snapshot"]["stop"]["reason"]["reason"].as_str().unwrap_or("")
}

/// A collision stop names what would touch: one of the arm's or the gripper's parts, and one
/// of the panel's (or the arm's own).
fn assert_names_the_parts(state: &Value) {
    let parts = &state["snapshot"]["stop"]["reason"]["parts"];
    let names: Vec<&str> = (0..2).filter_map(|i| parts[i].as_str()).collect();
    assert_eq!(names.len(), 2, "{parts}");
    let moving = |n: &str| n.starts_with("link") || n.to_lowercase().contains("garra");
    assert!(names.iter().any(|n| moving(n)), "a part of the arm or the gripper: {names:?}");
    assert!(names.iter().all(|n| !n.is_empty()), "{names:?}");
}

#[test]
fn the_supervisor_guards_the_built_in_kraft_cell() {
    let dir = root();
    let bench = Bench::start(dir.path());
    assert_eq!(bench.state()["cell"], "examples/cells/kraft.toml (built in)");
}

#[test]
fn jogging_the_kraft_toward_the_panel_ends_in_a_collision_stop_before_it_touches() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let mut cell = Guarded::new();
    assert!(!cell.touches(bench.rig.state().slave_deg), "home is clear of the panel");
    let (ana, lock) = bench.drive("ana");
    let x0 = bench.state()["snapshot"]["tcp"][0].as_f64().unwrap();
    // Along +x (world) 10 mm a key press, each step waited for, until the guard stops the arm.
    let jog = json!({ "op": "jog", "jog": { "space": "cartesian", "axis": 0, "step": 10.0, "frame": "world" } });
    let mut stopped = None;
    for _ in 0..40 {
        let before = bench.state()["snapshot"]["reference_deg"].clone();
        bench.command(&ana, Some(&lock), jog.clone());
        let state = cell.watch(&bench, 20.0, (&ana, &lock), |s| {
            !s["snapshot"]["stop"].is_null() || (s["snapshot"]["reference_deg"] != before && joints_settled(s))
        });
        if !state["snapshot"]["stop"].is_null() {
            stopped = Some(state);
            break;
        }
    }
    let stopped = stopped.expect("40 steps of 10 mm toward the panel, and no stop");
    assert_eq!(stop_kind(&stopped), "collision", "{stopped:#}");
    assert_names_the_parts(&stopped);
    let x = stopped["snapshot"]["tcp"][0].as_f64().unwrap();
    assert!(x - x0 > 50.0, "the arm came toward the panel before it stopped: x {x0:.1} → {x:.1}");
    cell.settled_clear(&bench);
}

/// The rig's arm has caught up with its reference.
/// Waits until the keyboard mode's reference has reached its target (it moves there at the jog
/// speed: equal in two states in a row) and the joints have settled on it.
fn wait_at_rest(bench: &Bench, who: (&str, &str)) {
    let last = std::cell::RefCell::new(Value::Null);
    bench.wait(20.0, who.0, who.1, |s| {
        let reference = s["snapshot"]["reference_deg"].clone();
        let still = *last.borrow() == reference;
        *last.borrow_mut() = reference;
        still && joints_settled(s)
    });
}

fn joints_settled(state: &Value) -> bool {
    (0..6).all(|i| {
        let reference = state["snapshot"]["reference_deg"][i].as_f64().unwrap();
        (joint(state, i) - reference).abs() < 0.3
    })
}

#[test]
fn an_automatic_run_through_the_panel_ends_in_a_collision_stop_before_it_touches() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let mut cell = Guarded::new();
    let (ana, lock) = bench.drive("ana");
    // From where the arm is, straight in joint space to a pose whose flange is in the panel's
    // plate (x 897 mm at z 583 mm).
    let from = bench.rig.state().slave_deg;
    let to = [0.0, 20.0, -20.0, 0.0, 0.0, 0.0];
    assert!(cell.touches(to), "the run's end is inside the panel");
    let points: Vec<[f64; 6]> =
        (0..=100).map(|k| std::array::from_fn(|i| from[i] + (to[i] - from[i]) * k as f64 / 100.0)).collect();
    let through = trajeto_plan::trajectory::Trajectory::new(trajeto_plan::trajectory::Header::named("through"), points);
    through.write_ref(&dir.path().join("through.ref"), trajeto_plan::trajectory::RefStyle::Legacy).unwrap();
    bench.ok(&ana, Some(&lock), json!({ "op": "run", "tasks": [{ "path": "through.ref" }], "speed_percent": 50 }));
    let stopped = cell.watch(&bench, 60.0, (&ana, &lock), |s| !s["snapshot"]["stop"].is_null() || !s["run"].is_null());
    assert_eq!(stop_kind(&stopped), "collision", "{stopped:#}");
    assert_names_the_parts(&stopped);
    cell.settled_clear(&bench);
    let ended = bench.wait(10.0, &ana, &lock, |s| !s["run"].is_null());
    assert_ne!(ended["run"]["end"]["end"], "completed", "{ended:#}");
}

#[test]
fn after_a_thousand_joins_and_leaves_a_client_with_no_operator_stops_the_arm() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let (ana, lock) = bench.drive("ana");
    let beat = || bench.ok(&ana, Some(&lock), json!({ "op": "heartbeat" }));
    for k in 0..1000 {
        let answer = post(bench.address, "/api/cmk/operators", "{}");
        assert_eq!(answer.status, 200, "join {k}: {}", answer.body);
        let operator = answer.json()["operator"].as_str().unwrap().to_string();
        bench.ok(&operator, None, json!({ "op": "leave" }));
        if k % 50 == 0 {
            beat();
        }
    }
    bench.wait(5.0, &ana, &lock, |s| s["operators"] == 1);
    // More joins than the table holds, none leaving: the longest idle make room.
    let max = CmkConfig::new(IoLink::VirtualRig).max_operators;
    for k in 0..max + 100 {
        assert_eq!(post(bench.address, "/api/cmk/operators", "{}").status, 200, "join {k}");
        if k % 50 == 0 {
            beat();
        }
    }
    let state = bench.state();
    assert!(state["operators"].as_u64().unwrap() <= max as u64, "{}", state["operators"]);
    assert_eq!(state["holder"]["name"], "ana", "the lock holder stays");
    assert_eq!(bench.rig.state().coils & DRIVEN_COILS, DRIVEN_COILS, "still driven and pressurised");

    // A fresh client, no operator: accepted and acted on, on the rig's own lines.
    let answer = post(bench.address, "/api/cmk/command", r#"{"op":"emergency_stop"}"#);
    assert_eq!(answer.status, 200, "{}", answer.body);
    bench.wait_rig_stopped();
    let stopped = bench.wait(10.0, &ana, &lock, |s| s["stop"]["emergency"] == true);
    assert!(stopped["stop"]["text"].as_str().unwrap().contains("operator"), "{stopped:#}");
    // An unknown operator's stop is accepted too.
    let answer = post(bench.address, "/api/cmk/command", r#"{"operator":"not-an-operator","op":"emergency_stop"}"#);
    assert_eq!(answer.status, 200, "{}", answer.body);
    bench.ok(&ana, Some(&lock), json!({ "op": "reset_emergency" }));
    bench.wait(10.0, &ana, &lock, |s| s["stop"].is_null());
}

#[test]
fn an_operator_lives_while_its_page_socket_is_open_and_goes_with_it() {
    let dir = root();
    let lease = Duration::from_millis(500);
    let bench = Bench::start_with(dir.path(), |cmk| CmkConfig { operator_lease: lease, ..cmk });
    let page = bench.join("page");
    let script = bench.join("script");
    let socket = common::websocket_saying(bench.address, "/api/cmk/ws", &json!({ "operator": page }).to_string());
    let operators = |state: &Value| state["operators"].as_u64().unwrap();
    // The script sends nothing: forgotten after its lease; the page, whose socket is open, stays.
    let end = Instant::now() + Duration::from_secs(10);
    while operators(&bench.state()) != 1 {
        assert!(Instant::now() < end, "the script was not forgotten: {}", bench.state());
        std::thread::sleep(Duration::from_millis(20));
    }
    let (status, _) = bench.command(&script, None, json!({ "op": "take_lock" }));
    assert_eq!(status, 403, "a forgotten operator's token is void");
    let held = Instant::now();
    while held.elapsed() < 4 * lease {
        assert_eq!(operators(&bench.state()), 1, "the page's operator stays while its socket is open");
        std::thread::sleep(Duration::from_millis(50));
    }
    bench.ok(&page, None, json!({ "op": "take_lock" }));
    drop(socket);
    let end = Instant::now() + Duration::from_secs(10);
    while operators(&bench.state()) != 0 {
        assert!(Instant::now() < end, "the page's operator outlived its socket: {}", bench.state());
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(bench.state()["holder"].is_null(), "its lock went with it");
}

/// The rig's true joints stay within 0.2° of `q0` over the next `samples` states (heartbeating).
fn assert_still(bench: &Bench, who: (&str, &str), q0: [f64; 6], samples: usize) {
    for _ in 0..samples {
        bench.command(who.0, Some(who.1), json!({ "op": "heartbeat" }));
        let q = bench.rig.state().slave_deg;
        assert!((0..6).all(|i| (q[i] - q0[i]).abs() < 0.2), "the rig's arm moved: {q0:?} → {q:?}");
        bench.state();
    }
}

/// An error answer: its status, kind and params.
fn refused(bench: &Bench, who: (&str, &str), command: Value, status: u16, kind: &str) -> Value {
    let (got, body) = bench.command(who.0, Some(who.1), command.clone());
    assert_eq!((got, body["kind"].as_str().unwrap_or("")), (status, kind), "{command}: {body}");
    assert!(!body["message"].as_str().unwrap().is_empty(), "{command}: {body}");
    body["params"].clone()
}

#[test]
fn issue_16_every_refusal_answers_4xx_with_its_kind_and_the_arm_stays() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let joined = post(bench.address, "/api/cmk/operators", r#"{"name":"ana"}"#).json();
    let ana = joined["operator"].as_str().unwrap().to_string();
    let lock = bench.ok(&ana, None, json!({ "op": "take_lock" }))["lock"].as_str().unwrap().to_string();
    // The page knows the lock is its own by the operator's id.
    bench.wait(5.0, &ana, &lock, |s| s["holder"]["id"] == joined["id"] && joined["id"].is_u64());
    let who = (ana.as_str(), lock.as_str());

    // Stopped: a mode switch is refused by the loop, with its reason.
    bench.ok(&ana, None, json!({ "op": "emergency_stop" }));
    bench.wait(10.0, &ana, &lock, |s| s["stop"]["emergency"] == true);
    let params = refused(&bench, who, json!({ "op": "set_mode", "mode": "keyboard" }), 409, "arm_stopped");
    assert_eq!(params["command"], "set_mode");
    let last_event = |s: &Value| s["events"].as_array().and_then(|e| e.last()).cloned().unwrap_or_default();
    let state = bench.wait(5.0, &ana, &lock, |s| last_event(s)["kind"] == "refused");
    let last = last_event(&state);
    assert_eq!((last["kind"].as_str(), last["params"]["reason_kind"].as_str()), (Some("refused"), Some("arm_stopped")));
    assert_eq!(last["seq"], state["events_last_seq"]);
    bench.ok(&ana, Some(&lock), json!({ "op": "reset_emergency" }));
    bench.wait(10.0, &ana, &lock, |s| s["stop"].is_null());

    // Idle: a jog needs keyboard mode.
    let jog = |joint: Value, step: Value| json!({ "op": "jog", "jog": { "space": "joint", "joint": joint, "step_deg": step } });
    let params = refused(&bench, who, jog(json!(0), json!(5.0)), 409, "wrong_mode");
    assert_eq!((params["command"].as_str(), params["needs"].as_str()), (Some("jog"), Some("keyboard")));

    bench.ok(&ana, Some(&lock), json!({ "op": "set_mode", "mode": "keyboard" }));
    let start = bench.wait(10.0, &ana, &lock, |s| s["mode"] == "keyboard" && joints_settled(s));
    let q0 = bench.rig.state().slave_deg;
    // Out of range, not a joint, not a number: refused at the API, never clamped.
    let params = refused(&bench, who, jog(json!(6), json!(1.0)), 400, "bad_value");
    assert_eq!((params["field"].as_str(), params["value"].as_f64()), (Some("the joint"), Some(6.0)));
    let params = refused(&bench, who, jog(json!(0), json!(1e9)), 400, "bad_value");
    assert_eq!((params["field"].as_str(), params["value"].as_f64()), (Some("the joint step"), Some(1e9)));
    assert!(params["range"].as_str().unwrap().contains("10°"), "{params}");
    let nan = r#"{"op":"jog","jog":{"space":"joint","joint":0,"step_deg":NaN},"operator":"OP","lock":"LOCK"}"#;
    let answer = post(bench.address, "/api/cmk/command", &nan.replace("OP", &ana).replace("LOCK", &lock));
    assert_eq!((answer.status, answer.json()["kind"].as_str()), (400, Some("bad_json")), "{}", answer.body);
    assert_still(&bench, who, q0, 20);
    assert_eq!(bench.state()["snapshot"]["reference_deg"], start["snapshot"]["reference_deg"]);

    // Up (world z) 100 mm at a time until the arm cannot reach: that jog is refused, the
    // arm stays where the last step took it.
    let up = json!({ "op": "jog", "jog": { "space": "cartesian", "axis": 2, "step": 100.0, "frame": "world" } });
    let mut unreachable = None;
    for _ in 0..30 {
        let (status, body) = bench.command(&ana, Some(&lock), up.clone());
        if status != 200 {
            unreachable = Some((status, body));
            break;
        }
        bench.wait(20.0, &ana, &lock, |s| !s["snapshot"]["stop"].is_null() || joints_settled(s));
        assert!(bench.state()["snapshot"]["stop"].is_null(), "{:#}", bench.state());
    }
    let (status, body) = unreachable.expect("30 steps of 100 mm up, all reached");
    assert_eq!(
        (status, body["kind"].as_str(), body["params"]["command"].as_str()),
        (400, Some("unreachable"), Some("jog"))
    );
    // The last step reached may still be under way (its reference moves at the jog speed).
    wait_at_rest(&bench, who);
    assert_still(&bench, who, bench.rig.state().slave_deg, 20);
    let events = |s: &Value| s["events"].as_array().cloned().unwrap_or_default();
    bench.wait(5.0, &ana, &lock, |s| events(s).iter().any(|e| e["kind"] == "unreachable"));
}

#[test]
fn issue_16_the_event_log_keeps_the_last_thousand_and_answers_after_a_number() {
    let dir = root();
    let bench = Bench::start(dir.path());
    let (ana, lock) = bench.holder("ana");
    // Each jog in idle mode is refused: one event each, from four clients at once.
    let jog =
        json!({ "op": "jog", "jog": { "space": "joint", "joint": 0, "step_deg": 1.0 }, "operator": ana, "lock": lock });
    std::thread::scope(|scope| {
        for _ in 0..4 {
            scope.spawn(|| {
                for k in 0..265 {
                    if k % 10 == 0 {
                        bench.ok(&ana, Some(&lock), json!({ "op": "heartbeat" }));
                    }
                    let answer = post(bench.address, "/api/cmk/command", &jog.to_string());
                    assert_eq!(answer.status, 409, "{}", answer.body);
                }
            });
        }
    });
    // Every refusal numbered (the feed reads the loop's events every 50 ms).
    let state = bench.wait(5.0, &ana, &lock, |s| s["events_last_seq"].as_u64() >= Some(1060));
    let last = state["events_last_seq"].as_u64().unwrap();
    assert_eq!(state["events"].as_array().unwrap().len(), 32, "the state carries the newest 32");
    let all = get(bench.address, "/api/cmk/events").json()["events"].as_array().unwrap().clone();
    assert_eq!(all.len(), 1000, "the log keeps the last thousand");
    let seqs: Vec<u64> = all.iter().map(|e| e["seq"].as_u64().unwrap()).collect();
    assert!(seqs.windows(2).all(|w| w[1] == w[0] + 1), "oldest first, none missing");
    assert!(*seqs.last().unwrap() >= last && seqs[0] == seqs[999] - 999);
    // The newest refusal (a link event can come after it on a loaded machine: a reconnect).
    let refusal = all.iter().rev().find(|e| e["kind"] == "refused").unwrap();
    assert_eq!(
        (refusal["kind"].as_str(), refusal["params"]["reason_kind"].as_str()),
        (Some("refused"), Some("wrong_mode"))
    );
    assert!(refusal["text"].as_str().unwrap().contains("jog"), "{refusal}");
    let newest = seqs[999];
    let after = get(bench.address, &format!("/api/cmk/events?after={}", newest - 5)).json();
    let after: Vec<u64> = after["events"].as_array().unwrap().iter().map(|e| e["seq"].as_u64().unwrap()).collect();
    assert_eq!(after, (newest - 4..=newest).collect::<Vec<_>>());
    let bad = get(bench.address, "/api/cmk/events?after=soon");
    assert_eq!((bad.status, bad.json()["kind"].as_str()), (400, Some("bad_json")), "{}", bad.body);
}
