//! Collision checks of the Manutec with a pin tool in cells of random obstacles.
//!
//! `cargo bench -p trajeto-scene -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{JointVector, Pose, Robot};
use trajeto_scene::{Cell, CellObject, Checker, CollisionTest, Engine, Object, Placement, PosedBody, Role, Shape};

/// The Manutec with a 120 mm pin, and `n` primitives scattered 0.9–2.5 m around it, none
/// within 20 mm of the arm at [`Q_DEG`] (so that no check stops early).
fn cell(n: usize) -> (Robot, Cell) {
    let (robot, mut cell) = scattered(2 * n);
    let near = Checker::new(&robot, &cell).check(&q_deg(Q_DEG), &ALL, 20.0, Engine::Exact);
    let mut kept = 0;
    cell.objects.retain(|o| {
        let keep = o.role == Role::Tool || (kept < n && !near.iter().any(|c| c.parts[1] == o.object.name));
        kept += usize::from(keep && o.role != Role::Tool);
        keep
    });
    assert_eq!(kept, n);
    (robot, cell)
}

fn scattered(n: usize) -> (Robot, Cell) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut cell = Cell::empty("manutec-r3");
    cell.mounting.tool = Pose::from_translation(0.0, 0.0, 120.0);
    let pin = Object::primitive("Pino", Shape::Cylinder { radius_mm: 5.0, height_mm: 120.0 }, Placement::IDENTITY);
    cell.objects.push(CellObject { role: Role::Tool, object: pin, mount: Pose::IDENTITY });
    for i in 0..n {
        let (azimuth, radius, z): (f64, f64, f64) = (
            rng.random_range(0.0..std::f64::consts::TAU),
            rng.random_range(900.0..2500.0),
            rng.random_range(0.0..2000.0),
        );
        let mut size = || rng.random_range(20.0..150.0);
        let shape = match i % 3 {
            0 => Shape::Sphere { radius_mm: size() },
            1 => Shape::Cylinder { radius_mm: size() / 2.0, height_mm: size() },
            _ => Shape::Box { x_mm: size(), y_mm: size(), z_mm: size() },
        };
        let placement = Placement::from_array([radius * azimuth.cos(), radius * azimuth.sin(), z, 10.0, 20.0, 30.0]);
        let role = [Role::Obstacle, Role::Panel, Role::Module][i % 3];
        cell.objects.push(CellObject {
            role,
            object: Object::primitive(format!("p{i}"), shape, placement),
            mount: Pose::IDENTITY,
        });
    }
    (cell.robot().expect("built-in robot"), cell)
}

fn q_deg(q: [f64; 6]) -> JointVector {
    q.map(f64::to_radians)
}

const ALL: [CollisionTest; 1] = [CollisionTest::All];
const Q_DEG: [f64; 6] = [10.0, 20.0, 30.0, 0.0, 40.0, 0.0];

fn one_configuration(c: &mut Criterion) {
    let (robot, cell) = cell(100);
    let checker = Checker::new(&robot, &cell);
    let q = q_deg(Q_DEG);
    let mut body = PosedBody::new();
    let mut out = Vec::new();
    let mut group = c.benchmark_group("one configuration, 100 primitives, all tests");
    for engine in [Engine::Thesis, Engine::Exact] {
        group.bench_function(BenchmarkId::new("any_contact", engine), |b| {
            b.iter(|| checker.any_contact_with(&mut body, black_box(&q), &ALL, 0.0, engine))
        });
        group.bench_function(BenchmarkId::new("check", engine), |b| {
            b.iter(|| checker.check_with(&mut body, black_box(&q), &ALL, 0.0, engine, &mut out))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let q = q_deg(Q_DEG);
    let mut group = c.benchmark_group("thesis check, all tests, by cell size");
    for n in [10, 100, 1000] {
        let (robot, cell) = cell(n);
        let checker = Checker::new(&robot, &cell);
        let mut body = PosedBody::new();
        let mut out = Vec::new();
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| checker.check_with(&mut body, black_box(&q), &ALL, 0.0, Engine::Thesis, &mut out))
        });
    }
    group.finish();
}

fn trajectory(c: &mut Criterion) {
    let (robot, cell) = cell(100);
    let checker = Checker::new(&robot, &cell);
    let (from, to) = (q_deg([-60.0, -10.0, 10.0, -90.0, -60.0, -90.0]), q_deg([60.0, 30.0, 60.0, 90.0, 60.0, 90.0]));
    let path: Vec<JointVector> = (0..10_000)
        .map(|i| {
            let t = i as f64 / 9_999.0;
            std::array::from_fn(|k| from[k] + (to[k] - from[k]) * t)
        })
        .collect();
    let mut body = PosedBody::new();
    let mut group = c.benchmark_group("trajectory of 10 000 configurations, 100 primitives, all tests");
    group.sample_size(20);
    group.bench_function("thesis", |b| {
        b.iter(|| path.iter().filter(|q| checker.any_contact_with(&mut body, q, &ALL, 0.0, Engine::Thesis)).count())
    });
    group.finish();
}

criterion_group!(benches, one_configuration, scaling, trajectory);
criterion_main!(benches);
