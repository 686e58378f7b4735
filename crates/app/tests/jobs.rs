//! Long work as a job: a runaway task ends with a clear stop instead of growing without
//! bound, a cancelled job returns promptly with what it has, and the progress arrives.

use std::ops::ControlFlow;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use trajeto_app::{PlanSettings, Project, plan_task};
use trajeto_io::Disk;
use trajeto_plan::{CancelToken, Job, Limits, Progress, Stop, Task};

/// The issue's runaway: a million divisions, a hundred thousand iterations each, passing
/// unreachable poses, towards a target 1.7 m out of the Manutec's reach.
const RUNAWAY: &str = r#"
robot = "manutec-r3"
start_deg = [0, 0, 0, 0, 0, 0]
[parameters]
divisions = 1000000
max_iterations = 100000
unreachable = "continue"
[[segment]]
to = [3000.0, 0.0, 665.0, 0.0, 90.0, 0.0]
path = "linear"
"#;

fn runaway() -> (Project, Task) {
    let task = Task::from_toml_str(RUNAWAY, "runaway.toml").expect("the runaway task is valid");
    let project = Project::for_task(Arc::new(Disk::unbounded()), &task, "runaway.toml").expect("its robot loads");
    (project, task)
}

#[test]
fn a_runaway_task_stops_at_the_point_limit() {
    let (project, task) = runaway();
    let limits = Limits { max_points: 300_000, ..Limits::default() };
    let mut job = Job::new(limits, CancelToken::new(), |_| ControlFlow::Continue(()));
    let started = Instant::now();
    let planned = plan_task(&project, &task, &PlanSettings::default(), "r", &mut job).unwrap();
    assert_eq!(planned.plan.stopped, Some(Stop::PointLimit { limit: 300_000 }));
    assert!(!planned.report.complete);
    // It stops within one pose's iterations of the limit.
    assert!(planned.plan.points.len() <= 300_000 + 100_000, "{}", planned.plan.points.len());
    assert!(started.elapsed() < Duration::from_secs(60), "{:?}", started.elapsed());
    assert!(Stop::PointLimit { limit: 300_000 }.to_string().contains("300000 points"));
}

#[test]
fn a_cancelled_plan_returns_promptly_with_what_it_has() {
    let (project, task) = runaway();
    let token = CancelToken::new();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let (canceller, recorder) = (token.clone(), seen.clone());
    let handle = std::thread::spawn(move || {
        let mut job = Job::new(Limits::default(), token, move |p| {
            recorder.lock().map(|mut v| v.push(p)).ok();
            ControlFlow::Continue(())
        });
        plan_task(&project, &task, &PlanSettings::default(), "r", &mut job)
    });
    std::thread::sleep(Duration::from_millis(300));
    let cancelled_at = Instant::now();
    canceller.cancel();
    let planned = handle.join().unwrap().unwrap();
    assert!(cancelled_at.elapsed() < Duration::from_secs(5), "{:?}", cancelled_at.elapsed());
    assert_eq!(planned.plan.stopped, Some(Stop::Cancelled));
    assert!(planned.plan.points.len() > 1, "it kept what it had planned");
    assert_eq!(planned.trajectory.len(), planned.plan.points.len());
    let seen = seen.lock().unwrap();
    assert!(matches!(seen.first(), Some(Progress::Step { done: 1, total: 1_000_000 })), "{seen:?}");
}

#[test]
fn the_callback_can_stop_a_plan_and_segments_are_reported() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/chapter8/pin_insertion.toml");
    let task = Task::load_from(&Disk::unbounded(), std::path::Path::new(path)).unwrap();
    let project = Project::for_task(Arc::new(Disk::unbounded()), &task, "pin").unwrap();
    let segments = Arc::new(Mutex::new(0));
    let counter = segments.clone();
    let mut job = Job::new(Limits::default(), CancelToken::new(), move |p| match p {
        Progress::Segment { index, .. } => {
            *counter.lock().unwrap() = index;
            if index == 3 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
        }
        Progress::Step { .. } => ControlFlow::Continue(()),
    });
    let planned = plan_task(&project, &task, &PlanSettings::default(), "p", &mut job).unwrap();
    assert_eq!(planned.plan.stopped, Some(Stop::Interrupted));
    assert_eq!(planned.plan.segments.len(), 3);
    assert_eq!(*segments.lock().unwrap(), 3);
}
