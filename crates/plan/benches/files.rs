//! A million-point `.ref`: read, write, and both (the budget is 1 s for the pair in release).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_plan::trajectory::{Header, RefStyle, Trajectory};

const POINTS: usize = 1_000_000;

/// A random walk of the six joints, values like those the planner writes.
fn trajectory() -> Trajectory {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut q = [0.0f64; 6];
    let points = (0..POINTS)
        .map(|_| {
            for v in &mut q {
                *v = (*v + rng.random_range(-0.5..0.5)).clamp(-190.0, 190.0);
            }
            q
        })
        .collect();
    let mut header = Header::named("bench001");
    header.previous = Some("bench000".into());
    Trajectory::new(header, points)
}

fn files(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("million.ref");
    let copy = dir.path().join("copy.ref");
    trajectory().write_ref(&path, RefStyle::Legacy).expect("write the input");
    let bytes = std::fs::metadata(&path).expect("size").len();

    let mut group = c.benchmark_group("ref_1M_points");
    group.sample_size(10);
    // Reported as file bytes per second.
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function("read", |b| b.iter(|| black_box(Trajectory::read_ref(&path).expect("read"))));
    let loaded = Trajectory::read_ref(&path).expect("read");
    group.bench_function("write", |b| b.iter(|| loaded.write_ref(&copy, RefStyle::Legacy).expect("write")));
    group.bench_function("read_and_write", |b| {
        b.iter(|| Trajectory::read_ref(&path).expect("read").write_ref(&copy, RefStyle::Legacy).expect("write"))
    });
    group.finish();
}

criterion_group!(benches, files);
criterion_main!(benches);
