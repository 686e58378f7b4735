//! The trajectory generator (§5.1, Figs. 5.2–5.3): each segment is cut into `m` intermediate
//! poses, the recursive inverse kinematics runs from the current joints to each, and the joints
//! of every iteration are stored — they are the points sent to the controller.
//!
//! Two safeguards keep every stored point near the commanded path, which the thesis's
//! unlimited Newton step does not (it jumps off the path at the Manutec's wrist singularity
//! and where consecutive targets are far apart):
//! - the joint step of one iteration is limited (the task's `max_step_deg`), scaling the
//!   whole step so its direction is kept;
//! - an interval whose iterations stray further than the deviation limit from the path, or
//!   that does not converge, is split in two and planned again, down to
//!   [`PlanOptions::max_subdivision_depth`] halvings.
//!
//! A pose still unreached after that stops the task ([`Unreachable::Stop`]), or is passed at
//! the best attempt ([`Unreachable::Continue`], the thesis's behaviour).

use std::time::{Duration, Instant};

use trajeto_kin::{DOF, IkOptions, Inverse, JointVector, LimitPolicy, Pose, Robot};

use crate::orientation::OrientationPath;
use crate::path::PositionPath;
use crate::task::{Segment, Task};
use crate::{PlanError, Unreachable};

/// How the generator runs, beyond the task's own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Keep only the converged joints of each intermediate pose (`--converged-only`).
    /// Default false: every iteration is kept, as the thesis does.
    pub converged_only: bool,
    /// Split an interval on a straight segment when a point strays further than this, mm.
    /// Default 0.75 (never below the task's position tolerance).
    pub line_deviation_mm: f64,
    /// The same for arcs and circles, mm. Default 2.5.
    pub curve_deviation_mm: f64,
    /// Halvings allowed per interval. Default 8.
    pub max_subdivision_depth: u32,
    /// Default Greville's pseudoinverse, as the thesis.
    pub inverse: Inverse,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            converged_only: false,
            line_deviation_mm: 0.75,
            curve_deviation_mm: 2.5,
            max_subdivision_depth: 8,
            inverse: Inverse::Greville,
        }
    }
}

/// What happened in one segment (an Annex X row and more).
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOutcome {
    /// 1-based, as in the task file.
    pub index: usize,
    /// 1-based numbers of the segment's first and last stored points in the trajectory
    /// (`first > last` when it stored none).
    pub first_point: usize,
    pub last_point: usize,
    pub iterations: usize,
    /// Intermediate poses actually solved (m plus the subdivisions).
    pub targets: usize,
    pub converged: bool,
    pub target: Pose,
    pub target_xyz_rpy: [f64; 6],
    pub reached: Pose,
    pub final_q: JointVector,
    /// Largest distance of any stored point's TCP from the commanded path, mm.
    pub max_path_deviation_mm: f64,
    /// 1-based joints that were held at a limit.
    pub limited_joints: Vec<usize>,
    /// Intermediate poses left unreached under [`Unreachable::Continue`].
    pub unreached_targets: usize,
    /// Largest position error at an unreached pose, mm.
    pub worst_unreached_mm: f64,
    pub elapsed: Duration,
}

impl SegmentOutcome {
    pub fn points(&self) -> usize {
        (self.last_point + 1).saturating_sub(self.first_point)
    }
}

/// Where planning stopped when a pose could not be reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub segment: usize,
    /// Fraction of the segment's path where the unreachable intermediate pose lies.
    pub path_fraction: f64,
    pub target: Pose,
    pub position_error_mm: f64,
    pub orientation_error_deg: f64,
    /// Distance from where the arm stopped to the segment's target, mm.
    pub remaining_mm: f64,
}

/// A planned task: the joint trajectory and what happened per segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The start joints, then every stored iteration; rad.
    pub points: Vec<JointVector>,
    pub segments: Vec<SegmentOutcome>,
    /// Set when a segment could not be completed; the trajectory then stops there.
    pub failure: Option<Failure>,
}

