//! The supervisor on the virtual rig, over loopback Modbus TCP: a planned Kraft trajectory, the
//! modes and their switching, the lock and heartbeat, the self-test and recording.

// Joints index several arrays at once; setup helpers panic on failure.
#![allow(clippy::needless_range_loop, clippy::unwrap_used)]

mod common;

use std::time::Duration;

use common::{Bench, kraft, root};
use trajeto_control::access::OperatorToken;
use trajeto_control::selftest::SelfTestOptions;
use trajeto_control::state::{Event, Jog, Mode, ModeStatus, Refusal, RunEnd, StopReason};
use trajeto_control::{ControlError, RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

/// The Chapter 8 rectangle moved into the Kraft's reach, planned by the thesis's generator.
fn rectangle() -> Trajectory {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    assert!(planned.complete());
    Trajectory::from_radians(Header::named("rectangle"), &planned.points)
}

/// Stated tracking error of a planned trajectory at half speed on the rig, deg. The servo lags
/// its reference by about 0.1 s, which at half the Kraft's top speeds makes under 2° on a quiet
/// machine (BENCHMARKS.md); the rest is room for a machine whose two cores are shared, where
/// the rig's and the loop's threads are scheduled late.
const TRACKING_ERROR_DEG: f64 = 5.0;

#[test]
fn a_planned_kraft_trajectory_completes_within_the_tracking_error() {
    let bench = Bench::start(&[]);
    let rectangle = rectangle();
    let items = vec![RunItem::new("rectangle", &rectangle, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    let Event::RunFinished { summary } = finished.event else { unreachable!() };
    assert_eq!(summary.end, RunEnd::Completed, "{summary:?}");
    assert_eq!(summary.points, rectangle.len());
    for (joint, e) in summary.max_tracking_error_deg.iter().enumerate() {
        assert!(*e < TRACKING_ERROR_DEG, "J{} lagged {e:.2}°: {summary:?}", joint + 1);
    }
    // It holds the last point: the true slave settles there.
    bench.hold(0.5);
    let last = rectangle.points_deg().last().unwrap();
    let truth = bench.rig.state().slave_deg;
    for i in 0..6 {
        assert!((truth[i] - last[i]).abs() < 0.5, "J{}: {} vs {}", i + 1, truth[i], last[i]);
    }
    assert_eq!(bench.supervisor.snapshot().unwrap().status.mode(), Mode::Keyboard);
}

#[test]
fn in_master_slave_the_slave_follows_the_master() {
    let bench = Bench::start(&[]);
    bench.supervisor.set_mode(&bench.lock, Mode::MasterSlave).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::MasterSlave { aligned: true });
    let target = [25.0, 50.0, -85.0, 30.0, 15.0, -20.0];
    bench.rig.set_master(target);
    // Judged on the rig's true joints, waited for with the readings (a reading within 1° is
    // no promise that the truth, a noise and an offset away, is too).
    let near = |q: [f64; 6]| (0..6).all(|i| (q[i] - target[i]).abs() < 1.0);
    let s = bench.wait(5.0, |s| near(s.slave_deg) && near(bench.rig.state().slave_deg));
    assert!(s.stop.is_none());
    assert_eq!(s.digital_out & 1, 0, "the KMC gives the MSC to the master");
    let truth = bench.rig.state();
    for i in 0..6 {
        assert!((s.master_deg[i] - truth.master_deg[i]).abs() < 0.5, "monitoring reads the master");
    }
}

#[test]
fn switching_modes_mid_motion_is_bumpless() {
    let bench = Bench::start(&[]);
    let items = vec![RunItem::new("rectangle", &rectangle(), None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 100.0 }).unwrap();
    // Mid-motion: the arm is moving fast.
    let moving = bench.wait(5.0, |s| matches!(s.status, ModeStatus::Automatic { progress, .. } if progress > 0.3));
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    let interrupted = bench.event(2.0, |e| matches!(e, Event::RunFinished { .. }));
    assert!(matches!(interrupted.event, Event::RunFinished { summary } if summary.end == RunEnd::Interrupted));
    let switched = bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
    // The first reference of the new mode continues from the last one sent: no jump.
    let robot = kraft();
    let step_deg = |i: usize| robot.joints()[i].max_speed_rad_s.to_degrees() * switched.period_s * 1.5;
    let before = moving.reference_deg;
    let mut last = switched.reference_deg;
    for i in 0..6 {
        let travelled = (last[i] - before[i]).abs();
        let cycles = (switched.cycle - moving.cycle) as f64;
        assert!(travelled <= step_deg(i) * cycles + 0.01, "J{} jumped {travelled}°", i + 1);
    }
    // From then on the references move no faster than the speed limits, and the arm settles
    // where it was when the mode changed, within the tracking error.
    let mut seen = switched.cycle;
    for _ in 0..100 {
        let (_, s) = bench.supervisor.wait_snapshot(0, Duration::from_millis(50)).unwrap();
        if s.cycle == seen {
            continue;
        }
        let cycles = (s.cycle - seen) as f64;
        for i in 0..6 {
            assert!((s.reference_deg[i] - last[i]).abs() <= step_deg(i) * cycles + 1e-6, "J{}", i + 1);
        }
        (seen, last) = (s.cycle, s.reference_deg);
        let _ = bench.supervisor.access().heartbeat(&bench.lock);
    }
    let settled = bench.supervisor.snapshot().unwrap();
    for i in 0..6 {
        assert!((settled.slave_deg[i] - switched.slave_deg[i]).abs() < TRACKING_ERROR_DEG, "J{}", i + 1);
    }
    assert!(settled.stop.is_none(), "{settled:?}");
}

#[test]
fn keyboard_jogs_joints_and_the_tool() {
    let bench = Bench::start(&[]);
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    let start = bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 10.0 }).unwrap();
    bench.wait(3.0, |s| (s.slave_deg[0] - start.slave_deg[0] - 10.0).abs() < 0.5);
    let before = bench.wait(2.0, |s| (s.reference_deg[0] - s.slave_deg[0]).abs() < 0.1);
    let frame = trajeto_kin::JogFrame::World;
    bench.supervisor.jog(&bench.lock, Jog::Cartesian { axis: 2, step: 30.0, frame }).unwrap();
    let after = bench.wait(3.0, |s| (s.tcp[2] - before.tcp[2] - 30.0).abs() < 1.0);
    assert!((after.tcp[0] - before.tcp[0]).abs() < 1.5 && (after.tcp[1] - before.tcp[1]).abs() < 1.5, "{after:?}");
    // Out of reach: refused (to the caller, and as an event), the target stays.
    let up = Jog::Cartesian { axis: 2, step: 100.0, frame };
    let refused = (0..40).find_map(|_| bench.supervisor.jog(&bench.lock, up).err());
    assert!(matches!(refused, Some(ControlError::Refused { refusal: Refusal::Unreachable, .. })), "{refused:?}");
    bench.event(2.0, |e| matches!(e, Event::Unreachable));
    // A step beyond the documented range, or not a number: refused before the loop, never clamped.
    for bad in [
        Jog::Joint { joint: 0, step_deg: 1e9 },
        Jog::Joint { joint: 6, step_deg: 1.0 },
        Jog::Joint { joint: 0, step_deg: f64::NAN },
    ] {
        assert!(matches!(bench.supervisor.jog(&bench.lock, bad), Err(ControlError::BadValue { .. })), "{bad:?}");
    }
}

