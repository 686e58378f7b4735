//! The planning report: per segment, desired against reached pose (Annex X), point count,
//! iterations, the largest deviation from the commanded path, joints held at a limit, time,
//! and the colliding point intervals. Written as JSON (`--report`) and as a terminal table.

use serde::{Deserialize, Serialize};
use trajeto_scene::{Number, PoseData};

use crate::{Plan, SegmentOutcome};

/// Consecutive points (1-based, inclusive) where one collision test fails.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionInterval {
    pub test: String,
    pub first: usize,
    pub last: usize,
    /// The parts in contact at the interval's first point.
    pub parts: Vec<String>,
    /// Smallest distance over the interval (exact engine only; negative when penetrating).
    pub min_distance_mm: Option<f64>,
}

/// One segment of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    #[serde(default)]
    pub collisions: Vec<CollisionInterval>,
}

/// Where planning stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureReport {
    pub segment: usize,
    /// Fraction of the segment's path at the unreachable pose.
    pub path_fraction: f64,
    pub target: PoseData,
    pub position_error_mm: f64,
    pub orientation_error_deg: f64,
    /// How far the arm stopped from the segment's target, mm.
    pub remaining_mm: f64,
}

/// The whole report (`--report FILE`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    pub points: usize,
    pub complete: bool,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub failure: Option<FailureReport>,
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
            target: PoseData {
                xyz_mm: [0, 1, 2].map(|i| Number(s.target_xyz_rpy[i])),
                rpy_deg: [3, 4, 5].map(|i| Number(s.target_xyz_rpy[i])),
            },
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
            }),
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

    /// The Annex X table: desired against reached pose per segment, and the rest.
    pub fn table(&self) -> String {
        let mut out = String::new();
        out.push_str(
            "seg  points  iters   dev mm  reached?  limited   desired (x y z mm, ψ θ φ °)                    reached\n",
        );
        for s in &self.segments {
            let pose = |p: &PoseData| {
                format!(
                    "{:8.2} {:8.2} {:8.2} {:7.2} {:7.2} {:7.2}",
                    p.xyz_mm[0].0, p.xyz_mm[1].0, p.xyz_mm[2].0, p.rpy_deg[0].0, p.rpy_deg[1].0, p.rpy_deg[2].0
                )
            };
            let limited = if s.limited_joints.is_empty() {
                "-".to_string()
            } else {
                s.limited_joints.iter().map(|j| format!("J{j}")).collect::<Vec<_>>().join(",")
            };
            out.push_str(&format!(
                "{:3} {:7} {:6} {:8.3}  {:<8}  {:<8}  {}   {}\n",
                s.index,
                s.points,
                s.iterations,
                s.max_path_deviation_mm,
                if s.converged { "yes" } else { "NO" },
                limited,
                pose(&s.target),
                pose(&s.reached),
            ));
            if s.unreached_targets > 0 {
                out.push_str(&format!(
                    "      {} intermediate poses were out of reach and passed at the best attempt\n",
                    s.unreached_targets
                ));
            }
            for c in &s.collisions {
                out.push_str(&format!(
                    "      collision {} at points {}–{}: {}\n",
                    c.test,
                    c.first,
                    c.last,
                    c.parts.join(" / ")
                ));
            }
        }
        let total_ms: f64 = self.segments.iter().map(|s| s.time_ms).sum();
        out.push_str(&format!("{} points, {:.1} ms", self.points, total_ms));
        match &self.failure {
            None => out.push_str(", complete\n"),
            Some(f) => out.push_str(&format!(
                "\nINCOMPLETE: segment {} stopped at {:.1} % of its path, {:.1} mm short of its target: the pose \
                 ({:.2}, {:.2}, {:.2} mm) is out of reach within the joint limits (best attempt {:.3} mm and {:.3}° \
                 away)\n",
                f.segment,
                f.path_fraction * 100.0,
                f.remaining_mm,
                f.target.xyz_mm[0].0,
                f.target.xyz_mm[1].0,
                f.target.xyz_mm[2].0,
                f.position_error_mm,
                f.orientation_error_deg
            )),
        }
        out
    }
}