impl Plan {
    pub fn complete(&self) -> bool {
        self.failure.is_none()
    }
}

/// Plans `task` for `robot`. `progress(done, total)` is called after each intermediate pose,
/// counting the task's nominal poses (the sum of its segments' divisions).
///
/// Errors are for tasks that cannot be started (start joints outside the limits, a
/// degenerate path); an unreachable pose ends planning early with [`Plan::failure`] set.
pub fn plan(
    robot: &Robot,
    task: &Task,
    options: &PlanOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Plan, PlanError> {
    let start = robot.joints_from_deg(&task.start_deg)?;
    robot.check_limits(&start)?;
    let mut from = robot.tcp_pose(&start);
    let mut paths = Vec::with_capacity(task.segments.len());
    for (i, segment) in task.segments.iter().enumerate() {
        let position = PositionPath::new(&segment.path, from.position_mm, segment.target.position_mm)
            .map_err(|e| PlanError::Segment { segment: i + 1, reason: e.to_string() })?;
        let orientation = OrientationPath::new(from.rotation, segment.target.rotation, segment.parameters.orientation);
        paths.push((position, orientation));
        from = segment.target;
    }

    let total: usize = task.segments.iter().map(|s| s.parameters.divisions).sum();
    let mut done = 0;
    let mut generator = Generator { robot, options, points: vec![start], q: start };
    let mut segments = Vec::with_capacity(task.segments.len());
    for (i, (segment, (position, orientation))) in task.segments.iter().zip(&paths).enumerate() {
        let started = Instant::now();
        let first_point = generator.points.len() + 1;
        let mut stats = SegmentStats::default();
        let m = segment.parameters.divisions;
        let mut failure = None;
        for k in 1..=m {
            let interval = Interval { t_lo: (k - 1) as f64 / m as f64, t_hi: k as f64 / m as f64 };
            let path = SegmentPath { position, orientation, segment };
            if let Err(f) = generator.solve(&path, interval, 0, &mut stats) {
                let remaining_mm = (segment.target.position_mm - robot.tcp_pose(&generator.q).position_mm).norm();
                failure = Some(Failure { segment: i + 1, remaining_mm, ..*f });
                break;
            }
            done += 1;
            progress(done, total);
        }
        let reached = robot.tcp_pose(&generator.q);
        segments.push(SegmentOutcome {
            index: i + 1,
            first_point,
            last_point: generator.points.len(),
            iterations: stats.iterations,
            targets: stats.targets,
            converged: failure.is_none() && stats.final_reached,
            target: segment.target,
            target_xyz_rpy: segment.target_xyz_rpy,
            reached,
            final_q: generator.q,
            max_path_deviation_mm: stats.max_deviation_mm,
            limited_joints: (0..DOF).filter(|&j| stats.limited[j]).map(|j| j + 1).collect(),
            unreached_targets: stats.unreached,
            worst_unreached_mm: stats.worst_unreached_mm,
            elapsed: started.elapsed(),
        });
        if failure.is_some() {
            return Ok(Plan { points: generator.points, segments, failure });
        }
    }
    Ok(Plan { points: generator.points, segments, failure: None })
}

/// A segment's geometry and parameters, borrowed for one solve.
#[derive(Clone, Copy)]
struct SegmentPath<'a> {
    position: &'a PositionPath,
    orientation: &'a OrientationPath,
    segment: &'a Segment,
}

impl SegmentPath<'_> {
    fn pose_at(&self, t: f64) -> Pose {
        Pose::from_parts(self.orientation.at(t), self.position.position_at(t))
    }
}

#[derive(Clone, Copy)]
struct Interval {
    t_lo: f64,
    t_hi: f64,
}

