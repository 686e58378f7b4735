//! Automatic mode (§3.2.1.2, mode 1): a stored trajectory, or a task of several, each timed
//! within the joints' speeds and accelerations ([`TimeLaw`]) and optionally followed by a
//! gripper instruction. The run is prepared off the loop (timing allocates), from where the arm
//! is, with an approach move to each trajectory's first point.

use trajeto_kin::{DOF, Robot};
use trajeto_plan::timing::{JointLimits, TimeLaw};
use trajeto_plan::trajectory::Trajectory;

use super::{Active, Context, Gripper, Keyboard, Step};
use crate::ControlError;
use crate::safety::{Drive, Measured};
use crate::state::{Event, GripperAction, ModeStatus, RunEnd, RunPhase, RunSummary, StopReason};

/// One trajectory of a run and the gripper instruction after it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunItem {
    pub name: String,
    pub points_deg: Vec<[f64; DOF]>,
    pub gripper_after: Option<GripperAction>,
}

impl RunItem {
    pub fn new(name: impl Into<String>, trajectory: &Trajectory, gripper_after: Option<GripperAction>) -> Self {
        Self { name: name.into(), points_deg: trajectory.points_deg().to_vec(), gripper_after }
    }
}

/// How a run is sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Speed and acceleration as a share of each joint's top ones, % (the thesis's V_it
    /// setting, 10 % … 100 %). Default 50.
    pub speed_percent: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self { speed_percent: 50.0 }
    }
}

/// A trajectory timed.
#[derive(Debug)]
struct Item {
    points_deg: Vec<[f64; DOF]>,
    law: TimeLaw,
    gripper: Option<GripperAction>,
}

/// A run's trajectories, timed.
#[derive(Debug)]
struct PreparedRun {
    items: Vec<Item>,
    /// Points of the trajectories given (without the approach points).
    points: usize,
    start_deg: [f64; DOF],
    total_s: f64,
}

/// Times `items` for `robot` from `start_deg` (where the arm is now). Every point must lie
/// within the joint limits.
pub(crate) fn prepare(
    robot: &Robot,
    items: Vec<RunItem>,
    options: RunOptions,
    start_deg: [f64; DOF],
) -> Result<Box<Automatic>, ControlError> {
    if !(options.speed_percent > 0.0 && options.speed_percent <= 100.0) {
        return Err(ControlError::BadValue {
            what: "the speed",
            value: options.speed_percent,
            range: "above 0 and at most 100 %",
        });
    }
    if items.is_empty() || items.iter().any(|i| i.points_deg.is_empty()) {
        return Err(ControlError::BadValue {
            what: "a run's trajectories",
            value: 0.0,
            range: "at least one, with points",
        });
    }
    let f = options.speed_percent / 100.0;
    let limits = JointLimits::of(robot)
        .map(|l| JointLimits { max_speed_deg_s: l.max_speed_deg_s * f, max_accel_deg_s2: l.max_accel_deg_s2 * f });
    let mut previous = start_deg;
    let mut prepared = Vec::with_capacity(items.len());
    let mut points = 0;
    for item in items {
        for q in &item.points_deg {
            robot.check_limits(&q.map(f64::to_radians))?;
        }
        points += item.points_deg.len();
        let mut timed = Vec::with_capacity(item.points_deg.len() + 1);
        if item.points_deg.first() != Some(&previous) {
            timed.push(previous);
        }
        timed.extend_from_slice(&item.points_deg);
        let law = TimeLaw::new(&timed, &limits)
            .map_err(|e| ControlError::BadFile { path: item.name.clone().into(), problem: e.to_string() })?;
        previous = *timed.last().unwrap_or(&previous);
        prepared.push(Item { points_deg: timed, law, gripper: item.gripper_after });
    }
    let total_s = prepared.iter().map(|i| i.law.duration_s()).sum();
    Ok(Box::new(Automatic::new(PreparedRun { items: prepared, points, start_deg, total_s })))
}

/// A run under way.
#[derive(Debug)]
pub(crate) struct Automatic {
    run: PreparedRun,
    item: usize,
    /// Into the current item's motion, s.
    t_s: f64,
    /// Motion time of the items done, s.
    done_s: f64,
    elapsed_s: f64,
    phase: RunPhase,
    gripper: Gripper,
    max_error_deg: [f64; DOF],
    first_cycle: bool,
}

