//! The safety layer against the rig's injected faults, the collision guard against the cell,
//! and the guided calibration on a rig whose potentiometers are off their nominal lines.

// Joints index several arrays at once; setup helpers panic on failure.
#![allow(clippy::needless_range_loop, clippy::unwrap_used)]

mod common;

use std::time::{Duration, Instant};

use common::{Bench, LINK_TIMEOUT, kraft, project, rig_config};
use trajeto_control::calibration::{Calibration, CalibrationWizard};
use trajeto_control::io::map::coil;
use trajeto_control::state::{Jog, Mode, ModeStatus, Refusal, Snapshot, StopReason};
use trajeto_control::{ControlError, ControllerConfig};
use trajeto_kin::JogFrame;
use trajeto_scene::{CollisionTest, Engine};

/// Waits for the stop and gives it with the time it took from `since`.
fn stop_after(bench: &Bench, since: Instant, seconds: f64) -> (StopReason, Duration, Snapshot) {
    let s = bench.wait(seconds, |s| s.stop.is_some());
    (s.stop.unwrap().reason, since.elapsed(), s)
}

fn keyboard(bench: &Bench) {
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
}

#[test]
fn a_broken_or_noisy_channel_is_a_protective_stop_at_once() {
    for (fault, channel) in [("broken-channel=2", 2), ("noisy-channel=1", 1)] {
        let started = Instant::now();
        let bench = Bench::start(&[fault]);
        let (reason, took, s) = stop_after(&bench, started, 3.0);
        assert!(
            matches!(reason, StopReason::PotOutOfRange { channel: c, .. } | StopReason::PotNoise { channel: c, .. } if c.0 == channel),
            "{fault}: {reason:?}"
        );
        assert!(took < Duration::from_secs(2), "{fault}: {took:?}");
        assert_eq!(s.digital_out & (1 << coil::HYDRAULIC_PRESSURE), 0, "{fault}: the pressure is cut");
        // The stop holds: a mode cannot be chosen until it is acknowledged.
        let refused = bench.supervisor.set_mode(&bench.lock, Mode::Keyboard);
        assert!(matches!(refused, Err(ControlError::Refused { refusal: Refusal::ArmStopped, .. })), "{refused:?}");
        assert_eq!(bench.supervisor.snapshot().unwrap().status, ModeStatus::Idle);
    }
}

#[test]
fn a_stuck_potentiometer_does_not_follow_its_command() {
    let bench = Bench::start(&["stuck-pot=2"]);
    keyboard(&bench);
    let jogged = Instant::now();
    let start = bench.rig.state().slave_deg[1];
    for _ in 0..2 {
        bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 1, step_deg: 10.0 }).unwrap();
    }
    let (reason, took, _) = stop_after(&bench, jogged, 3.0);
    assert!(matches!(reason, StopReason::NotFollowing { channel, .. } if channel.0 == 1), "{reason:?}");
    assert!(reason.to_string().starts_with("A/D channel 1 (joint 2) does not follow its command"), "{reason}");
    // Found long before a following error: the joint ran about a degree past its reading.
    assert!(took < Duration::from_millis(1500), "{took:?}");
    let ran = (bench.rig.state().slave_deg[1] - start).abs();
    assert!(ran < 3.0, "the true joint ran {ran:.2}°");
    bench.hold(0.1);
    let state = bench.rig.state();
    assert!(!state.pressurised, "the runaway joint is stopped by cutting the pressure");
    let there = state.slave_deg;
    bench.hold(0.3);
    assert_eq!(bench.rig.state().slave_deg, there);
}

#[test]
fn a_dropped_link_stops_the_arm_and_the_rigs_watchdog_drops_every_coil() {
    let rig = trajeto_control::rig::RigConfig { watchdog_ms: 500, ..rig_config(&["link-drop-after=1.5"]) };
    let bench = Bench::with(rig, project(None), ControllerConfig::for_robot(&kraft()));
    keyboard(&bench);
    for _ in 0..4 {
        bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 10.0 }).unwrap();
    }
    let moving = bench.wait(2.0, |s| s.stop.is_some() || bench.rig.state().link_dropped);
    assert!(moving.stop.is_none(), "no stop before the drop: {moving:?}");
    let dropped = Instant::now();
    let (reason, took, _) = stop_after(&bench, dropped, 2.0);
    assert!(matches!(reason, StopReason::LinkLost { .. }), "{reason:?}");
    // A missing answer is noticed within the request timeouts of one exchange.
    assert!(took < 3 * LINK_TIMEOUT + Duration::from_millis(100), "{took:?}");
    // The rig heard nothing more: after its watchdog time, every coil is off and the slave,
    // unpressurised, stays where it is.
    bench.hold(0.7);
    let state = bench.rig.state();
    assert!(state.watchdog_tripped && state.coils == 0 && !state.pressurised, "{state:?}");
    let there = state.slave_deg;
    bench.hold(0.5);
    assert_eq!(bench.rig.state().slave_deg, there, "the slave is still");
}