#[derive(Default)]
struct SegmentStats {
    iterations: usize,
    targets: usize,
    max_deviation_mm: f64,
    limited: [bool; DOF],
    unreached: usize,
    worst_unreached_mm: f64,
    /// Whether the last pose solved (the segment's target, at t = 1) was reached.
    final_reached: bool,
}

struct Generator<'a> {
    robot: &'a Robot,
    options: &'a PlanOptions,
    points: Vec<JointVector>,
    q: JointVector,
}

impl Generator<'_> {
    /// Moves the arm from the current joints to the path's pose at `interval.t_hi`, storing the
    /// iterations, or splits the interval when that strays from the path or fails.
    fn solve(
        &mut self,
        path: &SegmentPath,
        interval: Interval,
        depth: u32,
        stats: &mut SegmentStats,
    ) -> Result<(), Box<Failure>> {
        let params = &path.segment.parameters;
        let target = path.pose_at(interval.t_hi);
        let ik = IkOptions {
            position_tolerance_mm: params.position_tolerance_mm,
            orientation_tolerance_deg: params.orientation_tolerance_deg,
            max_iterations: params.max_iterations,
            inverse: self.options.inverse,
            // Every iteration is a trajectory point: hold joints at their limits (§5.1), never
            // jump them by a whole turn.
            limits: LimitPolicy::Hold,
            max_step_deg: params.max_step_deg.is_finite().then_some(params.max_step_deg),
            record_iterations: true,
        };
        let failure = |position_error_mm, orientation_error_deg| {
            Box::new(Failure {
                segment: 0,
                path_fraction: interval.t_hi,
                target,
                position_error_mm,
                orientation_error_deg,
                remaining_mm: f64::NAN,
            })
        };
        let solution = self.robot.ik_numeric(&target, &self.q, &ik).map_err(|_| failure(f64::NAN, f64::NAN))?;
        let limit_mm =
            if path.position.is_curved() { self.options.curve_deviation_mm } else { self.options.line_deviation_mm }
                .max(params.position_tolerance_mm);
        let deviation = solution
            .iterations_q
            .iter()
            .map(|q| path.position.distance_mm(&self.robot.tcp_pose(q).position_mm, interval.t_lo, interval.t_hi))
            .fold(0.0, f64::max);
        let keep_going = params.unreachable == Unreachable::Continue;
        let retry = if solution.converged { deviation > limit_mm } else { !keep_going };
        if retry && depth < self.options.max_subdivision_depth {
            let mid = 0.5 * (interval.t_lo + interval.t_hi);
            self.solve(path, Interval { t_lo: interval.t_lo, t_hi: mid }, depth + 1, stats)?;
            return self.solve(path, Interval { t_lo: mid, t_hi: interval.t_hi }, depth + 1, stats);
        }
        if !solution.converged {
            if !keep_going {
                return Err(failure(solution.position_error_mm, solution.orientation_error_deg));
            }
            stats.unreached += 1;
            stats.worst_unreached_mm = stats.worst_unreached_mm.max(solution.position_error_mm);
        }
        stats.final_reached = solution.converged;
        stats.iterations += solution.iterations;
        stats.targets += 1;
        stats.max_deviation_mm = stats.max_deviation_mm.max(deviation);
        for (l, s) in stats.limited.iter_mut().zip(solution.limited) {
            *l |= s;
        }
        if self.options.converged_only {
            if solution.iterations > 0 {
                self.points.push(solution.q);
            }
        } else {
            self.points.extend_from_slice(&solution.iterations_q);
        }
        self.q = solution.q;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    /// A server and a control loop share these across threads.
    #[test]
    fn planning_types_are_send_and_sync() {
        fn shareable<T: Send + Sync>() {}
        shareable::<super::Plan>();
        shareable::<super::PlanOptions>();
        shareable::<crate::Task>();
        shareable::<crate::PlanReport>();
        shareable::<crate::PlanError>();
        shareable::<crate::TrajectoryCheck>();
    }
}
