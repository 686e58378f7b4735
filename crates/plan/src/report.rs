//! The planning report: per segment, desired against reached pose (Annex X), point count,
//! iterations, the largest deviation from the commanded path, joints held at a limit, time,
//! and the colliding point intervals. Written as JSON (`--report`) and as a terminal table.

use serde::{Deserialize, Serialize};
use trajeto_kin::PoseData;
use trajeto_scene::CollisionTest;

use crate::{Cause, Plan, SegmentOutcome, Stop};

/// Consecutive points (1-based, inclusive) where one collision test fails.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionInterval {
    pub test: CollisionTest,
    pub first: usize,
    pub last: usize,
    /// The parts in contact at the interval's first point.
    pub parts: Vec<String>,
    /// Smallest exact distance between the parts in contact over the interval, mm (0 when
    /// they overlap); `None` for `limits`.
    pub min_distance_mm: Option<f64>,
    /// True when the exact geometry confirms the contact within the safety margin somewhere
    /// in the interval. False only with the thesis's engine, whose envelopes are
    /// conservative: the interval is then their margin, not a real contact.
    pub confirmed: bool,
}

/// One segment of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentReport {
    pub index: usize,
    pub points: usize,
    /// 1-based numbers of the first and last stored points of the segment.
    pub first_point: usize,
    pub last_point: usize,
    pub iterations: usize,
    /// Intermediate poses solved: the divisions plus the subdivisions.
    pub targets: usize,
    pub converged: bool,
    pub target: PoseData,
    pub reached: PoseData,
    pub final_q_deg: [f64; 6],
    pub max_path_deviation_mm: f64,
    pub limited_joints: Vec<usize>,
    pub unreached_targets: usize,
    pub time_ms: f64,
    pub collisions: Vec<CollisionInterval>,
}

/// Where planning stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailureReport {
    pub segment: usize,
    /// Fraction of the segment's path at the unreachable pose.
    pub path_fraction: f64,
    pub target: PoseData,
    pub position_error_mm: f64,
    pub orientation_error_deg: f64,
    /// How far the arm stopped from the segment's target, mm.
    pub remaining_mm: f64,
    pub cause: Cause,
}

/// The whole report (`--report FILE`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    pub points: usize,
    pub complete: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<FailureReport>,
    /// Set when planning was cancelled or reached a limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stop>,
    pub segments: Vec<SegmentReport>,
}

impl SegmentReport {
    fn from_outcome(s: &SegmentOutcome) -> Self {
        Self {
            index: s.index,
            points: s.points(),
            first_point: s.first_point,
            last_point: s.last_point,
            iterations: s.iterations,
            targets: s.targets,
            converged: s.converged,
            target: PoseData::from_array(s.target_xyz_rpy),
            reached: PoseData::from(&s.reached),
            final_q_deg: s.final_q.map(f64::to_degrees),
            max_path_deviation_mm: s.max_path_deviation_mm,
            limited_joints: s.limited_joints.clone(),
            unreached_targets: s.unreached_targets,
            time_ms: s.elapsed.as_secs_f64() * 1e3,
            collisions: Vec::new(),
        }
    }
}

impl PlanReport {
    pub fn new(plan: &Plan) -> Self {
        Self {
            points: plan.points.len(),
            complete: plan.complete(),
            failure: plan.failure.as_ref().map(|f| FailureReport {
                segment: f.segment,
                path_fraction: f.path_fraction,
                target: PoseData::from(&f.target),
                position_error_mm: f.position_error_mm,
                orientation_error_deg: f.orientation_error_deg,
                remaining_mm: f.remaining_mm,
                cause: f.cause.clone(),
            }),
            stopped: plan.stopped,
            segments: plan.segments.iter().map(SegmentReport::from_outcome).collect(),
        }
    }

    /// Files each interval (1-based point numbers over the whole trajectory) under the
    /// segments it overlaps, cut to each segment's points.
    pub fn add_collisions(&mut self, intervals: &[CollisionInterval]) {
        for seg in &mut self.segments {
            for i in intervals {
                let (first, last) = (i.first.max(seg.first_point), i.last.min(seg.last_point));
                if first <= last {
                    seg.collisions.push(CollisionInterval { first, last, ..i.clone() });
                }
            }
        }
    }
}
