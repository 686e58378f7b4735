//! Success rate of the numeric inverse kinematics with default options on seeded random
//! reachable targets: a random configuration within the limits gives the target pose, and
//! the seed is that configuration moved by up to ±20° per joint, clamped into the limits.
//! The speed of the same solves is measured in `benches/kinematics.rs`, not here.

#![allow(clippy::print_stderr)] // the tests report their figures on stderr (`-- --nocapture`)

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{IkOptions, JointVector, Robot, pose_error};

const TARGETS: usize = 1000;
const SEED_OFFSET_DEG: f64 = 20.0;
const REQUIRED_RATE: f64 = 0.995;

struct Outcome {
    converged: usize,
    iterations: Vec<usize>,
    failures: Vec<(JointVector, JointVector, f64, f64)>,
}

fn run(name: &str, seed: u64) -> Outcome {
    let robot = Robot::builtin(name).expect("built-in robot");
    let options = IkOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let offset = SEED_OFFSET_DEG.to_radians();
    let mut outcome = Outcome { converged: 0, iterations: Vec::with_capacity(TARGETS), failures: Vec::new() };
    for _ in 0..TARGETS {
        let q: JointVector =
            std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad));
        let mut start: JointVector = std::array::from_fn(|i| q[i] + rng.random_range(-offset..=offset));
        robot.clamp_to_limits(&mut start);
        let target = robot.tcp_pose(&q);
        let sol = robot.ik_numeric(&target, &start, &options).expect("finite input");
        // Whatever the status says, the joints stay in limits and the reported errors are true.
        assert!(robot.check_limits(&sol.q).is_ok(), "{name}: {:?} outside the limits", sol.q);
        let (ep, eo) = pose_error(&robot.tcp_pose(&sol.q), &target);
        assert!(
            (ep - sol.position_error_mm).abs() < 1e-9 && (eo.to_degrees() - sol.orientation_error_deg).abs() < 1e-9
        );
        if sol.converged {
            assert!(ep <= options.position_tolerance_mm && eo.to_degrees() <= options.orientation_tolerance_deg);
            outcome.converged += 1;
            outcome.iterations.push(sol.iterations);
        } else {
            outcome.failures.push((q, start, sol.position_error_mm, sol.orientation_error_deg));
        }
    }
    outcome.iterations.sort_unstable();
    let rate = outcome.converged as f64 / TARGETS as f64;
    let median = outcome.iterations.get(outcome.iterations.len() / 2).copied().unwrap_or(0);
    let max = outcome.iterations.last().copied().unwrap_or(0);
    eprintln!(
        "{name}: {}/{TARGETS} converged ({:.1} %), iterations median {median}, max {max}",
        outcome.converged,
        100.0 * rate
    );
    for (q, start, ep, eo) in outcome.failures.iter().take(10) {
        let deg = |v: &JointVector| v.map(|x| (x.to_degrees() * 100.0).round() / 100.0);
        eprintln!("  failed: q = {:?} deg, seed = {:?} deg, left {ep:.3} mm {eo:.3}°", deg(q), deg(start));
    }
    outcome
}

#[test]
fn manutec_converges_from_seeds_within_20_degrees() {
    let outcome = run("manutec-r3", 2024);
    let rate = outcome.converged as f64 / TARGETS as f64;
    assert!(rate >= REQUIRED_RATE, "manutec-r3: {:.1} % < {:.1} %", 100.0 * rate, 100.0 * REQUIRED_RATE);
}

#[test]
fn kraft_converges_from_seeds_within_20_degrees() {
    let outcome = run("kraft", 2025);
    let rate = outcome.converged as f64 / TARGETS as f64;
    assert!(rate >= REQUIRED_RATE, "kraft: {:.1} % < {:.1} %", 100.0 * rate, 100.0 * REQUIRED_RATE);
}
