//! The keyboard mode (jog steps towards a target) and the space-mouse mode (a Cartesian
//! velocity), both through the numeric inverse kinematics from where the reference is.

use nalgebra::Vector3;
use trajeto_kin::jog::{displaced, moved};
use trajeto_kin::{DOF, IkOptions, LimitPolicy, Pose, Robot};

use super::{Context, Gripper, Step};
use crate::safety::{Drive, Measured};
use crate::state::{Event, GripperAction, Jog, Refusal, StopReason, Velocity};

/// The in-cycle inverse kinematics' budget: iterations per solve, and no restarts (the
/// off-line solver's 7 restarts would be up to 400 iterations, a large share of a 1 kHz
/// cycle). A space-mouse step (a millimetre or two) converges in two or three; a keyboard
/// step (up to 100 mm, 5° per iteration) in about twenty.
const IK_ITERATIONS: usize = 50;

/// The inverse kinematics of a jog: tight tolerances, joints held at their limits, within
/// [`IK_ITERATIONS`].
fn ik_options() -> IkOptions {
    IkOptions {
        position_tolerance_mm: 0.01,
        orientation_tolerance_deg: 0.01,
        max_iterations: IK_ITERATIONS,
        limits: LimitPolicy::Hold,
        max_step_deg: Some(5.0),
        restarts: 0,
        ..IkOptions::default()
    }
}

/// The joints (deg) that put the TCP at `target`, solved from `seed_deg` within the budget;
/// `None` if the pose is out of reach or the budget ran out (the caller then does not move:
/// a jog is refused, a space-mouse step is held with an `unreachable` event).
fn solve(robot: &Robot, target: &Pose, seed_deg: &[f64; DOF]) -> Option<[f64; DOF]> {
    let seed = seed_deg.map(f64::to_radians);
    let solution = robot.ik_numeric(target, &seed, &ik_options()).ok()?;
    solution.converged.then(|| solution.q.map(f64::to_degrees))
}

/// `from` moved towards `to` by at most `fraction` of each joint's top speed for `dt_s`, the
/// step scaled as a whole so the joints arrive together.
fn toward(robot: &Robot, from: &[f64; DOF], to: &[f64; DOF], fraction: f64, dt_s: f64) -> [f64; DOF] {
    let mut scale: f64 = 1.0;
    for (i, joint) in robot.joints().iter().enumerate() {
        let allowed = joint.max_speed_rad_s.to_degrees() * fraction * dt_s;
        let step = (to[i] - from[i]).abs();
        if step > allowed {
            scale = scale.min(allowed / step);
        }
    }
    std::array::from_fn(|i| from[i] + scale * (to[i] - from[i]))
}

/// `from_deg` moved by one jog step, or why not (a joint beyond its limit, a Cartesian step out
/// of reach): refused, never clamped. The keyboard mode's target and the animation's model
/// both move so.
pub(crate) fn jogged(robot: &Robot, from_deg: &[f64; DOF], jog: Jog) -> Result<[f64; DOF], Refusal> {
    match jog {
        Jog::Joint { joint, step_deg } => {
            let (Some(q), Some(j)) = (from_deg.get(joint), robot.joints().get(joint)) else {
                return Err(Refusal::NoJoint { joint });
            };
            let (min_deg, max_deg) = (j.min_rad.to_degrees(), j.max_rad.to_degrees());
            let value_deg = q + step_deg;
            if !(min_deg..=max_deg).contains(&value_deg) {
                return Err(Refusal::BeyondLimit { joint: joint + 1, value_deg, min_deg, max_deg });
            }
            let mut to_deg = *from_deg;
            to_deg[joint] = value_deg;
            Ok(to_deg)
        }
        Jog::Cartesian { axis, step, frame } => {
            let pose = robot.tcp_pose(&from_deg.map(f64::to_radians));
            solve(robot, &moved(&pose, axis.min(5), step, frame), from_deg).ok_or(Refusal::Unreachable)
        }
    }
}

