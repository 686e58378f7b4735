//! Trajectory checks: every point of a joint trajectory through the cell's collision tests,
//! gathered into intervals of consecutive colliding points per test (thesis Table 8.5).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use trajeto_kin::JointVector;
use trajeto_scene::{Checker, CollisionTest, Contact, Engine, PosedBody};

use crate::PlanError;
use crate::job::{Job, Progress, Stop};
use crate::report::CollisionInterval;

/// The safety margin the thesis's Trajeto used, mm; every collision test defaults to it.
pub const DEFAULT_SAFETY_MM: f64 = 0.05;

/// Largest safety margin accepted, mm.
pub const MAX_SAFETY_MM: f64 = 10_000.0;

/// Points between two progress reports of a check.
const REPORT_EVERY: usize = 256;

/// What to check and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckOptions {
    pub tests: Vec<CollisionTest>,
    /// Enlarges every test, mm (the thesis's "variável de segurança"). Default
    /// [`DEFAULT_SAFETY_MM`].
    pub safety_mm: f64,
    /// Default the thesis's.
    pub engine: Engine,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self { tests: vec![CollisionTest::All], safety_mm: DEFAULT_SAFETY_MM, engine: Engine::Thesis }
    }
}

impl CheckOptions {
    /// A safety margin from 0 to [`MAX_SAFETY_MM`], and at least one test.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(0.0..=MAX_SAFETY_MM).contains(&self.safety_mm) {
            return Err(PlanError::BadOption { option: "safety margin", range: "from 0 to 10000 mm" });
        }
        if self.tests.is_empty() {
            return Err(PlanError::BadOption { option: "collision tests", range: "at least one test" });
        }
        Ok(())
    }
}

/// The result of checking a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryCheck {
    pub checked_points: usize,
    /// Per test, in test order, then by first point.
    pub intervals: Vec<CollisionInterval>,
    /// One flag per checked point: true where any test found a contact.
    pub colliding: Vec<bool>,
    /// Set when the job was cancelled or reached a limit before the last point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stop>,
}

/// An interval being gathered for one test.
struct Open {
    first: usize,
    last: usize,
    parts: Vec<String>,
    min_distance_mm: Option<f64>,
}

/// Checks every point (1-based in the result, as the thesis counts them), reporting
/// [`Progress::Step`] every few hundred points.
pub fn check_trajectory(
    checker: &Checker,
    points: &[JointVector],
    options: &CheckOptions,
    job: &mut Job,
) -> Result<TrajectoryCheck, PlanError> {
    options.validate()?;
    let mut body = PosedBody::new();
    let mut contacts: Vec<Contact> = Vec::new();
    let mut open: BTreeMap<CollisionTest, Open> = BTreeMap::new();
    let mut intervals: Vec<(CollisionTest, CollisionInterval)> = Vec::new();
    let mut colliding = Vec::with_capacity(points.len());
    let mut stopped = None;
    for (i, q) in points.iter().enumerate() {
        if i % REPORT_EVERY == 0
            && let Err(stop) = job.report(Progress::Step { done: i, total: points.len() }, 0, 0)
        {
            stopped = Some(stop);
            break;
        }
        let number = i + 1;
        checker.check_with(&mut body, q, &options.tests, options.safety_mm, options.engine, &mut contacts);
        colliding.push(!contacts.is_empty());
        for c in &contacts {
            let entry = open.entry(c.test).or_insert_with(|| Open {
                first: number,
                last: number,
                parts: c.parts.to_vec(),
                min_distance_mm: None,
            });
            entry.last = number;
            if let Some(d) = c.distance_mm {
                entry.min_distance_mm = Some(entry.min_distance_mm.map_or(d, |m| m.min(d)));
            }
        }
        // Close the intervals of tests that found nothing at this point.
        let ended: Vec<CollisionTest> = open.iter().filter(|(_, o)| o.last != number).map(|(t, _)| *t).collect();
        for test in ended {
            if let Some(o) = open.remove(&test) {
                intervals.push((test, close(test, o, options.safety_mm)));
            }
        }
    }
    intervals.extend(std::mem::take(&mut open).into_iter().map(|(test, o)| (test, close(test, o, options.safety_mm))));
    intervals.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.first.cmp(&b.1.first)));
    Ok(TrajectoryCheck {
        checked_points: colliding.len(),
        intervals: intervals.into_iter().map(|(_, i)| i).collect(),
        colliding,
        stopped,
    })
}

fn close(test: CollisionTest, o: Open, safety_mm: f64) -> CollisionInterval {
    CollisionInterval {
        test,
        first: o.first,
        last: o.last,
        parts: o.parts,
        min_distance_mm: o.min_distance_mm,
        confirmed: o.min_distance_mm.is_none_or(|d| d <= safety_mm),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trajeto_kin::Robot;
    use trajeto_scene::Cell;

    #[test]
    fn limits_intervals_are_consecutive_points() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let checker = Checker::new(&robot, &Cell::empty("manutec-r3"));
        let inside = [0.0; 6];
        let outside = [0.0, 0.0, 0.0, 0.0, 2.2, 0.0]; // joint 5 past 120°
        let points = [inside, outside, outside, inside, outside];
        let options = CheckOptions { tests: vec![CollisionTest::Limits], safety_mm: 0.0, engine: Engine::Thesis };
        let result = check_trajectory(&checker, &points, &options, &mut Job::unattended()).unwrap();
        let spans: Vec<(usize, usize)> = result.intervals.iter().map(|i| (i.first, i.last)).collect();
        assert_eq!(spans, [(2, 3), (5, 5)]);
        assert_eq!(result.colliding, [false, true, true, false, true]);
        assert_eq!(result.intervals[0].test, CollisionTest::Limits);
        assert!(result.intervals[0].confirmed);
    }

    #[test]
    fn a_cancelled_check_says_how_far_it_got() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let checker = Checker::new(&robot, &Cell::empty("manutec-r3"));
        let points = vec![[0.0; 6]; 10_000];
        let mut job = Job::new(crate::job::Limits::default(), crate::job::CancelToken::new(), |p| match p {
            Progress::Step { done, .. } if done >= 1024 => std::ops::ControlFlow::Break(()),
            _ => std::ops::ControlFlow::Continue(()),
        });
        let result = check_trajectory(&checker, &points, &CheckOptions::default(), &mut job).unwrap();
        assert_eq!(result.stopped, Some(Stop::Interrupted));
        assert_eq!(result.checked_points, 1024);
    }
}
