//! Any 6R arm against an independent oracle: forward kinematics of the Robotics Toolbox's
//! standard-DH models (Puma 560, UR5, UR10, KR 5, IRB 140), a random modified-DH arm, and
//! four real URDFs (three KUKA, a UR5) plus a synthetic one, against the fixtures
//! `tests/fixtures/oracle_*.json` that `scripts/oracle/make_any_arm_fixtures.py` wrote with
//! the toolbox (`DHRobot.fkine`) and pinocchio (URDF). Then the closed-form inverse on every
//! one of those arms that has a spherical wrist, and its refusal on the others. Python is
//! needed only to regenerate the fixtures.

#![allow(clippy::print_stderr)] // the tests report their figures on stderr (`-- --nocapture`)

use serde::Deserialize;
use trajeto_kin::{DOF, JointVector, KinError, Pose, Robot, pose_error};

/// Position, mm: the fixtures' translations are exact decimals times 1000, and the worst
/// difference seen is a few 1e-13 mm; 1e-9 mm leaves room and still catches any real error.
const POSITION_TOL_MM: f64 = 1e-9;
/// Rotation entries (dimensionless): the worst seen is ~1e-15.
const ROTATION_TOL: f64 = 1e-12;

#[derive(Debug, Deserialize)]
struct Fixture {
    robot: String,
    kind: String,
    /// The `.toml` or `.urdf` file, from the repository's root.
    description: String,
    tip: Option<String>,
    joint_names: Option<Vec<String>>,
    limits_deg: [[f64; 2]; DOF],
    cases: Vec<Case>,
}

#[derive(Debug, Deserialize)]
struct Case {
    q_deg: [f64; DOF],
    /// Rows of the 4×4 homogeneous matrix, mm.
    #[serde(rename = "T")]
    t: [[f64; 4]; 4],
}

const FIXTURES: [&str; 11] = [
    include_str!("fixtures/oracle_dh_puma560.json"),
    include_str!("fixtures/oracle_dh_ur5.json"),
    include_str!("fixtures/oracle_dh_ur10.json"),
    include_str!("fixtures/oracle_dh_kr5.json"),
    include_str!("fixtures/oracle_dh_irb140.json"),
    include_str!("fixtures/oracle_mdh_random.json"),
    include_str!("fixtures/oracle_urdf_kr16_2.json"),
    include_str!("fixtures/oracle_urdf_kr120r2500pro.json"),
    include_str!("fixtures/oracle_urdf_kr6r900sixx.json"),
    include_str!("fixtures/oracle_urdf_ur5.json"),
    include_str!("fixtures/oracle_urdf_random_6r.json"),
];