impl Automatic {
    /// A run ready to start (made off the loop, so the loop does not allocate it).
    fn new(run: PreparedRun) -> Self {
        Self {
            run,
            item: 0,
            t_s: 0.0,
            done_s: 0.0,
            elapsed_s: 0.0,
            phase: RunPhase::Settling,
            gripper: Gripper::holding(50.0),
            max_error_deg: [0.0; DOF],
            first_cycle: true,
        }
    }

    /// Starts the run if the arm is still where it was prepared from, the gripper held at
    /// `gripper_percent`.
    pub fn begin(&mut self, measured: &Measured, tolerance_deg: f64, gripper_percent: f64) -> bool {
        self.gripper = Gripper::holding(gripper_percent);
        (0..DOF).all(|i| (self.run.start_deg[i] - measured.slave_deg[i]).abs() <= tolerance_deg)
    }

    pub fn summary(&self, end: RunEnd) -> RunSummary {
        RunSummary {
            end,
            points: self.run.points,
            items: self.run.items.len(),
            max_tracking_error_deg: self.max_error_deg,
            duration_s: self.elapsed_s,
            // The loop's own figures: the controller fills them in (see `Controller::emit`).
            late_cycles: 0,
            missed_cycles: 0,
            max_period_ms: 0.0,
            slowed_s: 0.0,
        }
    }

    pub fn status(&self) -> ModeStatus {
        let progress =
            if self.run.total_s > 0.0 { ((self.done_s + self.t_s) / self.run.total_s).min(1.0) } else { 1.0 };
        ModeStatus::Automatic {
            item: (self.item + 1).min(self.run.items.len()),
            items: self.run.items.len(),
            phase: self.phase,
            progress,
            max_tracking_error_deg: self.max_error_deg,
        }
    }

    pub fn update(&mut self, ctx: &Context) -> Result<Step, StopReason> {
        if !self.first_cycle {
            for (worst, (r, m)) in self.max_error_deg.iter_mut().zip(ctx.from_deg.iter().zip(&ctx.measured.slave_deg)) {
                *worst = worst.max((r - m).abs());
            }
        }
        self.first_cycle = false;
        self.elapsed_s += ctx.dt_s;
        let item = &self.run.items[self.item];
        let last = *item.points_deg.last().unwrap_or(&self.run.start_deg);
        let reference_deg = match self.phase {
            // The run's clock starts once the servos settled under pressure.
            RunPhase::Settling if !ctx.settled => self.run.start_deg,
            RunPhase::Settling => {
                self.phase = RunPhase::Moving;
                self.run.start_deg
            }
            RunPhase::Moving => {
                self.t_s = (self.t_s + ctx.dt_s).min(item.law.duration_s());
                let q = item.law.state_at(&item.points_deg, self.t_s).map_or(last, |s| s.q_deg);
                if self.t_s >= item.law.duration_s() {
                    match item.gripper {
                        Some(action) => {
                            self.gripper.start(action, ctx.time_s);
                            self.phase = RunPhase::Gripper;
                        }
                        None => return Ok(self.next_item(q)),
                    }
                }
                q
            }
            RunPhase::Gripper => {
                if self.gripper.update(ctx)? {
                    return Ok(self.next_item(last));
                }
                last
            }
        };
        Ok(Step::drive(self.drive(reference_deg)))
    }

    fn drive(&self, reference_deg: [f64; DOF]) -> Drive {
        Drive::Computer {
            reference_deg,
            gripper_percent: self.gripper.percent,
            rotation_rate_deg_s: self.gripper.rate_deg_s,
        }
    }

    /// Moves on to the next trajectory, or ends the run holding the last point.
    fn next_item(&mut self, reference_deg: [f64; DOF]) -> Step {
        self.done_s += self.run.items[self.item].law.duration_s();
        self.t_s = 0.0;
        self.phase = RunPhase::Moving;
        self.item += 1;
        if self.item < self.run.items.len() {
            return Step::drive(self.drive(reference_deg));
        }
        Step {
            drive: self.drive(reference_deg),
            event: Some(Event::RunFinished { summary: self.summary(RunEnd::Completed) }),
            then: Some(Active::Keyboard(Keyboard::at(reference_deg, self.gripper.percent))),
        }
    }
}
