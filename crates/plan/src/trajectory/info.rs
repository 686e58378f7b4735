//! A trajectory summarised ("Informação", Annex VIII.1.1).

use serde::Serialize;
use trajeto_kin::DOF;

use super::{Header, Trajectory};
use crate::PlanError;
use crate::timing::{JointLimits, TimeLaw};

/// The smallest and largest angle a joint takes, deg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointRange {
    pub min_deg: f64,
    pub max_deg: f64,
}

/// What `trajeto info` shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryInfo {
    /// The name and links of the header.
    pub header: Header,
    pub points: usize,
    pub colliding_points: usize,
    /// Per joint; empty for a trajectory without points.
    pub ranges: Vec<JointRange>,
    /// Time to run it within the joint limits ([`TimeLaw`]); `None` when no limits were given.
    pub duration_s: Option<f64>,
}

impl TrajectoryInfo {
    /// Summarises `trajectory`, timing it when `limits` are given.
    pub fn of(trajectory: &Trajectory, limits: Option<&[JointLimits; DOF]>) -> Result<Self, PlanError> {
        let duration_s =
            limits.map(|l| TimeLaw::new(trajectory.points_deg(), l)).transpose()?.map(|law| law.duration_s());
        let ranges = if trajectory.is_empty() {
            Vec::new()
        } else {
            (0..DOF)
                .map(|j| {
                    let column = trajectory.points_deg().iter().map(|q| q[j]);
                    JointRange {
                        min_deg: column.clone().fold(f64::INFINITY, f64::min),
                        max_deg: column.fold(f64::NEG_INFINITY, f64::max),
                    }
                })
                .collect()
        };
        Ok(Self {
            header: trajectory.header.clone(),
            points: trajectory.len(),
            colliding_points: trajectory.colliding().iter().filter(|&&c| c).count(),
            ranges,
            duration_s,
        })
    }
}
