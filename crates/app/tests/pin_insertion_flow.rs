//! The whole pin-insertion flow through the library alone, as the console's server will run
//! it: plan, check, mark, insert a point, save, reopen, check again, with the cell edited in
//! memory between the steps (a buffer the browser edited, never written to disk).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use trajeto_app::{Given, PlanSettings, Project, check, plan_task, save_trajectory};
use trajeto_io::{Disk, Memory, Source};
use trajeto_plan::trajectory::{RefStyle, Trajectory, insert_after};
use trajeto_plan::{CheckOptions, DEFAULT_SAFETY_MM, Job, Task};
use trajeto_scene::{CollisionTest, Engine};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").canonicalize().expect("the examples exist")
}

/// The intervals of `test`, as (first, last).
fn spans(result: &trajeto_plan::TrajectoryCheck, test: CollisionTest) -> Vec<(usize, usize)> {
    result.intervals.iter().filter(|i| i.test == test).map(|i| (i.first, i.last)).collect()
}

#[test]
fn plan_check_mark_insert_save_reopen_check() {
    let task_path = examples().join("chapter8/pin_insertion.toml");
    let cell_path = examples().join("cells/simulation3.toml");
    let original = std::fs::read_to_string(&cell_path).unwrap();

    // Painel31 moved 400 mm up, in memory: its hole stays where the task goes, so the pin's
    // insertions there disappear.
    let moved = original
        .replace("file = \"thesis/PAINEL31.DEF\"", "file = \"thesis/PAINEL31.DEF\"\npose = [0, 0, 400, 0, 0, 0]");
    assert_ne!(moved, original);
    let mut memory = Memory::over(Arc::new(Disk::unbounded()));
    memory.insert(&cell_path, moved);
    let source: Arc<dyn Source> = Arc::new(memory);

    let task = Task::load_from(source.as_ref(), &task_path).unwrap();
    let project = Project::for_task(source.clone(), &task, "pin_insertion.toml").unwrap();
    let planned = plan_task(&project, &task, &PlanSettings::default(), "pin", &mut Job::unattended()).unwrap();
    assert!(planned.report.complete);
    assert_eq!(planned.trajectory.len(), planned.plan.points.len());
    // The robot still meets itself between segments 7 and 10, as Table 8.5.
    assert_eq!(spans(&planned.check, CollisionTest::RobotRobot), [(183, 285)]);
    // The pin no longer touches the moved Painel31 (points 392–602 on disk).
    let painel31 = |c: &trajeto_plan::TrajectoryCheck| {
        c.intervals.iter().filter(|i| i.parts.iter().any(|p| p.starts_with("Painel31"))).count()
    };
    assert_eq!(painel31(&planned.check), 0, "{:?}", planned.check.intervals);
    // Every flagged point is inside an interval, and every interval's points are flagged.
    let flagged = planned.trajectory.colliding();
    for i in &planned.check.intervals {
        assert!(flagged[i.first - 1..i.last].iter().all(|&f| f));
    }

    // Insert the current pose after point 100 and save.
    let point_100 = planned.trajectory.points_deg()[99];
    let edited = insert_after(&planned.trajectory, 100, point_100).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("pin.ref");
    save_trajectory(&project, &edited, &saved, RefStyle::Legacy, &[("task", &task_path)]).unwrap();

    // Reopened alone, the trajectory brings its whole cell back: the edited one, through the
    // same source.
    let reopened = Trajectory::read_ref_from(source.as_ref(), &saved).unwrap();
    assert_eq!(reopened.len(), planned.trajectory.len() + 1);
    let again =
        Project::for_trajectory(source.clone(), &reopened, &saved, Given { needs_cell: true, ..Given::default() })
            .unwrap();
    assert_eq!(again.robot().name(), "manutec-r3");
    assert_eq!(again.cell().objects.len(), project.cell().objects.len());
    let options = CheckOptions { tests: again.automatic_tests(), safety_mm: DEFAULT_SAFETY_MM, engine: Engine::Thesis };
    let checked = check(&again, &reopened, &options, &mut Job::unattended()).unwrap();
    // One point more before the self-collision: the interval moves by one.
    assert_eq!(spans(&checked, CollisionTest::RobotRobot), [(184, 286)]);
    assert_eq!(painel31(&checked), 0);

    // Through the disk alone, the same file finds the cell as it is on disk, Painel31 back
    // in place.
    let on_disk: Arc<dyn Source> = Arc::new(Disk::unbounded());
    let from_disk =
        Project::for_trajectory(on_disk, &reopened, &saved, Given { needs_cell: true, ..Given::default() }).unwrap();
    let checked = check(&from_disk, &reopened, &options, &mut Job::unattended()).unwrap();
    assert!(painel31(&checked) > 0, "on disk the pin goes through Painel31's holes");
}
