//! The trajectory generator on the thesis's tasks: the 25-segment pin insertion (Table 8.3),
//! and how planning time grows with the divisions per segment (m = 30, 300, 3000).

#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trajeto_io::Disk;
use trajeto_plan::{Job, PlanOptions, Task, plan};

fn task(name: &str) -> Task {
    Task::from_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/chapter8").join(name)).unwrap()
}

fn pin_insertion(c: &mut Criterion) {
    let task = task("pin_insertion.toml");
    let robot = task.load_robot_from(&Disk::unbounded(), "task").unwrap();
    c.bench_function("plan/pin_insertion_25_segments", |b| {
        b.iter(|| plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).unwrap())
    });
}

fn divisions(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan/pin_insertion_divisions");
    group.sample_size(10);
    for m in [30, 300, 3000] {
        let mut task = task("pin_insertion.toml");
        for s in &mut task.segments {
            s.divisions = Some(m);
        }
        let robot = task.load_robot_from(&Disk::unbounded(), "task").unwrap();
        group.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended()).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, pin_insertion, divisions);
criterion_main!(benches);
