//! Issue 15, items 2, 7 and 8: the gripper's and the master's channels are checked like the
//! joints', the gripper moves only on an instruction, a noisy channel is called noise, a gripper
//! timeout names its channel, and the mode has one source of truth. Judged on the rig's truth.

#![allow(clippy::unwrap_used)]

mod common;

use std::time::Duration;

use common::{Bench, root};
use trajeto_control::state::{Event, GripperAction, Jog, Mode, ModeStatus, Refusal, RunEnd, StopReason};
use trajeto_control::{ControlError, RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

fn rectangle() -> Trajectory {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&common::kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    Trajectory::from_radians(Header::named("rectangle"), &planned.points)
}

/// Runs the rectangle (with `gripper` after it) and gives how it ended.
fn run(bench: &Bench, gripper: Option<GripperAction>) -> RunEnd {
    let items = vec![RunItem::new("rectangle", &rectangle(), gripper)];
    match bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 100.0 }) {
        Err(ControlError::Refused { refusal, .. }) => return RunEnd::Refused { reason: refusal },
        Err(e) => panic!("{e}"),
        Ok(()) => {}
    }
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    match finished.event {
        Event::RunFinished { summary } => summary.end,
        _ => unreachable!(),
    }
}

fn stopped_on(end: RunEnd, channel: usize) -> StopReason {
    match end {
        RunEnd::Stopped { reason } => {
            assert!(reason.to_string().starts_with(&format!("A/D channel {channel} (")), "{reason}");
            reason
        }
        other => panic!("the run should stop on channel {channel}: {other:?}"),
    }
}

#[test]
fn a_broken_or_noisy_gripper_channel_stops_the_arm_and_the_gripper_stays() {
    for fault in ["broken-channel=6", "noisy-channel=6", "broken-channel=6@1.0", "noisy-channel=6@1.0"] {
        let bench = Bench::start(&[fault]);
        let before = bench.rig.state().gripper_percent;
        let end = if fault.contains('@') {
            run(&bench, None)
        } else {
            // From the start: no mode may begin on a bad channel.
            let s = bench.supervisor.wait_until(Duration::from_secs(3), |s| s.stop.is_some()).unwrap();
            RunEnd::Stopped { reason: s.stop.unwrap().reason }
        };
        let reason = stopped_on(end, 6);
        if fault.starts_with("noisy") {
            assert!(matches!(reason, StopReason::PotNoise { .. }), "{fault}: {reason}");
        }
        bench.hold(0.3);
        let after = bench.rig.state();
        assert!(
            (after.gripper_percent - before).abs() < 1.0,
            "{fault}: the gripper moved {before} → {}",
            after.gripper_percent
        );
        assert!(!after.pressurised, "{fault}");
    }
}

#[test]
fn a_noisy_joint_channel_is_called_noise() {
    let bench = Bench::start(&["noisy-channel=3"]);
    let s = bench.supervisor.wait_until(Duration::from_secs(3), |s| s.stop.is_some()).unwrap();
    let reason = s.stop.unwrap().reason;
    assert!(matches!(reason, StopReason::PotNoise { channel, .. } if channel.0 == 3), "{reason}");
    assert!(reason.to_string().starts_with("A/D channel 3 (joint 4) is noisy"), "{reason}");
    // A run is refused with that reason, not "the arm moved".
    let end = run(&bench, None);
    assert_eq!(end, RunEnd::Refused { reason: Refusal::ArmStopped });
}

#[test]
fn a_master_channel_fault_in_an_automatic_run_is_reported_and_master_slave_refuses() {
    let bench = Bench::start(&["noisy-channel=10@0.8"]);
    let items = vec![RunItem::new("rectangle", &rectangle(), None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 100.0 }).unwrap();
    // The fault is reported when it comes, and the run goes on to its end.
    let reported = bench.event(10.0, |e| matches!(e, Event::ChannelFault { .. } | Event::RunFinished { .. }));
    assert!(matches!(reported.event, Event::ChannelFault { channel, .. } if channel.0 == 10), "{reported:?}");
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    assert!(
        matches!(finished.event, Event::RunFinished { summary } if summary.end == RunEnd::Completed),
        "{finished:?}"
    );
    let s = bench.supervisor.snapshot().unwrap();
    assert_ne!(s.faulty_channels & (1 << 10), 0, "{:016b}", s.faulty_channels);
    let refused = bench.supervisor.set_mode(&bench.lock, Mode::MasterSlave);
    assert!(
        matches!(refused, Err(ControlError::Refused { command: "set_mode", refusal: Refusal::MasterFaulty })),
        "{refused:?}"
    );
    bench.event(2.0, |e| matches!(e, Event::Refused { command: "set_mode", reason: Refusal::MasterFaulty }));
    assert_ne!(bench.supervisor.snapshot().unwrap().status.mode(), Mode::MasterSlave);
}

#[test]
fn a_gripper_that_does_not_reach_its_position_names_its_channel() {
    let bench = Bench::start(&["broken-channel=6@0.9"]);
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Keyboard);
    bench.supervisor.gripper(&bench.lock, GripperAction::Close).unwrap();
    let s = bench.wait(8.0, |s| s.stop.is_some());
    let reason = s.stop.unwrap().reason;
    assert!(reason.to_string().starts_with("A/D channel 6 (gripper)"), "{reason}");
}

#[test]
fn a_refused_mode_leaves_the_model_alone_and_a_stop_ends_the_animation() {
    let bench = Bench::start(&[]);
    // A stop is in force: animation is refused by the loop, and jogs are the loop's (refused),
    // not the model's.
    bench.supervisor.emergency_stop(None);
    bench.wait(2.0, |s| s.stop.is_some());
    let refused = bench.supervisor.set_mode(&bench.lock, Mode::Animation);
    assert!(matches!(refused, Err(ControlError::Refused { refusal: Refusal::ArmStopped, .. })), "{refused:?}");
    bench.event(2.0, |e| matches!(e, Event::Refused { command: "set_mode", .. }));
    assert!(bench.supervisor.animation().is_none(), "the model is not shown: the loop is not animating");
    let refused = bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 5.0 });
    let needs_keyboard = Refusal::WrongMode { needs: Mode::Keyboard };
    assert!(matches!(refused, Err(ControlError::Refused { refusal, .. }) if refusal == needs_keyboard), "{refused:?}");
    bench.event(2.0, |e| matches!(e, Event::Refused { command: "jog", .. }));
    // Reset, animate, then a stop drops the loop to idle: the model goes with it.
    bench.supervisor.reset_emergency(&bench.lock).unwrap();
    bench.wait(2.0, |s| s.stop.is_none());
    bench.supervisor.set_mode(&bench.lock, Mode::Animation).unwrap();
    bench.wait(2.0, |s| s.status == ModeStatus::Animation);
    assert!(bench.supervisor.animation().is_some());
    bench.supervisor.emergency_stop(None);
    bench.wait(2.0, |s| s.stop.is_some() && s.status == ModeStatus::Idle);
    assert!(bench.supervisor.animation().is_none());
    // A non-holder changes nothing.
    let forged = trajeto_control::access::LockToken::from_text("forged");
    assert!(bench.supervisor.set_mode(&forged, Mode::Animation).is_err());
    assert!(bench.supervisor.animation().is_none());
}
