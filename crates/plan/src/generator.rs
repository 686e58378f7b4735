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

use serde::Serialize;
use trajeto_kin::{DOF, IkOptions, Inverse, JointVector, LimitPolicy, Pose, Robot};

use crate::job::{Job, Progress, Stop};
use crate::orientation::OrientationPath;
use crate::path::PositionPath;
use crate::task::{Parameters, Task};
use crate::{PlanError, Unreachable};

/// Bytes a stored point takes: six joints.
const BYTES_PER_POINT: usize = std::mem::size_of::<JointVector>();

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

impl PlanOptions {
    /// Checks every field: positive deviation limits, at most 30 halvings, a non-negative
    /// damping.
    pub fn validate(&self) -> Result<(), PlanError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.line_deviation_mm) {
            return Err(PlanError::BadOption { option: "line deviation", range: "a positive number of mm" });
        }
        if !positive(self.curve_deviation_mm) {
            return Err(PlanError::BadOption { option: "curve deviation", range: "a positive number of mm" });
        }
        if self.max_subdivision_depth > 30 {
            return Err(PlanError::BadOption { option: "subdivision depth", range: "at most 30 halvings" });
        }
        if let Inverse::Damped { lambda } = self.inverse
            && !(lambda.is_finite() && lambda >= 0.0)
        {
            return Err(PlanError::BadOption { option: "damping", range: "a non-negative number of mm" });
        }
        Ok(())
    }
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
    /// Why the pose was not reached, as far as can be told.
    pub cause: Cause,
}

/// Why an intermediate pose was not reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Cause {
    /// The segment's target lies this far beyond the arm's reach (from its shoulder, with
    /// every link stretched out).
    BeyondReach { distance_mm: f64 },
    /// These joints (1-based) were held at their limits: the pose needs them further.
    JointLimits { joints: Vec<usize> },
    /// The pose was missed by little more than the tolerance: the iteration converges slowly
    /// there (near a singularity, typically). More iterations or a looser tolerance pass it.
    NarrowMiss,
    /// The arm is at or near a singularity, where it cannot move the tool in some direction.
    Singularity,
    /// None of the above: the iteration did not converge from where the arm was.
    NotConverged,
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cause::BeyondReach { distance_mm } => {
                write!(f, "the segment's target lies {distance_mm:.0} mm beyond the arm's reach")
            }
            Cause::JointLimits { joints } => {
                let names: Vec<String> = joints.iter().map(|j| format!("J{j}")).collect();
                write!(f, "joint limits are binding ({} held at a limit)", names.join(", "))
            }
            Cause::NarrowMiss => f.write_str(
                "the pose was missed by little more than the tolerance: raise max_iterations or the tolerance",
            ),
            Cause::Singularity => f.write_str("the path passes near a singularity"),
            Cause::NotConverged => f.write_str("the iteration did not converge from where the arm was"),
        }
    }
}

/// A planned task: the joint trajectory and what happened per segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The start joints, then every stored iteration; rad.
    pub points: Vec<JointVector>,
    pub segments: Vec<SegmentOutcome>,
    /// Set when a segment could not be completed; the trajectory then stops there.
    pub failure: Option<Failure>,
    /// Set when the job was cancelled or reached a limit; the trajectory stops there.
    pub stopped: Option<Stop>,
}

impl Plan {
    /// True when every segment was planned.
    pub fn complete(&self) -> bool {
        self.failure.is_none() && self.stopped.is_none()
    }
}