/// The arms with a spherical wrist: the closed form must solve them.
const SPHERICAL_WRISTS: [&str; 6] = ["puma560", "kr5", "irb140", "kr16_2", "kr120r2500pro", "kr6r900sixx"];

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The fixture and the robot trajeto reads from its description (for a URDF, by the
/// default tip rule, checked to pick the fixture's tip).
fn load(text: &str) -> (Fixture, Robot) {
    let fixture: Fixture = serde_json::from_str(text).expect("fixture is valid JSON");
    let path = root().join(&fixture.description).display().to_string();
    let robot = Robot::load(&path).unwrap_or_else(|e| panic!("{}: {e}", fixture.robot));
    if let Some(tip) = &fixture.tip {
        let source = trajeto_io::Disk::unbounded();
        let tipped = Robot::load_with_tip(&source, &path, Some(tip)).expect("the fixture's tip is a link");
        assert_eq!(
            tipped.tcp_pose(&[0.1; DOF]),
            robot.tcp_pose(&[0.1; DOF]),
            "{}: the default tip is {tip}",
            fixture.robot
        );
    }
    (fixture, robot)
}

fn target(case: &Case) -> Pose {
    let m = nalgebra::Matrix4::from_fn(|r, c| case.t[r][c]);
    Pose::try_from_matrix4(&m).expect("the fixture's T is a pose")
}

#[test]
fn forward_kinematics_matches_the_oracle() {
    for text in FIXTURES {
        let (fixture, robot) = load(text);
        let name = &fixture.robot;
        assert_eq!(robot.mounting().base, Pose::IDENTITY, "{name}: base");
        if let Some(names) = &fixture.joint_names {
            let ours: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
            assert_eq!(ours, *names, "{name}: joints in chain order");
        }
        for (i, (joint, [min, max])) in robot.joints().iter().zip(fixture.limits_deg).enumerate() {
            assert!((joint.min_rad.to_degrees() - min).abs() < 1e-9, "{name} joint {}: min", i + 1);
            assert!((joint.max_rad.to_degrees() - max).abs() < 1e-9, "{name} joint {}: max", i + 1);
        }
        assert_eq!(fixture.cases.len(), 200, "{name}");
        let (mut worst_p, mut worst_r) = (0.0f64, 0.0f64);
        for (n, case) in fixture.cases.iter().enumerate() {
            let q: JointVector = case.q_deg.map(f64::to_radians);
            assert!(robot.check_limits(&q).is_ok(), "{name} case {n}: outside the limits");
            let pose = robot.tcp_pose(&q);
            for r in 0..3 {
                let dp = (pose.position_mm[r] - case.t[r][3]).abs();
                worst_p = worst_p.max(dp);
                assert!(dp <= POSITION_TOL_MM, "{name} case {n}: p[{r}] {} vs {}", pose.position_mm[r], case.t[r][3]);
                for c in 0..3 {
                    let dr = (pose.rotation[(r, c)] - case.t[r][c]).abs();
                    worst_r = worst_r.max(dr);
                    assert!(dr <= ROTATION_TOL, "{name} case {n}: R[{r}][{c}]");
                }
            }
        }
        eprintln!(
            "{name:14} {:5} as {:12}: 200 cases, worst |Δp| {worst_p:.1e} mm, |ΔR| {worst_r:.1e}",
            fixture.kind,
            robot.chain().form_name()
        );
    }
}

/// Every solution reaches the target, and the configuration that made it is among them.
#[test]
fn closed_form_solves_every_spherical_wrist_and_refuses_the_others() {
    for text in FIXTURES {
        let (fixture, robot) = load(text);
        let name = fixture.robot.as_str();
        if !SPHERICAL_WRISTS.contains(&name) {
            let e = robot.ik_analytic(&target(&fixture.cases[0]), 0.0).unwrap_err();
            assert!(matches!(e, KinError::NoAnalyticSolution { .. }), "{name}: {e}");
            eprintln!("{name:14} refused: {e}");
            continue;
        }
        let (mut worst_p, mut worst_r, mut most) = (0.0f64, 0.0f64, 0);
        for (n, case) in fixture.cases.iter().enumerate() {
            let q: JointVector = case.q_deg.map(f64::to_radians);
            let target = target(case);
            let solutions = robot.ik_analytic(&target, q[3]).unwrap_or_else(|e| panic!("{name} case {n}: {e}"));
            most = most.max(solutions.len());
            for s in &solutions {
                let (ep, eo) = pose_error(&robot.tcp_pose(&s.q), &target);
                (worst_p, worst_r) = (worst_p.max(ep), worst_r.max(eo));
                assert!(ep < 1e-6 && eo < 1e-9, "{name} case {n}: {s:?} is {ep} mm, {eo} rad off");
                assert!(robot.check_limits(&s.q).is_ok(), "{name} case {n}");
            }
            let generating = solutions.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7));
            assert!(generating, "{name} case {n}: {:?} not among {solutions:?}", case.q_deg);
        }
        eprintln!("{name:14} closed form: worst {worst_p:.1e} mm, {worst_r:.1e} rad, up to {most} solutions");
    }
}
