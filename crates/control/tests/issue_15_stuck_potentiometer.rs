//! Issue 15, item 1: a stuck potentiometer must not let its joint run away. The planned Kraft
//! rectangle runs on the rig at full speed with one joint's potentiometer sticking at several
//! points of the run; the rig's true joint (ground truth, not the supervisor's belief) never goes
//! more than 3° outside the range the run plans for that joint before the pressure is off, and the
//! stop names the channel.

// Joints index several arrays at once; setup helpers panic on failure.
#![allow(clippy::needless_range_loop, clippy::unwrap_used)]

mod common;

use std::time::{Duration, Instant};

use common::{Bench, kraft, project, rig_config, root};
use trajeto_control::state::{Event, RunEnd, StopReason};
use trajeto_control::{ControllerConfig, RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

/// How far outside its planned range the true joint may go before the pressure is off, deg.
const OUTSIDE_DEG: f64 = 3.0;

fn rectangle() -> Trajectory {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    Trajectory::from_radians(Header::named("rectangle"), &planned.points)
}

/// What the true joint did during one run with its potentiometer stuck at `at_s`.
struct Outcome {
    /// Lowest and highest true angle while pressurised.
    swept_deg: [f64; 2],
    end: Option<RunEnd>,
}

fn run_stuck(joint: usize, at_s: f64, trajectory: &Trajectory) -> Outcome {
    let fault = format!("stuck-pot={}@{at_s}", joint + 1);
    let bench = Bench::with(rig_config(&[&fault]), project(None), ControllerConfig::for_robot(&kraft()));
    let start = bench.rig.state().slave_deg[joint];
    let items = vec![RunItem::new("rectangle", trajectory, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 100.0 }).unwrap();
    let mut swept = [start; 2];
    let mut end = None;
    let mut quiet_since: Option<Instant> = None;
    let deadline = Instant::now() + Duration::from_secs(30);
    // Until the run ended and the arm has been unpressurised (or held) for half a second: the
    // truth is sampled every few milliseconds, as fast as the joint can run.
    while quiet_since.is_none_or(|t| t.elapsed() < Duration::from_millis(500)) {
        assert!(Instant::now() < deadline, "{fault}: the run did not end");
        let _ = bench.supervisor.access().heartbeat(&bench.lock);
        if let Some(e) = bench.supervisor.next_event(Duration::from_millis(2))
            && let Event::RunFinished { summary } = e.event
        {
            end = Some(summary.end);
            quiet_since = Some(Instant::now());
        }
        let truth = bench.rig.state();
        if truth.pressurised {
            swept = [swept[0].min(truth.slave_deg[joint]), swept[1].max(truth.slave_deg[joint])];
        }
    }
    Outcome { swept_deg: swept, end }
}

fn stuck_joint_stays_near_its_planned_range(joint: usize) {
    let trajectory = rectangle();
    let home = kraft().home().map(f64::to_degrees);
    let planned =
        trajectory.points_deg().iter().fold([home[joint]; 2], |[lo, hi], q| [lo.min(q[joint]), hi.max(q[joint])]);
    let mut stops = 0;
    for at_s in [0.0, 0.9, 1.6, 2.4, 3.2] {
        let outcome = run_stuck(joint, at_s, &trajectory);
        let [lo, hi] = outcome.swept_deg;
        assert!(
            lo >= planned[0] - OUTSIDE_DEG && hi <= planned[1] + OUTSIDE_DEG,
            "J{} stuck at {at_s} s: the true joint swept {lo:.2}…{hi:.2}°, planned {:.2}…{:.2}° ({:?})",
            joint + 1,
            planned[0],
            planned[1],
            outcome.end
        );
        if let Some(RunEnd::Stopped { reason }) = outcome.end {
            stops += 1;
            let named = format!("A/D channel {joint} (joint {}) does not follow its command", joint + 1);
            let following = matches!(reason, StopReason::FollowingError { joint: j, .. } if j == joint + 1);
            assert!(reason.to_string().starts_with(&named) || following, "J{} stuck at {at_s} s: {reason}", joint + 1);
        }
    }
    // The joints that move in this run are stopped by their stuck sensor at least once.
    if planned[1] - planned[0] > 5.0 {
        assert!(stops > 0, "J{}: never stopped, although it moves {:.1}°", joint + 1, planned[1] - planned[0]);
    }
}

#[test]
fn joint_1() {
    stuck_joint_stays_near_its_planned_range(0);
}

#[test]
fn joint_2() {
    stuck_joint_stays_near_its_planned_range(1);
}

#[test]
fn joint_3() {
    stuck_joint_stays_near_its_planned_range(2);
}

#[test]
fn joint_4() {
    stuck_joint_stays_near_its_planned_range(3);
}

#[test]
fn joint_5() {
    stuck_joint_stays_near_its_planned_range(4);
}

#[test]
fn joint_6() {
    stuck_joint_stays_near_its_planned_range(5);
}
