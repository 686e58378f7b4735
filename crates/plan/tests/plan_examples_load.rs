//! Every task file under `examples/` parses, its robot loads with the task's joint limits, and
//! its paths are well formed.

use std::path::PathBuf;

use trajeto_plan::Task;
use trajeto_plan::path::PositionPath;

#[test]
fn every_example_task_loads() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut count = 0;
    for dir in ["chapter5", "chapter8"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for file in files {
            let task = Task::from_file(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            let robot = task
                .load_robot_from(&trajeto_io::Disk::unbounded(), "task")
                .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            let mut from = robot.tcp_pose(&robot.joints_from_deg(&task.start_deg).unwrap()).position_mm;
            for (i, s) in task.segments.iter().enumerate() {
                PositionPath::new(&s.path, from, s.target().position_mm)
                    .unwrap_or_else(|e| panic!("{} segment {}: {e}", file.display(), i + 1));
                from = s.target().position_mm;
            }
            if let Some(cell) = &task.cell {
                assert!(cell.exists(), "{}: cell {} missing", file.display(), cell.display());
            }
            count += 1;
        }
    }
    assert_eq!(count, 15, "ten Chapter 5 simulations, four Chapter 8 tasks and the rectangle moved for the Kraft");
}
