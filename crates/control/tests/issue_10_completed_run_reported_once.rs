//! A run that completed handed the arm over to the keyboard mode, and the hand-over reported the
//! same run again as interrupted: a server keeping the last run's end showed "interrupted" for
//! every completed run.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use common::Bench;
use trajeto_control::state::{Event, Mode, RunEnd};
use trajeto_control::{RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};

#[test]
fn a_completed_run_is_reported_once_and_as_completed() {
    let bench = Bench::start(&[]);
    let here = bench.supervisor.snapshot().unwrap().slave_deg;
    let mut there = here;
    there[0] += 2.0;
    let trajectory = Trajectory::new(Header::named("short"), vec![here, there]);
    let items = vec![RunItem::new("short", &trajectory, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions::default()).unwrap();
    let mut ends = Vec::new();
    bench.event(30.0, |e| match e {
        Event::RunFinished { summary } => {
            ends.push(summary.end);
            false
        }
        Event::ModeChanged { from: Mode::Automatic, to } => *to == Mode::Keyboard,
        _ => false,
    });
    assert_eq!(ends, [RunEnd::Completed]);
}
