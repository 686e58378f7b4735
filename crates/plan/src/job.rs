//! Long work (planning, checking, interpolating, and the controller's moves) as a job: it
//! reports its progress to a callback that may stop it, it can be cancelled from another
//! thread, and it is bounded by limits its caller sets.
//!
//! A job that stops early returns what it has done so far and says why ([`Stop`]); it is not
//! an error. Whether a stop is one for its caller (the command line turns a limit into an
//! error) is the caller's choice.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::PlanError;

/// What a job reports as it goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Progress {
    /// `done` of `total` units: intermediate poses for a plan, points for a check or an
    /// interpolation.
    Step { done: usize, total: usize },
    /// Segment `index` (1-based) of a plan is done; the trajectory has `points` points.
    Segment { index: usize, points: usize },
}

/// Cancels a job from anywhere: clones share one flag.
#[derive(Debug, Clone, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// How far a job may go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most points a job may produce. Default 10 000 000 (a trajectory of 480 MB of joints).
    pub max_points: usize,
    /// Most memory the job's result may take, bytes (the points' size). Default 1 GiB.
    pub max_bytes: usize,
    /// Longest time a job may run. Default none.
    pub max_duration: Option<Duration>,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_points: 10_000_000, max_bytes: 1 << 30, max_duration: None }
    }
}

impl Limits {
    /// Checks that every limit leaves room for some work.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.max_points == 0 {
            return Err(PlanError::BadOption { option: "max points", range: "at least 1" });
        }
        if self.max_bytes == 0 {
            return Err(PlanError::BadOption { option: "max bytes", range: "at least 1" });
        }
        if self.max_duration.is_some_and(|d| d.is_zero()) {
            return Err(PlanError::BadOption { option: "max duration", range: "longer than zero" });
        }
        Ok(())
    }
}

/// Why a job stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, thiserror::Error)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Stop {
    #[error("cancelled")]
    Cancelled,
    /// The progress callback asked to stop.
    #[error("stopped by its caller")]
    Interrupted,
    #[error("it reached the limit of {limit} points")]
    PointLimit { limit: usize },
    #[error("it reached the limit of {limit_bytes} bytes")]
    MemoryLimit { limit_bytes: usize },
    #[error("it ran longer than {limit_s} s")]
    TimeLimit { limit_s: u64 },
}

/// The progress callback: `Send`, so a job can run on another thread than its caller.
pub type ProgressFn<'a> = dyn FnMut(Progress) -> ControlFlow<()> + Send + 'a;

/// A running job's controls: its progress callback, cancel token and limits.
pub struct Job<'a> {
    progress: Box<ProgressFn<'a>>,
    cancel: CancelToken,
    limits: Limits,
    started: Instant,
}

impl std::fmt::Debug for Job<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job").field("cancel", &self.cancel).field("limits", &self.limits).finish_non_exhaustive()
    }
}

impl<'a> Job<'a> {
    /// A job with the default limits that reports to no one.
    pub fn unattended() -> Self {
        Self::new(Limits::default(), CancelToken::new(), |_| ControlFlow::Continue(()))
    }

    pub fn new(
        limits: Limits,
        cancel: CancelToken,
        progress: impl FnMut(Progress) -> ControlFlow<()> + Send + 'a,
    ) -> Self {
        Self { progress: Box::new(progress), cancel, limits, started: Instant::now() }
    }

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Reports `progress` and checks whether the job may go on with `points` points of
    /// `bytes_per_point` bytes each.
    pub fn report(&mut self, progress: Progress, points: usize, bytes_per_point: usize) -> Result<(), Stop> {
        self.check(points, bytes_per_point)?;
        match (self.progress)(progress) {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(()) => Err(Stop::Interrupted),
        }
    }

    /// Checks the cancel token and the limits, without reporting.
    pub fn check(&self, points: usize, bytes_per_point: usize) -> Result<(), Stop> {
        if self.cancel.is_cancelled() {
            return Err(Stop::Cancelled);
        }
        if points > self.limits.max_points {
            return Err(Stop::PointLimit { limit: self.limits.max_points });
        }
        if points.saturating_mul(bytes_per_point) > self.limits.max_bytes {
            return Err(Stop::MemoryLimit { limit_bytes: self.limits.max_bytes });
        }
        if let Some(limit) = self.limits.max_duration
            && self.started.elapsed() > limit
        {
            return Err(Stop::TimeLimit { limit_s: limit.as_secs() });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_stops_on_cancel_limits_and_its_callback() {
        let token = CancelToken::new();
        let mut job = Job::new(Limits { max_points: 10, ..Limits::default() }, token.clone(), |p| match p {
            Progress::Step { done, .. } if done >= 5 => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        });
        assert_eq!(job.report(Progress::Step { done: 1, total: 9 }, 1, 48), Ok(()));
        assert_eq!(job.report(Progress::Step { done: 5, total: 9 }, 5, 48), Err(Stop::Interrupted));
        assert_eq!(job.check(11, 48), Err(Stop::PointLimit { limit: 10 }));
        let job =
            Job::new(Limits { max_bytes: 100, ..Limits::default() }, CancelToken::new(), |_| ControlFlow::Continue(()));
        assert_eq!(job.check(3, 48), Err(Stop::MemoryLimit { limit_bytes: 100 }));
        token.cancel();
        let job = Job::new(Limits::default(), token, |_| ControlFlow::Continue(()));
        assert_eq!(job.check(0, 0), Err(Stop::Cancelled));
    }

    #[test]
    fn limits_are_validated() {
        assert!(Limits::default().validate().is_ok());
        assert!(Limits { max_points: 0, ..Limits::default() }.validate().is_err());
        assert!(Limits { max_duration: Some(Duration::ZERO), ..Limits::default() }.validate().is_err());
    }
}