/// Plans `task` for `robot` (with its limits and mounting as they should be: see
/// [`Task::apply_joint_limits`]). `job` gets a [`Progress::Step`] after each intermediate
/// pose, counting the task's nominal poses (the sum of its segments' divisions), and a
/// [`Progress::Segment`] after each segment.
///
/// Errors are for tasks that cannot be started (bad parameters, start joints outside the
/// limits, a degenerate path). An unreachable pose ends planning early with
/// [`Plan::failure`] set; a cancel or a limit with [`Plan::stopped`] set.
pub fn plan(robot: &Robot, task: &Task, options: &PlanOptions, job: &mut Job) -> Result<Plan, PlanError> {
    task.validate("the task")?;
    options.validate()?;
    job.limits().validate()?;
    let start = robot.joints_from_deg(&task.start_deg)?;
    robot.check_limits(&start).map_err(|source| PlanError::Start { source })?;
    let mut from = robot.tcp_pose(&start);
    let mut paths = Vec::with_capacity(task.segments.len());
    for (i, segment) in task.segments.iter().enumerate() {
        let target = segment.target();
        let position = PositionPath::new(&segment.path, from.position_mm, target.position_mm)
            .map_err(|problem| PlanError::Segment { segment: i + 1, problem })?;
        let parameters = segment.parameters(&task.parameters);
        let orientation = OrientationPath::new(from.rotation, target.rotation, parameters.orientation);
        paths.push(SegmentPath { position, orientation, parameters, target });
        from = target;
    }

    let total = task.total_divisions();
    let mut done = 0;
    let mut generator = Generator { robot, options, points: vec![start], q: start };
    let mut segments = Vec::with_capacity(task.segments.len());
    let mut stopped = None;
    for (i, (segment, path)) in task.segments.iter().zip(&paths).enumerate() {
        let started = Instant::now();
        let first_point = generator.points.len() + 1;
        let mut stats = SegmentStats::default();
        let m = path.parameters.divisions;
        let mut failure = None;
        for k in 1..=m {
            let interval = Interval { t_lo: (k - 1) as f64 / m as f64, t_hi: k as f64 / m as f64 };
            if let Err(f) = generator.solve(path, interval, 0, &mut stats) {
                let remaining_mm = (path.target.position_mm - robot.tcp_pose(&generator.q).position_mm).norm();
                failure = Some(Failure { segment: i + 1, remaining_mm, ..*f });
                break;
            }
            done += 1;
            if let Err(stop) = job.report(Progress::Step { done, total }, generator.points.len(), BYTES_PER_POINT) {
                stopped = Some(stop);
                break;
            }
        }
        let reached = robot.tcp_pose(&generator.q);
        segments.push(SegmentOutcome {
            index: i + 1,
            first_point,
            last_point: generator.points.len(),
            iterations: stats.iterations,
            targets: stats.targets,
            converged: failure.is_none() && stopped.is_none() && stats.final_reached,
            target: path.target,
            target_xyz_rpy: segment.to,
            reached,
            final_q: generator.q,
            max_path_deviation_mm: stats.max_deviation_mm,
            limited_joints: (0..DOF).filter(|&j| stats.limited[j]).map(|j| j + 1).collect(),
            unreached_targets: stats.unreached,
            worst_unreached_mm: stats.worst_unreached_mm,
            elapsed: started.elapsed(),
        });
        if failure.is_some() || stopped.is_some() {
            return Ok(Plan { points: generator.points, segments, failure, stopped });
        }
        let progress = Progress::Segment { index: i + 1, points: generator.points.len() };
        if let Err(stop) = job.report(progress, generator.points.len(), BYTES_PER_POINT) {
            return Ok(Plan { points: generator.points, segments, failure: None, stopped: Some(stop) });
        }
    }
    Ok(Plan { points: generator.points, segments, failure: None, stopped: None })
}

/// A segment's geometry and parameters.
struct SegmentPath {
    position: PositionPath,
    orientation: OrientationPath,
    parameters: Parameters,
    target: Pose,
}

impl SegmentPath {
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
        let params = &path.parameters;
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
            // A restart would make the stored path jump; the generator halves the interval.
            restarts: 0,
        };
        let failure = |position_error_mm, orientation_error_deg, cause| {
            Box::new(Failure {
                segment: 0,
                path_fraction: interval.t_hi,
                target,
                position_error_mm,
                orientation_error_deg,
                remaining_mm: f64::NAN,
                cause,
            })
        };
        let solution = self
            .robot
            .ik_numeric(&target, &self.q, &ik)
            .map_err(|_| failure(f64::NAN, f64::NAN, Cause::NotConverged))?;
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
                let cause = diagnose(self.robot, &path.target, &solution, params);
                return Err(failure(solution.position_error_mm, solution.orientation_error_deg, cause));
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

/// Why `solution` did not reach its intermediate pose on the way to `segment_target`: the
/// target beyond the reach, a joint against its limit, a narrow miss, a singularity, in that
/// order of precedence.
fn diagnose(robot: &Robot, segment_target: &Pose, solution: &trajeto_kin::IkSolution, params: &Parameters) -> Cause {
    if let Some(distance_mm) = beyond_reach_mm(robot, segment_target) {
        return Cause::BeyondReach { distance_mm };
    }
    let held: Vec<usize> = (0..DOF).filter(|&j| solution.limited[j]).map(|j| j + 1).collect();
    if !held.is_empty() {
        return Cause::JointLimits { joints: held };
    }
    if solution.position_error_mm <= 10.0 * params.position_tolerance_mm
        && solution.orientation_error_deg <= 10.0 * params.orientation_tolerance_deg
    {
        return Cause::NarrowMiss;
    }
    let singular_values = robot.jacobian(&solution.q).singular_values();
    if singular_values.min() < 1e-3 * singular_values.max() {
        return Cause::Singularity;
    }
    Cause::NotConverged
}

/// How far `target` lies beyond what the arm can reach (outside [`Robot::reach_sphere`]).
/// `None` when it may be within reach.
fn beyond_reach_mm(robot: &Robot, target: &Pose) -> Option<f64> {
    let in_base = robot.mounting().base.inverse().transform_point(&target.position_mm);
    let (centre, radius) = robot.reach_sphere();
    let excess = (in_base - centre).norm() - radius;
    (excess > 0.0).then_some(excess)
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