#[test]
fn only_the_lock_holder_commands_and_a_lapsed_heartbeat_stops_the_arm() {
    let bench = Bench::start(&[]);
    let access = bench.supervisor.access();
    let watcher = access.add_operator("watcher").unwrap();
    assert!(matches!(access.acquire(&watcher), Err(ControlError::LockHeld { .. })));
    let forged = trajeto_control::access::LockToken::from_text("0123");
    assert!(matches!(bench.supervisor.set_mode(&forged, Mode::Keyboard), Err(ControlError::NotHolder)));
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Keyboard && s.lock_holder == Some(1));
    // The holder goes silent: within the timeout and a cycle, the arm stops.
    let stopped = bench.supervisor.wait_until(Duration::from_secs(3), |s| s.stop.is_some()).expect("a stop");
    let stop = stopped.stop.unwrap();
    let timeout_ms = common::HEARTBEAT_TIMEOUT.as_secs_f64() * 1e3;
    assert!(matches!(stop.reason, StopReason::HeartbeatLost { age_ms } if age_ms < timeout_ms + 200.0), "{stop:?}");
    assert_eq!(stopped.digital_out & 0b10, 0, "the hydraulic pressure is cut");
    assert!(bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).is_err(), "the lapsed lock is void");
    // Now the watcher takes over, acknowledges, and anyone may hit the emergency stop.
    let lock = access.acquire(&watcher).unwrap();
    bench.supervisor.acknowledge(&lock).unwrap();
    bench.supervisor.wait_until(Duration::from_secs(2), |s| s.stop.is_none()).unwrap();
    // Anyone may hit the emergency stop: an unregistered client too.
    bench.supervisor.emergency_stop(Some(&OperatorToken::from_text("nobody")));
    let s = bench.supervisor.wait_until(Duration::from_secs(2), |s| s.stop.is_some()).unwrap();
    assert!(s.stop.unwrap().reason.is_emergency());
    assert_eq!(s.digital_out, 0, "an emergency stop drops every line");
    // It latches: an acknowledge does not clear it, a reset does.
    bench.supervisor.acknowledge(&lock).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    assert!(bench.supervisor.snapshot().unwrap().stop.is_some());
    bench.supervisor.reset_emergency(&lock).unwrap();
    bench.supervisor.wait_until(Duration::from_secs(2), |s| s.stop.is_none()).unwrap();
}

