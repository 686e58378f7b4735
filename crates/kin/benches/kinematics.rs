//! Criterion benchmarks of the kinematics hot paths, on fixed seeded inputs.
//!
//! `cargo bench -p trajeto-kin --bench kinematics -- --warm-up-time 1 --measurement-time 3`
//!
//! Beside the thesis's two robots, one arm of each chain form with a spherical wrist: the
//! Puma 560 as its standard DH table (`examples/robots/puma560.toml`), the same Puma written
//! as a modified (Craig) table by `Chain::as_dh`, and the KUKA KR 16-2's URDF, a general
//! chain; and the time to read a URDF into a robot.
//!
//! Each benchmark cycles through a set of [`INPUTS`] precomputed inputs, so the figure is the
//! mean over many configurations rather than one lucky one. Targets (release build):
//! FK ≤ 100 ns, Jacobian ≤ 200 ns, analytic IK (all solutions) ≤ 1 µs, numeric IK from a seed
//! within 20° ≤ 10 µs median. The criterion figure of the numeric IK is a mean that includes
//! the rare non-converging solves (each runs the whole iteration budget), so after the
//! criterion runs this bench also times every one of [`IK_TARGETS`] solves on its own and
//! prints the median and tail of that distribution (skipped in `cargo test --benches`).

#![allow(clippy::unwrap_used, clippy::print_stdout, missing_debug_implementations)]

use std::hint::black_box;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group};
use nalgebra::Matrix6;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_io::{Disk, Memory, Source, TEXT_FILE_LIMIT};
use trajeto_kin::pinv::{damped_least_squares, greville};
use trajeto_kin::{Convention, IkOptions, JointGeometry, JointVector, Pose, Robot};

/// Inputs per benchmark; a power of two so the index wraps with a mask.
const INPUTS: usize = 256;
/// Targets of the per-solve IK timing.
const IK_TARGETS: usize = 1000;
/// Repetitions of each solve in that timing (the mean of them is one sample).
const IK_REPEATS: usize = 20;
const SEED_OFFSET_DEG: f64 = 20.0;
/// The robots benchmarked, by label: see [`robot`].
const ROBOTS: [&str; 5] = ["manutec-r3", "kraft", "puma560", "puma560-mdh", "kr16_2-urdf"];
/// Those with a closed form.
const CLOSED_FORM: [&str; 4] = ["manutec-r3", "puma560", "puma560-mdh", "kr16_2-urdf"];

fn example(file: &str) -> String {
    format!("{}/../../examples/robots/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// A robot by its bench label: a built-in, an example file, or the Puma as a modified table.
fn robot(label: &str) -> Robot {
    match label {
        "puma560" => Robot::load(&example("puma560.toml")).unwrap(),
        "kr16_2-urdf" => Robot::load(&example("urdf/kr16_2.urdf")).unwrap(),
        "puma560-mdh" => {
            let puma = robot("puma560");
            let rows = puma.chain().as_dh(Convention::Modified).expect("the Puma is a modified table too");
            let mut d = puma.to_description();
            d.convention = Some(Convention::Modified);
            for (j, row) in d.joints.iter_mut().zip(rows) {
                j.geometry = JointGeometry::Dh {
                    d_mm: row.d_mm(),
                    a_mm: row.a_mm(),
                    alpha_deg: row.alpha_rad().to_degrees(),
                    theta_offset_deg: row.theta_offset_rad().to_degrees(),
                    axis: None,
                };
            }
            Robot::from_description(d, "puma560-mdh").unwrap()
        }
        name => Robot::builtin(name).unwrap(),
    }
}

fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> JointVector {
    std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad))
}

fn configurations(robot: &Robot, seed: u64, n: usize) -> Vec<JointVector> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| random_q(robot, &mut rng)).collect()
}

/// `(target, seed)` pairs: the target is the TCP pose of a random configuration within the
/// limits, the seed that configuration moved by up to ±20° per joint and clamped into them
/// (the same recipe as `tests/ik_success.rs`).
fn ik_problems(robot: &Robot, seed: u64, n: usize) -> Vec<(Pose, JointVector)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let offset = SEED_OFFSET_DEG.to_radians();
    (0..n)
        .map(|_| {
            let q = random_q(robot, &mut rng);
            let mut start: JointVector = std::array::from_fn(|i| q[i] + rng.random_range(-offset..=offset));
            robot.clamp_to_limits(&mut start);
            (robot.tcp_pose(&q), start)
        })
        .collect()
}

/// Runs `f` on the inputs in turn, one per iteration.
fn cycle<T, R>(b: &mut criterion::Bencher<'_>, inputs: &[T], mut f: impl FnMut(&T) -> R) {
    assert!(inputs.len().is_power_of_two());
    let mask = inputs.len() - 1;
    let mut i = 0;
    b.iter(|| {
        i = (i + 1) & mask;
        f(black_box(&inputs[i]))
    });
}

fn forward(c: &mut Criterion) {
    let mut group = c.benchmark_group("fk");
    for name in ROBOTS {
        let robot = robot(name);
        let qs = configurations(&robot, 1, INPUTS);
        group.bench_function(BenchmarkId::new("tcp_pose", name), |b| cycle(b, &qs, |q| robot.tcp_pose(q)));
    }
    group.finish();
}