/// Keyboard mode: a target the reference moves to at the jog speed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Keyboard {
    target_deg: [f64; DOF],
    gripper: Gripper,
}

impl Keyboard {
    /// Holding the arm where it is, the gripper at `gripper_percent`.
    pub fn new(measured: &Measured, gripper_percent: f64) -> Self {
        Self::at(measured.slave_deg, gripper_percent)
    }

    /// Holding the arm at `target_deg` (where an automatic run ended).
    pub fn at(target_deg: [f64; DOF], gripper_percent: f64) -> Self {
        Self { target_deg, gripper: Gripper::holding(gripper_percent) }
    }

    /// Moves the target by one jog step, or refuses it and the target stays.
    pub fn jog(&mut self, robot: &Robot, jog: Jog) -> Result<(), Refusal> {
        self.target_deg = jogged(robot, &self.target_deg, jog)?;
        Ok(())
    }

    pub fn gripper(&mut self, action: GripperAction, time_s: f64) {
        self.gripper.start(action, time_s);
    }

    pub fn update(&mut self, ctx: &Context) -> Result<Step, StopReason> {
        self.gripper.update(ctx)?;
        let reference_deg = match ctx.settled {
            true => toward(ctx.robot, &ctx.from_deg, &self.target_deg, ctx.config.jog_speed_fraction, ctx.dt_s),
            false => ctx.from_deg,
        };
        Ok(Step::drive(Drive::Computer {
            reference_deg,
            gripper_percent: self.gripper.percent,
            rotation_rate_deg_s: self.gripper.rate_deg_s,
        }))
    }
}

/// Space-mouse mode: the TCP moves at the last velocity commanded, until it is older than the
/// dead man's timeout.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SpaceMouse {
    velocity: Velocity,
    updated_s: f64,
    gripper: Gripper,
    /// Set when the last step was out of reach, until one is reached again.
    blocked: bool,
}

impl SpaceMouse {
    pub fn new(gripper_percent: f64) -> Self {
        Self {
            velocity: Velocity::default(),
            updated_s: f64::NEG_INFINITY,
            gripper: Gripper::holding(gripper_percent),
            blocked: false,
        }
    }

    pub fn set_velocity(&mut self, velocity: Velocity, time_s: f64) {
        self.velocity = velocity;
        self.updated_s = time_s;
    }

    pub fn update(&mut self, ctx: &Context) -> Result<Step, StopReason> {
        self.gripper.update(ctx)?;
        let fresh = ctx.time_s - self.updated_s <= ctx.config.velocity_timeout_s;
        let v = &self.velocity;
        let linear = Vector3::from(v.linear_mm_s).cap_magnitude(ctx.config.max_linear_mm_s);
        let angular = Vector3::from(v.angular_deg_s).cap_magnitude(ctx.config.max_angular_deg_s);
        let mut reference_deg = ctx.from_deg;
        let mut event = None;
        if ctx.settled && fresh && (linear.norm() > 0.0 || angular.norm() > 0.0) {
            let pose = ctx.robot.tcp_pose(&ctx.from_deg.map(f64::to_radians));
            let angular_rad = angular.map(f64::to_radians) * ctx.dt_s;
            let target = displaced(&pose, &(linear * ctx.dt_s), &angular_rad, v.frame);
            match solve(ctx.robot, &target, &ctx.from_deg) {
                Some(q) => {
                    reference_deg = q;
                    self.blocked = false;
                }
                None if !self.blocked => {
                    self.blocked = true;
                    event = Some(Event::Unreachable);
                }
                None => {}
            }
        }
        let drive = Drive::Computer {
            reference_deg,
            gripper_percent: self.gripper.percent,
            rotation_rate_deg_s: self.gripper.rate_deg_s,
        };
        Ok(Step { drive, event, then: None })
    }
}
