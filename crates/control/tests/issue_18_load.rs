//! Issue 18, item 2, under load: what CI can afford of scripts/cmk-load (BENCHMARKS.md, "CMK
//! under load"). Two busy loops of the test's own take both cores of the CI machine while healthy
//! Kraft runs complete on the link budget of the command line (100 ms), without real-time
//! priority, and while the faults of issue 15 still stop the arm. The full load (a release build
//! of the workspace beside the busy loops, twenty runs each way) is the script's.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use std::process::{Child, Command};

use common::{Bench, kraft, project, rig_config, root};
use trajeto_control::io::{ModbusBoard, ModbusOptions};
use trajeto_control::state::{Event, RunEnd, RunSummary, StopReason};
use trajeto_control::{ControllerConfig, RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

/// Two busy loops, each bounded by `timeout` (a test killed before its end leaves nothing
/// running for long) and ended by its id when dropped: with SIGTERM, which `timeout` passes on
/// to its loop (a SIGKILL would end `timeout` alone and leave the loop running).
struct BusyLoops(Vec<Child>);

impl BusyLoops {
    fn start() -> Self {
        let spin = || Command::new("timeout").args(["300", "sh", "-c", "while :; do :; done"]).spawn().unwrap();
        Self(vec![spin(), spin()])
    }
}

impl Drop for BusyLoops {
    fn drop(&mut self) {
        for child in &mut self.0 {
            let _ = Command::new("kill").arg(child.id().to_string()).status();
            let _ = child.wait();
        }
    }
}

/// A bench on the command line's link: the default Modbus options (each answer waited for up to
/// the budget, 100 ms, and at most 35 % of a period per exchange in the loop) and the default
/// budget, not the tests' five-fold one.
fn bench_on_the_default_link(faults: &[&str]) -> Bench {
    let connect = |rig, _tests_options| -> Box<dyn trajeto_control::io::IoBoard> {
        Box::new(ModbusBoard::connect(rig, ModbusOptions::default()).unwrap())
    };
    let bench = Bench::through(rig_config(faults), project(None), ControllerConfig::for_robot(&kraft()), connect);
    let mut safety = bench.supervisor.config().safety;
    safety.max_sample_age_ms = ModbusOptions::default().request_timeout.as_secs_f64() * 1e3;
    bench.supervisor.set_safety(&bench.lock, safety).unwrap();
    // New limits check the sensors afresh, from the cycle that took them (the newest snapshot
    // may be the one before it).
    let applied = bench.supervisor.snapshot().unwrap().cycle + 1;
    bench.wait(5.0, |s| s.cycle > applied && s.sensors_checked);
    bench
}

fn rectangle() -> Trajectory {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    Trajectory::from_radians(Header::named("rectangle"), &planned.points)
}

/// Sends the rectangle at 50 % and waits for the end of the run.
fn run(bench: &Bench, trajectory: &Trajectory) -> RunSummary {
    let items = vec![RunItem::new("rectangle", trajectory, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let finished = bench.event(60.0, |e| matches!(e, Event::RunFinished { .. }));
    let Event::RunFinished { summary } = finished.event else { unreachable!() };
    summary
}

#[test]
fn healthy_runs_complete_beside_two_busy_loops() {
    let trajectory = rectangle();
    let _busy = BusyLoops::start();
    for attempt in 1..=3 {
        let bench = bench_on_the_default_link(&[]);
        let summary = run(&bench, &trajectory);
        assert_eq!(summary.end, RunEnd::Completed, "run {attempt}: {summary:?}");
        // What the load cost is reported, not hidden: the longest period is at least one.
        assert!(summary.max_period_ms >= 9.0, "run {attempt}: {summary:?}");
        println!(
            "run {attempt}: {} late cycles, longest period {:.1} ms, slowed {:.3} s",
            summary.late_cycles, summary.max_period_ms, summary.slowed_s
        );
    }
}

#[test]
fn a_stuck_potentiometer_and_a_dropped_link_still_stop_the_arm_beside_two_busy_loops() {
    let trajectory = rectangle();
    let _busy = BusyLoops::start();
    let bench = bench_on_the_default_link(&["stuck-pot=2@2.0"]);
    let summary = run(&bench, &trajectory);
    let RunEnd::Stopped { reason } = summary.end else { panic!("{summary:?}") };
    assert!(matches!(reason, StopReason::NotFollowing { channel, .. } if channel.0 == 1), "{reason:?}");
    let bench = bench_on_the_default_link(&["link-drop-after=1.0"]);
    let summary = run(&bench, &trajectory);
    let RunEnd::Stopped { reason } = summary.end else { panic!("{summary:?}") };
    assert!(matches!(reason, StopReason::LinkLost { .. } | StopReason::StaleSample { .. }), "{reason:?}");
}
