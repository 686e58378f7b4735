//! The closed form over any chain gives the Manutec R3 exactly what the first solver, written
//! for its DH pattern, gave: the same configurations with the same labels and the same
//! 2π-equivalents (`tests/fixtures/manutec_closed_form.txt`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{AnalyticSolution, JointVector, Robot};

/// One solution as the fixture writes it: `Front/Up/NoFlip [q1, …, q6]` (deg).
fn parse(line: &str) -> (String, Vec<f64>) {
    let (label, joints) = line.trim().split_once(' ').expect("label and joints");
    let q = joints.trim_matches(['[', ']']).split(", ").map(|v| v.parse().expect("a number")).collect();
    (label.to_string(), q)
}

fn label(s: &AnalyticSolution) -> String {
    let c = s.configuration;
    format!("{:?}/{:?}/{:?}", c.shoulder, c.elbow, c.wrist)
}

#[test]
fn manutec_solutions_are_those_of_the_first_solver() {
    let text = include_str!("fixtures/manutec_closed_form.txt");
    let mut cases: Vec<Vec<(String, Vec<f64>)>> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        if line.starts_with("Q ") {
            cases.push(Vec::new());
        } else if let Some(case) = cases.last_mut() {
            case.push(parse(line));
        }
    }
    assert_eq!(cases.len(), 40);
    let robot = Robot::builtin("manutec-r3").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for expected in cases {
        let q: JointVector =
            std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad));
        let solutions = robot.ik_analytic(&robot.tcp_pose(&q), q[3]).unwrap();
        assert_eq!(solutions.len(), expected.len(), "{q:?}");
        for (want_label, want_q) in &expected {
            let found = solutions.iter().any(|s| {
                label(s) == *want_label && s.q.iter().zip(want_q).all(|(a, b)| (a.to_degrees() - b).abs() < 1e-5)
            });
            assert!(found, "{q:?}: {want_label} {want_q:?} missing from {solutions:?}");
        }
    }
}
