//! Planned trajectories stay on their commanded paths and reach their targets: Chapter 8's
//! tasks, and Chapter 5's with the default (step-limited) generator, starting at the
//! Manutec's wrist singularity q = 0. The deviation is recomputed here independently of the
//! generator: exactly for lines, against a dense sampling for arcs.

use std::path::PathBuf;

use nalgebra::Vector3;
use trajeto_io::Disk;
use trajeto_kin::{JointVector, Pose, Robot, pose_error};
use trajeto_plan::path::{Direction, PathKind, Plane, PositionPath};
use trajeto_plan::{Cause, Job, Parameters, Plan, PlanOptions, Segment, Task, plan};

fn load(dir: &str, name: &str) -> Task {
    Task::from_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(dir).join(name))
        .expect("example task loads")
}

/// Largest distance of any stored point of each segment from its path, by brute force.
fn deviations(robot: &Robot, task: &Task, result: &Plan) -> Vec<(bool, f64)> {
    let mut from: Pose = robot.tcp_pose(&robot.joints_from_deg(&task.start_deg).expect("start joints"));
    let mut out = Vec::new();
    for (segment, outcome) in task.segments.iter().zip(&result.segments) {
        let (a, b) = (from.position_mm, segment.target().position_mm);
        let points: &[JointVector] = &result.points[outcome.first_point - 1..outcome.last_point];
        let curved = !matches!(segment.path, PathKind::Linear);
        let samples: Vec<Vector3<f64>> = if curved {
            let path = PositionPath::new(&segment.path, a, b).expect("path geometry");
            // Even in t and even in angle (semicircles are spaced along their diameter), so no
            // stretch of the arc is sampled coarser than ~0.1 mm.
            let n = 20_000;
            let even = (0..=n).map(|i| i as f64 / n as f64);
            let by_angle = (0..=n).map(|i| (1.0 - (std::f64::consts::PI * i as f64 / n as f64).cos()) / 2.0);
            even.chain(by_angle).map(|t| path.position_at(t)).collect()
        } else {
            Vec::new()
        };
        let worst = points
            .iter()
            .map(|q| {
                let p = robot.tcp_pose(q).position_mm;
                if curved {
                    samples.iter().map(|s| (s - p).norm()).fold(f64::INFINITY, f64::min)
                } else {
                    let d = b - a;
                    let t =
                        if d.norm_squared() > 0.0 { ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
                    (p - (a + d * t)).norm()
                }
            })
            .fold(0.0, f64::max);
        out.push((curved, worst));
        from = segment.target();
    }
    out
}

fn check(dir: &str, name: &str, parameters: Option<Parameters>) {
    let mut task = load(dir, name);
    if let Some(p) = parameters {
        task.parameters = p;
        for s in &mut task.segments {
            *s = Segment::new(s.to, s.path);
        }
    }
    let robot = task.load_robot_from(&Disk::unbounded(), name).expect("robot");
    let result = plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).expect("plan");
    assert!(result.complete(), "{name}: {:?}", result.failure);
    for (seg, (curved, worst)) in result.segments.iter().zip(deviations(&robot, &task, &result)) {
        let limit = if curved { 5.0 } else { 1.0 };
        assert!(worst <= limit, "{name} segment {}: a point is {worst:.3} mm off the path", seg.index);
        // The generator's own figure must not understate it (the sampling may overstate by µm).
        assert!(
            seg.max_path_deviation_mm >= worst - 0.05,
            "{name} segment {}: reported {} < {worst}",
            seg.index,
            seg.max_path_deviation_mm
        );
        let (e_pos, e_rot) = pose_error(&seg.reached, &seg.target);
        let p = task.segments[seg.index - 1].parameters(&task.parameters);
        assert!(
            e_pos <= p.position_tolerance_mm && e_rot.to_degrees() <= p.orientation_tolerance_deg,
            "{name} segment {}",
            seg.index
        );
        assert!(robot.check_limits(&seg.final_q).is_ok());
    }
    for q in &result.points {
        assert!(robot.check_limits(q).is_ok(), "{name}: a point outside the joint limits");
    }
}

#[test]
fn chapter_8_tasks_plan_completely_and_stay_on_their_paths() {
    for name in ["rectangle.toml", "circle.toml", "pin_insertion.toml", "valve_turn.toml"] {
        check("chapter8", name, None);
    }
}

#[test]
fn chapter_5_tasks_stay_on_their_paths_with_the_default_generator() {
    for name in ["sim01.toml", "sim02.toml", "sim05.toml", "sim08.toml", "sim09.toml", "sim10.toml"] {
        check("chapter5", name, Some(Parameters::default()));
    }
}

