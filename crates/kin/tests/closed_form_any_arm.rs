//! The closed form on synthetic spherical-wrist arms of every case the solver distinguishes
//! for joints 1–3 (axes 2 and 3 parallel, 1 and 2 parallel, 1 and 2 meeting, 2 and 3
//! meeting, and Pieper's general case of three skew axes), as general chains with random
//! origins and axes: every solution reaches the target and the configuration that made it is
//! always among them.

#![allow(clippy::print_stderr)]

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{DOF, JointVector, Robot, pose_error};

/// Which axes of joints 1–3 are made special.
#[derive(Debug, Clone, Copy)]
enum Case {
    Parallel23,
    Parallel12,
    Meet12,
    Meet23,
    Skew,
}

fn random_unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.2 && n < 1.0 {
            return v.map(|x| x / n);
        }
    }
}

/// A general-chain description: joints 1–3 shaped by `case`, a spherical wrist (joints 5 and
/// 6 at joint 4's origin), random elsewhere.
fn arm(case: Case, rng: &mut ChaCha8Rng) -> String {
    let mut text = String::from("name = \"synthetic\"\nflange = [20, -10, 90, 15, -30, 40]\n");
    let fmt = |v: &[f64]| v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ");
    for k in 1..=DOF {
        let mut origin: [f64; 6] =
            std::array::from_fn(
                |i| if i < 3 { rng.random_range(-300.0..300.0) } else { rng.random_range(-180.0..180.0) },
            );
        let mut axis = random_unit(rng);
        match (case, k) {
            // Along z in a frame that keeps the previous frame's orientation: parallel axes.
            (Case::Parallel23, 2) | (Case::Parallel12, 1) => axis = [0.0, 0.0, 1.0],
            (Case::Parallel23, 3) | (Case::Parallel12, 2) => {
                origin[3..].fill(0.0);
                axis = [0.0, 0.0, 1.0];
            }
            (Case::Meet12, 2) | (Case::Meet23, 3) => origin[..3].fill(0.0),
            (_, 5 | 6) => origin[..3].fill(0.0),
            _ => {}
        }
        text.push_str(&format!(
            "\n[[joint]]\nname = \"J{k}\"\norigin = [{}]\naxis = [{}]\nmin_deg = -170\nmax_deg = 170\n",
            fmt(&origin),
            fmt(&axis)
        ));
    }
    text
}

#[test]
fn every_case_of_the_first_three_axes_is_solved() {
    let mut rng = ChaCha8Rng::seed_from_u64(314);
    for case in [Case::Parallel23, Case::Parallel12, Case::Meet12, Case::Meet23, Case::Skew] {
        let (mut solved, mut most) = (0, 0);
        for arm_number in 0..10 {
            let robot = Robot::from_toml_str(&arm(case, &mut rng), "synthetic.toml").unwrap();
            assert!(
                robot.closed_form_refusal().is_none(),
                "{case:?} arm {arm_number}: {:?}",
                robot.closed_form_refusal()
            );
            for _ in 0..100 {
                let q: JointVector =
                    std::array::from_fn(|_| rng.random_range(-170f64.to_radians()..170f64.to_radians()));
                let target = robot.tcp_pose(&q);
                let solutions = robot.ik_analytic(&target, q[3]).unwrap_or_else(|e| panic!("{case:?} {q:?}: {e}"));
                most = most.max(solutions.len());
                for s in &solutions {
                    let (ep, eo) = pose_error(&robot.tcp_pose(&s.q), &target);
                    assert!(ep < 1e-6 && eo < 1e-9, "{case:?} arm {arm_number}: {ep} mm {eo} rad");
                }
                let found = solutions.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6));
                assert!(found, "{case:?} arm {arm_number}: {q:?} not among {} solutions", solutions.len());
                solved += 1;
            }
        }
        eprintln!("{case:?}: {solved} targets, up to {most} solutions");
    }
}
