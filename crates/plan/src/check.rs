//! Trajectory checks: every point of a joint trajectory through the cell's collision tests,
//! gathered into intervals of consecutive colliding points per test (thesis Table 8.5).

use std::collections::BTreeMap;

use trajeto_kin::JointVector;
use trajeto_scene::{Checker, CollisionTest, Contact, Engine, PosedBody};

use crate::report::CollisionInterval;

/// What to check and how.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    pub tests: Vec<CollisionTest>,
    /// Enlarges every test, mm (the thesis's "variável de segurança"). Trajeto used 0.05.
    pub safety_mm: f64,
    pub engine: Engine,
}

/// The result of checking a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryCheck {
    pub checked_points: usize,
    /// Per test, in test order, then by first point.
    pub intervals: Vec<CollisionInterval>,
    /// One flag per point: true where any test found a contact.
    pub colliding: Vec<bool>,
}

/// An interval being gathered for one test.
struct Open {
    first: usize,
    last: usize,
    parts: Vec<String>,
    min_distance_mm: Option<f64>,
}

/// Checks every point (1-based in the result, as the thesis counts them).
pub fn check_trajectory(checker: &Checker, points: &[JointVector], options: &CheckOptions) -> TrajectoryCheck {
    let mut body = PosedBody::new();
    let mut contacts: Vec<Contact> = Vec::new();
    let mut open: BTreeMap<CollisionTest, Open> = BTreeMap::new();
    let mut intervals: Vec<(CollisionTest, CollisionInterval)> = Vec::new();
    let mut colliding = vec![false; points.len()];
    for (i, q) in points.iter().enumerate() {
        let number = i + 1;
        checker.check_with(&mut body, q, &options.tests, options.safety_mm, options.engine, &mut contacts);
        colliding[i] = !contacts.is_empty();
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
                intervals.push((test, close(test, o)));
            }
        }
    }
    intervals.extend(std::mem::take(&mut open).into_iter().map(|(test, o)| (test, close(test, o))));
    intervals.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.first.cmp(&b.1.first)));
    TrajectoryCheck {
        checked_points: points.len(),
        intervals: intervals.into_iter().map(|(_, i)| i).collect(),
        colliding,
    }
}

fn close(test: CollisionTest, o: Open) -> CollisionInterval {
    CollisionInterval {
        test: test.name().to_string(),
        first: o.first,
        last: o.last,
        parts: o.parts,
        min_distance_mm: o.min_distance_mm,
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
        let result = check_trajectory(&checker, &points, &options);
        let spans: Vec<(usize, usize)> = result.intervals.iter().map(|i| (i.first, i.last)).collect();
        assert_eq!(spans, [(2, 3), (5, 5)]);
        assert_eq!(result.colliding, [false, true, true, false, true]);
        assert_eq!(result.intervals[0].test, "limits");
    }
}