#[test]
fn unreachable_target_stops_the_task_and_keeps_the_trajectory_so_far() {
    let mut task = load("chapter5", "sim01.toml");
    task.parameters = Parameters::default();
    task.segments[0] = Segment::new(task.segments[0].to, PathKind::Linear);
    task.segments.push(Segment::new([2500.0, 0.0, 1000.0, 0.0, 0.0, 0.0], PathKind::Linear));
    let robot = Robot::builtin("manutec-r3").unwrap();
    let result = plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    let failure = result.failure.as_ref().expect("the second segment cannot be completed");
    assert_eq!(failure.segment, 2);
    // (2500, 0, 1000) is 2500 mm from the shoulder at (0, 0, 665) in x and 335 in z; the
    // arm stretched out reaches 500 + 730 + 100 = 1330 mm.
    let Cause::BeyondReach { distance_mm } = failure.cause else { panic!("{failure:?}") };
    assert!((distance_mm - (2500f64.hypot(335.0) - 1330.0)).abs() < 1e-6, "{distance_mm}");
    assert!(failure.position_error_mm > 0.5 || failure.orientation_error_deg > 0.1, "{failure:?}");
    assert!(failure.remaining_mm > 1000.0, "{failure:?}");
    assert!(result.segments[0].converged && !result.segments[1].converged);
    assert_eq!(result.points.len(), result.segments[1].last_point);
}

/// A target within reach whose path runs into a joint limit says which joint holds it.
#[test]
fn a_binding_joint_limit_is_named() {
    let mut task = load("chapter5", "sim01.toml");
    task.parameters = Parameters::default();
    task.segments = vec![Segment::new([1019.2, -238.8, 1410.8, 11.0, -21.0, -31.0], PathKind::Linear)];
    task.start_deg = [-16.5328, -12.9498, 52.5688, -40.9084, -27.9291, 81.1520];
    let robot = Robot::builtin("manutec-r3").unwrap();
    let result = plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    let failure = result.failure.as_ref().expect("joint 2's −20° stops it");
    assert_eq!(failure.cause, Cause::JointLimits { joints: vec![2] }, "{failure:?}");
    assert!(failure.cause.to_string().contains("J2"));
}

/// The planner on arms of every chain form (standard and modified DH, a URDF's general chain
/// with the tip given as in a task file): a line, a semicircle and a line back, planned
/// completely, on their paths, within the limits.
#[test]
fn any_chain_form_plans_on_its_paths() {
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/robots");
    let arms = [
        ("puma560.toml", None, [10.0, 45.0, -180.0, 10.0, 45.0, 20.0]),
        ("random-mdh.toml", None, [90.0, 50.0, 30.0, 80.0, 0.0, 50.0]),
        ("urdf/kr16_2.urdf", Some("tool0"), [50.0, -10.0, 90.0, -40.0, -90.0, -60.0]),
    ];
    for (file, tip, start_deg) in arms {
        let path = examples.join(file).display().to_string();
        let tip_line = tip.map(|t| format!("tip = {t:?}\n")).unwrap_or_default();
        let text = format!(
            "robot = {path:?}\n{tip_line}start_deg = {start_deg:?}\n[[segment]]\nto = [0, 0, 0, 0, 0, 0]\npath = \"linear\"\n"
        );
        let mut task = Task::from_toml_str(&text, file).expect("task");
        assert_eq!(task.tip.as_deref(), tip);
        let robot = task.load_robot_from(&Disk::unbounded(), file).expect("robot");
        let start = robot.tcp_pose(&robot.joints_from_deg(&start_deg).unwrap()).to_array();
        let moved =
            |dx: f64, dy: f64, dz: f64| [start[0] + dx, start[1] + dy, start[2] + dz, start[3], start[4], start[5]];
        task.segments = vec![
            Segment::new(moved(80.0, 0.0, 0.0), PathKind::Linear),
            Segment::new(
                moved(80.0, 120.0, 0.0),
                PathKind::Semicircle { plane: Plane::Xy, direction: Direction::Positive },
            ),
            Segment::new(moved(0.0, 0.0, 60.0), PathKind::Linear),
        ];
        let result = plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).expect("plan");
        assert!(result.complete(), "{file} ({}): {:?}", robot.chain().form_name(), result.failure);
        for (seg, (curved, worst)) in result.segments.iter().zip(deviations(&robot, &task, &result)) {
            let limit = if curved { 5.0 } else { 1.0 };
            assert!(worst <= limit, "{file} segment {}: {worst:.3} mm off the path", seg.index);
        }
        assert!(result.points.iter().all(|q| robot.check_limits(q).is_ok()), "{file}");
    }
}