#[test]
fn the_collision_guard_stops_before_contact() {
    // A sphere 150 mm ahead of the tool at the home pose.
    let cell = r#"
robot = "kraft"
[[obstacle]]
name = "Bola"
shape = { sphere = { radius_mm = 50 } }
pose = [810, -48.06, 691.88, 0, 0, 0]
"#;
    let project = project(Some(cell));
    let checker = project.checker().clone();
    let bench = Bench::with(rig_config(&[]), project, ControllerConfig::for_robot(&kraft()));
    keyboard(&bench);
    let frame = JogFrame::World;
    for _ in 0..2 {
        bench.supervisor.jog(&bench.lock, Jog::Cartesian { axis: 0, step: 75.0, frame }).unwrap();
    }
    let (reason, _, _) = stop_after(&bench, Instant::now(), 5.0);
    assert!(matches!(reason, StopReason::Collision { .. }), "{reason:?}");
    bench.hold(0.3);
    let q = bench.rig.state().slave_deg.map(f64::to_radians);
    let contacts = checker.check(&q, &[CollisionTest::RobotEnvironment], 0.0, Engine::Exact);
    assert!(contacts.is_empty(), "the arm stopped short of the sphere: {contacts:?}");
}

#[test]
fn the_guided_calibration_finds_the_potentiometers_true_lines() {
    let robot = kraft();
    let nominal = Calibration::nominal(&robot);
    // The rig's potentiometers are off their nominal lines by up to a couple of degrees (the
    // master still within the alignment tolerance of the slave).
    let mut rig = rig_config(&[]);
    for (i, pair) in rig.pots.joints.iter_mut().enumerate() {
        pair.slave.volts[0] += 0.02 * (i as f64 + 1.0);
        pair.master.volts[1] -= 0.015 * (i as f64 + 1.0);
    }
    let truth = rig.pots;
    let bench = Bench::with(rig, common::project(None), ControllerConfig::for_robot(&robot));
    bench.supervisor.set_mode(&bench.lock, Mode::MasterSlave).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::MasterSlave { aligned: true });
    let home = robot.home().map(f64::to_degrees);
    let marks = std::array::from_fn(|i| [home[i] - 8.0, home[i] + 8.0]);
    let mut wizard = CalibrationWizard::with_marks(nominal, marks).unwrap();
    while let Some(step) = wizard.current() {
        let mut target = home;
        target[step.joint] = step.mark_deg;
        bench.rig.set_master(target);
        bench.wait(5.0, |_| {
            let s = bench.rig.state();
            (s.slave_deg[step.joint] - step.mark_deg).abs() < 0.02 && s.slave_speed_deg_s.iter().all(|v| v.abs() < 0.05)
        });
        wizard.record(&bench.supervisor.mean_analog_in(25).unwrap()).unwrap();
    }
    let found = wizard.finish().unwrap();
    for i in 0..6 {
        for q in [home[i] - 5.0, home[i] + 5.0] {
            let volts = truth.joints[i].slave.volts(q);
            let nominal_error = (nominal.joints[i].slave.value(volts) - q).abs();
            let found_error = (found.joints[i].slave.value(volts) - q).abs();
            assert!(found_error < 0.1 && found_error < nominal_error, "J{}: {found_error} vs {nominal_error}", i + 1);
            let master = truth.joints[i].master.volts(q);
            assert!((found.joints[i].master.value(master) - q).abs() < 0.1, "J{} master", i + 1);
        }
    }
    // Loaded into the controller, the monitoring reads the true angles.
    bench.supervisor.set_calibration(&bench.lock, found).unwrap();
    bench.hold(0.2);
    let s = bench.supervisor.snapshot().unwrap();
    let t = bench.rig.state();
    for i in 0..6 {
        assert!((s.slave_deg[i] - t.slave_deg[i]).abs() < 0.3, "J{}: {} vs {}", i + 1, s.slave_deg[i], t.slave_deg[i]);
    }
}