#[test]
fn the_self_test_passes_a_good_rig_and_finds_a_broken_channel() {
    for (faults, broken) in
        [(&[][..], None), (&["broken-channel=5"][..], Some(5)), (&["noisy-channel=12"][..], Some(12))]
    {
        let bench = Bench::start(faults);
        bench.supervisor.self_test(&bench.lock, SelfTestOptions::default()).unwrap();
        let done = bench.event(10.0, |e| matches!(e, Event::SelfTestFinished { .. }));
        let Event::SelfTestFinished { report } = done.event else { unreachable!() };
        assert_eq!(report.ok, broken.is_none(), "{faults:?}: {report:?}");
        for a in &report.analog {
            assert_eq!(a.ok, Some(a.channel) != broken, "{faults:?}: {a:?}");
        }
        assert!(report.digital.iter().all(|d| d.ok), "{report:?}");
        bench.hold(0.1);
        let state = bench.rig.state();
        assert_eq!(state.coils & 0b100, 0, "the loopback relay is released");
    }
}

#[test]
fn a_recorded_run_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let bench = Bench::start(&[]);
    bench.supervisor.start_recording(&bench.lock, &path).unwrap();
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 5, step_deg: 5.0 }).unwrap();
    bench.hold(1.0);
    let summary = bench.supervisor.stop_recording(&bench.lock).unwrap();
    assert!(summary.states >= 50, "{summary:?}");
    assert!(summary.commands >= 3 && summary.modes >= 1, "{summary:?}");
    let bytes = std::fs::read(&path).unwrap();
    let mut topics = std::collections::BTreeMap::<String, (u64, Vec<u64>)>::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let schema = message.channel.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(message.channel.message_encoding, "json");
        let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        assert!(value.is_object());
        let entry = topics.entry(message.channel.topic.clone()).or_default();
        entry.0 += 1;
        entry.1.push(message.log_time);
    }
    let (states, times) = &topics["/cmk/state"];
    assert_eq!(*states, summary.states);
    assert!(times.windows(2).all(|w| w[0] < w[1]), "one state per cycle, in order");
    assert!(topics.contains_key("/cmk/command") && topics.contains_key("/cmk/mode"), "{:?}", topics.keys());
}

#[test]
fn the_space_mouse_velocity_moves_the_tool_until_it_stops_coming() {
    let bench = Bench::start(&[]);
    bench.supervisor.set_mode(&bench.lock, Mode::SpaceMouse).unwrap();
    let start = bench.wait(2.0, |s| s.status == ModeStatus::SpaceMouse);
    let up = trajeto_control::state::Velocity {
        linear_mm_s: [0.0, 0.0, 50.0],
        angular_deg_s: [0.0; 3],
        frame: trajeto_kin::JogFrame::World,
    };
    let began = std::time::Instant::now();
    while began.elapsed() < Duration::from_secs(1) {
        bench.supervisor.velocity(&bench.lock, up).unwrap();
        bench.hold(0.05);
    }
    // The dead man's timer: no more commands, no more motion (of the true arm: the measured
    // pose carries the potentiometers' noise, a few tenths of a degree).
    bench.hold(1.0);
    let a = bench.supervisor.snapshot().unwrap();
    let tcp_z = || kraft().tcp_pose(&bench.rig.state().slave_deg.map(f64::to_radians)).position_mm.z;
    let still = tcp_z();
    bench.hold(0.3);
    let rose = a.tcp[2] - start.tcp[2];
    assert!((35.0..65.0).contains(&rose), "rose {rose} mm");
    assert!((tcp_z() - still).abs() < 0.5, "still after the timeout");
    assert!((a.tcp[0] - start.tcp[0]).abs() < 2.0 && (a.tcp[1] - start.tcp[1]).abs() < 2.0);
}