fn jacobian(c: &mut Criterion) {
    let mut group = c.benchmark_group("jacobian");
    for name in ROBOTS {
        let robot = robot(name);
        let qs = configurations(&robot, 2, INPUTS);
        group.bench_function(BenchmarkId::new("world", name), |b| cycle(b, &qs, |q| robot.jacobian(q)));
    }
    group.finish();
}

fn pseudoinverse(c: &mut Criterion) {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let js: Vec<Matrix6<f64>> = configurations(&robot, 3, INPUTS).iter().map(|q| robot.jacobian(q)).collect();
    let mut group = c.benchmark_group("pinv_6x6");
    group.bench_function("greville", |b| cycle(b, &js, greville));
    group.bench_function("damped_least_squares/lambda_1", |b| cycle(b, &js, |j| damped_least_squares(j, 1.0)));
    group.bench_function("damped_least_squares/lambda_0", |b| cycle(b, &js, |j| damped_least_squares(j, 0.0)));
    group.finish();
}

fn inverse(c: &mut Criterion) {
    let mut group = c.benchmark_group("ik");
    let options = IkOptions::default();
    for name in ROBOTS {
        let robot = robot(name);
        let problems = ik_problems(&robot, 4, INPUTS);
        group.bench_function(BenchmarkId::new("numeric_seed_20deg", name), |b| {
            cycle(b, &problems, |(target, seed)| robot.ik_numeric(target, seed, &options))
        });
    }
    for name in CLOSED_FORM {
        let robot = robot(name);
        let targets: Vec<(Pose, f64)> =
            configurations(&robot, 5, INPUTS).iter().map(|q| (robot.tcp_pose(q), q[3])).collect();
        group.bench_function(BenchmarkId::new("analytic_all", name), |b| {
            cycle(b, &targets, |(target, hint)| robot.ik_analytic(target, *hint))
        });
    }
    group.finish();
}

/// A URDF's text into a robot (the chain, its DH table when there is one, the body).
fn urdf_load(c: &mut Criterion) {
    let mut group = c.benchmark_group("urdf_load");
    for file in ["kr16_2", "ur5"] {
        let path = example(&format!("urdf/{file}.urdf"));
        let text = Disk::unbounded().read(std::path::Path::new(&path), TEXT_FILE_LIMIT).unwrap();
        let source = Memory::new().with_file("arm.urdf", text);
        group.bench_function(file, |b| b.iter(|| Robot::load_from(black_box(&source), "arm.urdf").unwrap()));
    }
    group.finish();
}

criterion_group!(benches, forward, jacobian, pseudoinverse, inverse, urdf_load);

/// Times each numeric solve on its own and prints the distribution over the targets.
fn ik_distribution() {
    let options = IkOptions::default();
    println!(
        "\nnumeric IK per solve, {IK_TARGETS} targets each, seed within ±{SEED_OFFSET_DEG}° (mean of {IK_REPEATS} repeats per target):"
    );
    // The seeds of tests/ik_success.rs, so the timed solves are the tested ones.
    for (name, rng_seed) in [("manutec-r3", 2024), ("kraft", 2025), ("puma560", 2029), ("kr16_2-urdf", 2033)] {
        let robot = robot(name);
        let problems = ik_problems(&robot, rng_seed, IK_TARGETS);
        let mut times_ns = Vec::with_capacity(IK_TARGETS);
        let mut converged = Vec::with_capacity(IK_TARGETS);
        for (target, seed) in &problems {
            let solution = robot.ik_numeric(target, seed, &options).unwrap();
            let start = Instant::now();
            for _ in 0..IK_REPEATS {
                black_box(robot.ik_numeric(black_box(target), black_box(seed), &options).unwrap());
            }
            let ns = start.elapsed().as_nanos() as f64 / IK_REPEATS as f64;
            times_ns.push(ns);
            if solution.converged {
                converged.push((ns, solution.iterations));
            }
        }
        times_ns.sort_by(f64::total_cmp);
        converged.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pct = |v: &[f64], p: f64| v[((v.len() as f64 * p) as usize).min(v.len() - 1)];
        let conv_ns: Vec<f64> = converged.iter().map(|c| c.0).collect();
        let mut iters: Vec<usize> = converged.iter().map(|c| c.1).collect();
        iters.sort_unstable();
        println!(
            "  {name:12}  all: median {:7.0} ns  p90 {:7.0} ns  p99 {:8.0} ns  max {:8.0} ns | converged {}/{IK_TARGETS}: median {:7.0} ns, {} iterations",
            pct(&times_ns, 0.5),
            pct(&times_ns, 0.9),
            pct(&times_ns, 0.99),
            times_ns[times_ns.len() - 1],
            converged.len(),
            pct(&conv_ns, 0.5),
            iters[iters.len() / 2],
        );
    }
}

fn main() {
    benches();
    if std::env::args().any(|a| a == "--bench") {
        ik_distribution();
    }
    Criterion::default().configure_from_args().final_summary();
}
