//! Forward kinematics and the Jacobian against a peer implementation.
//!
//! The fixtures in `tests/fixtures/peer_*.json` were written by `scripts/oracle/make_fixtures.py`
//! with the Robotics Toolbox for Python (`DHRobot.fkine`, `DHRobot.jacob0`) from the thesis's DH
//! tables typed in independently of `robots/*.toml`. This test reads only the committed JSON;
//! Python is needed only to regenerate it (see `scripts/oracle/README.md`).

#![allow(clippy::print_stderr)] // the tests report their figures on stderr (`-- --nocapture`)

use serde::Deserialize;
use trajeto_kin::{DOF, JointVector, Robot};

/// Flange position, mm. The peer keeps cos(±90°) ≈ 6e-17 where trajeto snaps it to 0, which
/// moves points by ~1e-13 mm; 1e-9 mm leaves ample room and still catches any real difference.
const POSITION_TOL_MM: f64 = 1e-9;
/// Rotation entries and the angular rows of the Jacobian (dimensionless).
const ROTATION_TOL: f64 = 1e-12;
/// Linear rows of the Jacobian, mm/rad.
const LINEAR_JACOBIAN_TOL_MM: f64 = 1e-9;

#[derive(Debug, Deserialize)]
struct Fixture {
    robot: String,
    peer: String,
    d_mm: [f64; DOF],
    a_mm: [f64; DOF],
    alpha_deg: [f64; DOF],
    limits_deg: [[f64; 2]; DOF],
    special_cases: usize,
    cases: Vec<Case>,
}

#[derive(Debug, Deserialize)]
struct Case {
    q_rad: JointVector,
    /// Rows of the 4×4 homogeneous matrix.
    flange: [[f64; 4]; 4],
    /// Rows vx vy vz wx wy wz; columns are the joints.
    jacobian: [[f64; DOF]; DOF],
}

fn load(text: &str) -> (Fixture, Robot) {
    let fixture: Fixture = serde_json::from_str(text).expect("fixture is valid JSON");
    let robot = Robot::builtin(&fixture.robot).expect("fixture names a built-in robot");
    (fixture, robot)
}

/// The robot the fixture was made for is the one trajeto loads: same DH table and limits,
/// identity base and tool (so `flange_pose` is the plain DH product).
fn check_model(fixture: &Fixture, robot: &Robot) {
    assert_eq!(robot.mounting().base, trajeto_kin::Pose::IDENTITY, "{}: base", fixture.robot);
    assert_eq!(robot.mounting().tool, trajeto_kin::Pose::IDENTITY, "{}: tool", fixture.robot);
    for (i, (joint, dh)) in robot.joints().iter().zip(robot.chain().dh_rows().expect("a DH table")).enumerate() {
        assert_eq!(dh.d_mm(), fixture.d_mm[i], "{} joint {}: d", fixture.robot, i + 1);
        assert_eq!(dh.a_mm(), fixture.a_mm[i], "{} joint {}: a", fixture.robot, i + 1);
        assert!(
            (dh.alpha_rad().to_degrees() - fixture.alpha_deg[i]).abs() < 1e-12,
            "{} joint {}: alpha",
            fixture.robot,
            i + 1
        );
        assert_eq!(dh.theta_offset_rad(), 0.0, "{} joint {}: offset", fixture.robot, i + 1);
        assert!(
            (joint.min_rad.to_degrees() - fixture.limits_deg[i][0]).abs() < 1e-9,
            "{} joint {}: min",
            fixture.robot,
            i + 1
        );
        assert!(
            (joint.max_rad.to_degrees() - fixture.limits_deg[i][1]).abs() < 1e-9,
            "{} joint {}: max",
            fixture.robot,
            i + 1
        );
    }
}

fn check_fixture(text: &str, min_cases: usize) {
    let (fixture, robot) = load(text);
    check_model(&fixture, &robot);
    assert!(fixture.cases.len() >= min_cases, "{}: only {} cases", fixture.robot, fixture.cases.len());
    let (mut worst_p, mut worst_r, mut worst_jv, mut worst_jw) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (n, case) in fixture.cases.iter().enumerate() {
        let q = &case.q_rad;
        // The random cases (after the hand-picked ones) were drawn within the limits.
        if n >= fixture.special_cases {
            assert!(robot.check_limits(q).is_ok(), "{} case {n}: {q:?} outside the limits", fixture.robot);
        }
        let pose = robot.flange_pose(q);
        for r in 0..3 {
            let dp = (pose.position_mm[r] - case.flange[r][3]).abs();
            worst_p = worst_p.max(dp);
            assert!(
                dp <= POSITION_TOL_MM,
                "{} case {n} q={q:?}: p[{r}] {} vs peer {}",
                fixture.robot,
                pose.position_mm[r],
                case.flange[r][3]
            );
            for c in 0..3 {
                let dr = (pose.rotation[(r, c)] - case.flange[r][c]).abs();
                worst_r = worst_r.max(dr);
                assert!(
                    dr <= ROTATION_TOL,
                    "{} case {n} q={q:?}: R[{r}][{c}] {} vs peer {}",
                    fixture.robot,
                    pose.rotation[(r, c)],
                    case.flange[r][c]
                );
            }
        }
        assert_eq!(case.flange[3], [0.0, 0.0, 0.0, 1.0], "{} case {n}: bottom row", fixture.robot);

        let j = robot.jacobian(q);
        for r in 0..DOF {
            for c in 0..DOF {
                let d = (j[(r, c)] - case.jacobian[r][c]).abs();
                let (tol, worst) =
                    if r < 3 { (LINEAR_JACOBIAN_TOL_MM, &mut worst_jv) } else { (ROTATION_TOL, &mut worst_jw) };
                *worst = worst.max(d);
                assert!(
                    d <= tol,
                    "{} case {n} q={q:?}: J[{r}][{c}] {} vs peer {}",
                    fixture.robot,
                    j[(r, c)],
                    case.jacobian[r][c]
                );
            }
        }
    }
    eprintln!(
        "{} vs {}: {} cases, worst |Δp| {worst_p:.1e} mm, |ΔR| {worst_r:.1e}, |ΔJv| {worst_jv:.1e} mm/rad, |ΔJω| {worst_jw:.1e}",
        fixture.robot,
        fixture.peer,
        fixture.cases.len()
    );
}

#[test]
fn manutec_r3_matches_the_peer() {
    check_fixture(include_str!("fixtures/peer_manutec_r3.json"), 200);
}

#[test]
fn kraft_matches_the_peer() {
    check_fixture(include_str!("fixtures/peer_kraft.json"), 200);
}

/// The Table 4.5 check poses are the first fixture cases; the peer reproduces them, so this
/// also pins the fixture file itself to the thesis.
#[test]
fn the_peer_reproduces_table_4_5() {
    let (fixture, _) = load(include_str!("fixtures/peer_manutec_r3.json"));
    let expected: [[f64; 3]; 8] = [
        [0.0, 0.0, -665.0],
        [1330.0, 0.0, 665.0],
        [830.0, 0.0, 165.0],
        [0.0, 0.0, 335.0],
        [-1330.0, 0.0, 665.0],
        [330.0, 0.0, 665.0],
        [-500.0, 0.0, -165.0],
        [500.0, 0.0, 1495.0],
    ];
    for (case, p) in fixture.cases.iter().zip(expected) {
        for (row, want) in case.flange.iter().zip(p) {
            assert!((row[3] - want).abs() < 1e-9, "{:?}: {:?}", case.q_rad, case.flange);
        }
    }
}