#[test]
fn animation_moves_the_model_and_never_the_arm() {
    let bench = Bench::start(&[]);
    bench.supervisor.set_mode(&bench.lock, Mode::Animation).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Animation);
    let arm = bench.rig.state().slave_deg;
    let model = bench.supervisor.animation().unwrap().joints_deg;
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 10.0 }).unwrap();
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 5.0 }).unwrap();
    let frame = trajeto_kin::JogFrame::World;
    bench.supervisor.jog(&bench.lock, Jog::Cartesian { axis: 2, step: -20.0, frame }).unwrap();
    bench.hold(0.5);
    let moved = bench.supervisor.animation().unwrap().joints_deg;
    assert!((moved[0] - model[0] - 15.0).abs() < 1e-6, "{moved:?}");
    let truth = bench.rig.state().slave_deg;
    for i in 0..6 {
        assert!((truth[i] - arm[i]).abs() < 0.2, "J{} of the arm moved: {} to {}", i + 1, arm[i], truth[i]);
    }
    // Back in keyboard mode, the same jog moves the arm.
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 10.0 }).unwrap();
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 5.0 }).unwrap();
    bench.wait(3.0, |s| (s.slave_deg[0] - arm[0] - 15.0).abs() < 0.5);
}

#[test]
fn positions_points_trajectories_and_lines_are_recorded_to_ref_files() {
    let dir = tempfile::tempdir().unwrap();
    let bench = Bench::start(&[]);
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
    let a = dir.path().join("a.ref");
    bench.supervisor.record_position(&bench.lock, &a).unwrap();
    let points = dir.path().join("points.ref");
    assert_eq!(bench.supervisor.record_point(&bench.lock, &points).unwrap(), 1);
    let path = dir.path().join("moves.ref");
    bench.supervisor.record_trajectory(&bench.lock, &path, 0.5).unwrap();
    let frame = trajeto_kin::JogFrame::World;
    bench.supervisor.jog(&bench.lock, Jog::Cartesian { axis: 1, step: 60.0, frame }).unwrap();
    let there = bench.wait(4.0, |s| (s.reference_deg[0] - s.slave_deg[0]).abs() < 0.05 && s.slave_deg[0] > 3.0);
    assert!(bench.supervisor.stop_trajectory(&bench.lock).unwrap() > 5);
    assert_eq!(bench.supervisor.record_point(&bench.lock, &points).unwrap(), 2);
    let b = dir.path().join("b.ref");
    bench.supervisor.record_position(&bench.lock, &b).unwrap();

    let first = Trajectory::read_ref(&a).unwrap().points_deg()[0];
    let second = Trajectory::read_ref(&b).unwrap().points_deg()[0];
    assert_eq!(Trajectory::read_ref(&points).unwrap().len(), 2);
    assert!(Trajectory::read_ref(&path).unwrap().len() > 5);
    let line = dir.path().join("line.ref");
    let planned = bench.supervisor.define_line(&bench.lock, first, second, &line).unwrap();
    let robot = kraft();
    let reached = robot.tcp_pose(&planned.points_deg().last().unwrap().map(f64::to_radians)).position_mm;
    let goal = robot.tcp_pose(&second.map(f64::to_radians)).position_mm;
    assert!((reached - goal).norm() < 1.0, "{reached:?} vs {goal:?}");
    // Both are single noisy samples of the same resting arm: a few tenths of a degree apart.
    assert!((there.tcp[1] - goal.y).abs() < 8.0);
    let saved = Trajectory::read_ref(&line).unwrap();
    assert_eq!(saved.len(), planned.len());
    assert_eq!(saved.header.actuation_module.as_deref(), Some("kraft"), "the file names its robot");
}
