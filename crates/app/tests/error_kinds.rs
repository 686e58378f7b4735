//! Every kind of error is reachable from the service layer, and keeps its causes: what a
//! server needs to map an error to a status code and still show the whole story.

use std::error::Error;
use std::path::Path;
use std::sync::Arc;

use trajeto_app::{AppError, Given, PlanOutputs, Project};
use trajeto_io::{Disk, ErrorKind, Memory, Source, message_chain};
use trajeto_plan::Task;
use trajeto_plan::trajectory::{Header, RefStyle, Trajectory};

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").canonicalize().expect("the examples exist")
}

/// The error's chain of causes, outermost first.
fn causes(e: &AppError) -> Vec<String> {
    let mut out = vec![e.to_string()];
    let mut source = e.source();
    while let Some(s) = source {
        out.push(s.to_string());
        source = s.source();
    }
    out
}

#[test]
fn bad_input() {
    let e: AppError = Task::from_toml_str("robot = 3", "t.toml").unwrap_err().into();
    assert_eq!(e.kind(), ErrorKind::BadInput);
    assert!(message_chain(&e).starts_with("t.toml:1:"), "{}", message_chain(&e));
}

#[test]
fn not_found_keeps_the_task_that_named_the_cell() {
    let text = "robot = \"manutec-r3\"\nstart_deg = [0,0,0,0,0,0]\ncell = \"nowhere.toml\"\n[[segment]]\nto = [500,0,1400,0,0,0]\npath = \"linear\"\n";
    let source: Arc<dyn Source> = Arc::new(Memory::new().with_file("tasks/t.toml", text));
    let task = Task::load_from(source.as_ref(), Path::new("tasks/t.toml")).unwrap();
    let e = Project::for_task(source, &task, "tasks/t.toml").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NotFound);
    let chain = causes(&e);
    assert!(chain[0].contains("tasks/t.toml") && chain[0].contains("`cell`"), "{chain:?}");
    assert!(chain.last().unwrap().contains("tasks/nowhere.toml: no such file"), "{chain:?}");
}

#[test]
fn refused_output_over_its_input() {
    let task = examples().join("chapter8/pin_insertion.toml");
    let outputs = PlanOutputs { trajectory: task.clone(), ..PlanOutputs::default() };
    let e = outputs.claim(&task).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Refused);
    assert!(e.to_string().contains("the trajectory would overwrite the task"), "{e}");
    let outside = Disk::within(examples().join("cells")).unwrap();
    let e: AppError = Task::load_from(&outside, Path::new("../chapter8/pin_insertion.toml")).unwrap_err().into();
    assert_eq!(e.kind(), ErrorKind::Refused);
}

#[test]
fn conflict_between_a_trajectory_and_the_robot_given() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.ref");
    let header = Header { actuation_module: Some("kraft".into()), ..Header::named("k") };
    Trajectory::new(header, vec![[0.0, 60.0, -100.0, 40.0, 0.0, 0.0]]).write_ref(&path, RefStyle::Legacy).unwrap();
    let t = Trajectory::read_ref(&path).unwrap();
    let given = Given { robot: Some("manutec-r3"), ..Given::default() };
    let e = Project::for_trajectory(Arc::new(Disk::unbounded()), &t, &path, given).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Conflict);
    assert!(e.to_string().contains("for robot `kraft`, not `manutec-r3`"), "{e}");
    // Named by its module slot, the robot is found with no --robot at all.
    let project = Project::for_trajectory(Arc::new(Disk::unbounded()), &t, &path, Given::default()).unwrap();
    assert_eq!(project.robot().name(), "kraft");
}

#[cfg(target_os = "linux")]
#[test]
fn internal_when_the_disk_fails() {
    let t = Trajectory::new(Header::named("x"), vec![[0.0; 6]]);
    let e: AppError = t.write_ref(Path::new("/dev/full"), RefStyle::Legacy).unwrap_err().into();
    assert_eq!(e.kind(), ErrorKind::Internal);
    let chain = causes(&e);
    assert!(chain.iter().any(|c| c.contains("/dev/full: cannot write")), "{chain:?}");
    assert!(chain.last().unwrap().to_lowercase().contains("no space"), "the OS error is kept: {chain:?}");
}
