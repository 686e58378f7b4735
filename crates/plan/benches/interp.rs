//! Interpolation and filtering of 1500 via points, the most the thesis's Trajeto took
//! (Annex VIII.1.2); the budget is 10 ms in release.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_plan::interp::{Filter, InterpOptions, filter, interpolate};

/// Via points a few degrees apart, interpolated as finely as §8.1.5's valve turn (about a
/// hundred points per interval).
fn via_points() -> Vec<[f64; 6]> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut q = [0.0f64; 6];
    (0..1500)
        .map(|_| {
            for v in &mut q {
                *v += rng.random_range(-3.0..3.0);
            }
            q
        })
        .collect()
}

fn interp(c: &mut Criterion) {
    let via = via_points();
    let options = InterpOptions { speed: 10, full_speed_step_deg: 0.025 };
    let points = interpolate(&via, &options, &mut trajeto_plan::Job::unattended()).expect("interpolate").len();
    let mut group = c.benchmark_group("via_1500");
    // Reported as interpolated points per second.
    group.throughput(Throughput::Elements(points as u64));
    for (name, window) in
        [("triangular_a5", Filter::Triangular { a: 5 }), ("rectangular_a5", Filter::Rectangular { a: 5 })]
    {
        group.bench_function(name, |b| {
            b.iter(|| {
                filter(
                    &interpolate(black_box(&via), &options, &mut trajeto_plan::Job::unattended()).expect("interpolate"),
                    window,
                )
                .expect("filter")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, interp);
criterion_main!(benches);
