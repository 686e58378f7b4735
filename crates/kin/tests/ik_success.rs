//! Success rate of the numeric inverse kinematics with default options on seeded random
//! reachable targets: a random configuration within the limits gives the target pose, and
//! the seed is that configuration moved by up to ±20° per joint, clamped into the limits.
//! The thesis's two robots, and arms of every chain form from `examples/robots/`: the UR5 and
//! UR10 (no closed form: their wrist is offset) as DH tables and the UR5 as URDF, the Puma,
//! KR 5 and IRB 140, the random modified-DH arm, a KUKA and the random arm as URDF general
//! chains. The speed of the same solves is measured in `benches/kinematics.rs`, not here.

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

/// `name` is a built-in robot or a file under `examples/robots/`.
fn run(name: &str, seed: u64) -> Outcome {
    let path = format!("{}/../../examples/robots/{name}", env!("CARGO_MANIFEST_DIR"));
    let robot = if Robot::is_builtin(name) { Robot::builtin(name) } else { Robot::load(&path) }.expect("a robot");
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

/// Runs `name`'s targets and requires [`REQUIRED_RATE`].
fn assert_converges(name: &str, seed: u64) {
    let outcome = run(name, seed);
    let rate = outcome.converged as f64 / TARGETS as f64;
    assert!(rate >= REQUIRED_RATE, "{name}: {:.1} % < {:.1} %", 100.0 * rate, 100.0 * REQUIRED_RATE);
}

#[test]
fn manutec_converges_from_seeds_within_20_degrees() {
    assert_converges("manutec-r3", 2024);
}

#[test]
fn kraft_converges_from_seeds_within_20_degrees() {
    assert_converges("kraft", 2025);
}

/// The arm the issue names: no closed form (axes 4 and 6 are parallel), so the numeric
/// method must not give up.
#[test]
fn ur5_converges_from_seeds_within_20_degrees() {
    assert_converges("ur5.toml", 2026);
    assert_converges("urdf/ur5.urdf", 2027);
}

#[test]
fn every_chain_form_converges_from_seeds_within_20_degrees() {
    let arms = [
        ("ur10.toml", 2028),
        ("puma560.toml", 2029),
        ("kr5.toml", 2030),
        ("irb140.toml", 2031),
        ("random-mdh.toml", 2032),
        ("urdf/kr16_2.urdf", 2033),
        ("urdf/random-6r.urdf", 2034),
    ];
    for (name, seed) in arms {
        assert_converges(name, seed);
    }
}
