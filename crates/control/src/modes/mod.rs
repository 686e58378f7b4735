//! The modes (SPEC §6): each turns the cycle's measurements into a [`Drive`] for the safety
//! layer. Every mode starts from where the arm is (the switch is bumpless): its first
//! reference is the arm's measured position, or the last reference sent if the computer was
//! already driving.

mod automatic;
mod motion;

use serde::{Deserialize, Serialize};
use trajeto_kin::{DOF, Robot};

pub(crate) use automatic::{Automatic, prepare};
pub use automatic::{RunItem, RunOptions};
pub(crate) use motion::{Keyboard, SpaceMouse, jogged};

use crate::io::InputImage;
use crate::safety::{Drive, Measured};
use crate::selftest::SelfTest;
use crate::state::{AdChannel, Event, GripperAction, Mode, ModeStatus, StopReason};

/// How the modes move the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModeConfig {
    /// Fraction of each joint's top speed that keyboard moves use. Default 0.5.
    pub jog_speed_fraction: f64,
    /// In master-slave, the master takes over once every joint is within this of the slave,
    /// deg. Default 3.
    pub align_tolerance_deg: f64,
    /// An automatic run starts only if the arm is still within this of where it was when the
    /// run was prepared, deg. Default 2.
    pub start_tolerance_deg: f64,
    /// A velocity command older than this counts as zero (a dead man's timer), s. Default 0.3.
    pub velocity_timeout_s: f64,
    /// Velocity commands are clamped to these, mm/s and deg/s. Defaults 150 and 30.
    pub max_linear_mm_s: f64,
    pub max_angular_deg_s: f64,
    /// A gripper instruction that has not reached its position by then stops the arm, s.
    /// Default 5.
    pub gripper_timeout_s: f64,
    /// How far a rotate instruction turns the gripper, deg, and how fast, deg/s. Defaults 90
    /// and 45.
    pub rotate_step_deg: f64,
    pub rotate_speed_deg_s: f64,
}

impl Default for ModeConfig {
    fn default() -> Self {
        Self {
            jog_speed_fraction: 0.5,
            align_tolerance_deg: 3.0,
            start_tolerance_deg: 2.0,
            velocity_timeout_s: 0.3,
            max_linear_mm_s: 150.0,
            max_angular_deg_s: 30.0,
            gripper_timeout_s: 5.0,
            rotate_step_deg: 90.0,
            rotate_speed_deg_s: 45.0,
        }
    }
}

/// What a mode sees of the cycle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Context<'a> {
    pub robot: &'a Robot,
    pub config: &'a ModeConfig,
    pub measured: &'a Measured,
    pub inputs: &'a InputImage,
    /// Where the computer's reference is now: the last one sent, or the arm's position.
    pub from_deg: [f64; DOF],
    /// The servos settled under pressure (the safety layer's follow check is armed): until
    /// then the modes hold the arm still.
    pub settled: bool,
    pub dt_s: f64,
    pub time_s: f64,
}

/// What a mode did this cycle.
#[derive(Debug)]
pub(crate) struct Step {
    pub drive: Drive,
    pub event: Option<Event>,
    /// The mode is over: switch to this one.
    pub then: Option<Active>,
}

impl Step {
    fn drive(drive: Drive) -> Self {
        Self { drive, event: None, then: None }
    }
}

/// A gripper instruction under way (shared by the automatic and keyboard modes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GripperMove {
    action: GripperAction,
    started_s: f64,
}

/// The gripper's targets, held between instructions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gripper {
    pub percent: f64,
    pub rate_deg_s: f64,
    pub pending: Option<GripperMove>,
}

impl Gripper {
    /// Holding the reference `percent` (the safety layer's, never a fresh reading).
    pub fn holding(percent: f64) -> Self {
        Self { percent: percent.clamp(0.0, 100.0), rate_deg_s: 0.0, pending: None }
    }

    pub fn start(&mut self, action: GripperAction, time_s: f64) {
        self.pending = Some(GripperMove { action, started_s: time_s });
    }

    /// Advances the instruction under way: `Ok(true)` when it finished this cycle.
    pub fn update(&mut self, ctx: &Context) -> Result<bool, StopReason> {
        let Some(pending) = self.pending else {
            return Ok(false);
        };
        let elapsed = ctx.time_s - pending.started_s;
        let done = match pending.action {
            GripperAction::Open | GripperAction::Close => {
                self.percent = if pending.action == GripperAction::Open { 100.0 } else { 0.0 };
                (ctx.measured.gripper_percent - self.percent).abs() < 2.0
            }
            GripperAction::Rotate => {
                let turn_s = ctx.config.rotate_step_deg / ctx.config.rotate_speed_deg_s;
                self.rate_deg_s = if elapsed < turn_s { ctx.config.rotate_speed_deg_s } else { 0.0 };
                elapsed >= turn_s
            }
        };
        if done {
            self.pending = None;
            self.rate_deg_s = 0.0;
            return Ok(true);
        }
        if elapsed > ctx.config.gripper_timeout_s {
            let channel = AdChannel(crate::io::map::ai::SLAVE_GRIPPER);
            return Err(StopReason::GripperTimeout { channel, percent: ctx.measured.gripper_percent });
        }
        Ok(false)
    }
}

/// The active mode and its state.
#[derive(Debug)]
pub(crate) enum Active {
    Idle,
    MasterSlave {
        aligned: bool,
        hold_deg: [f64; DOF],
        gripper_percent: f64,
    },
    Automatic(Box<Automatic>),
    Keyboard(Keyboard),
    SpaceMouse(SpaceMouse),
    /// The arm is held where it was; the controls go to the model (see the supervisor).
    Animation {
        hold_deg: [f64; DOF],
        gripper: Gripper,
    },
    SelfTest(Box<SelfTest>),
}

impl Active {
    pub fn mode(&self) -> Mode {
        match self {
            Active::Idle => Mode::Idle,
            Active::MasterSlave { .. } => Mode::MasterSlave,
            Active::Automatic(_) => Mode::Automatic,
            Active::Keyboard(_) => Mode::Keyboard,
            Active::SpaceMouse(_) => Mode::SpaceMouse,
            Active::Animation { .. } => Mode::Animation,
            Active::SelfTest(_) => Mode::SelfTest,
        }
    }

    pub fn status(&self) -> ModeStatus {
        match self {
            Active::Idle => ModeStatus::Idle,
            Active::MasterSlave { aligned, .. } => ModeStatus::MasterSlave { aligned: *aligned },
            Active::Automatic(a) => a.status(),
            Active::Keyboard(_) => ModeStatus::Keyboard,
            Active::SpaceMouse(_) => ModeStatus::SpaceMouse,
            Active::Animation { .. } => ModeStatus::Animation,
            Active::SelfTest(t) => {
                let (step, steps) = t.progress();
                ModeStatus::SelfTest { step, steps }
            }
        }
    }

    /// One cycle of the mode.
    pub fn update(&mut self, ctx: &Context) -> Result<Step, StopReason> {
        let m = ctx.measured;
        match self {
            Active::Idle => Ok(Step::drive(Drive::Off)),
            Active::MasterSlave { aligned, hold_deg, gripper_percent } => {
                // The master takes over only where it meets the slave: no jump. (The follow check
                // arms once the master rests: the computer cannot hold the arm still for it.)
                *aligned = *aligned
                    || (0..DOF).all(|i| (m.master_deg[i] - m.slave_deg[i]).abs() <= ctx.config.align_tolerance_deg);
                Ok(Step::drive(if *aligned {
                    Drive::Master
                } else {
                    Drive::Computer {
                        reference_deg: *hold_deg,
                        gripper_percent: *gripper_percent,
                        rotation_rate_deg_s: 0.0,
                    }
                }))
            }
            Active::Automatic(run) => run.update(ctx),
            Active::Keyboard(k) => k.update(ctx),
            Active::SpaceMouse(s) => s.update(ctx),
            Active::Animation { hold_deg, gripper } => Ok(Step::drive(Drive::Computer {
                reference_deg: *hold_deg,
                gripper_percent: gripper.percent,
                rotation_rate_deg_s: 0.0,
            })),
            Active::SelfTest(test) => {
                let (outputs, report) = test.update(ctx.inputs);
                Ok(match report {
                    Some(report) => Step {
                        drive: Drive::Off,
                        event: Some(Event::SelfTestFinished { report }),
                        then: Some(Active::Idle),
                    },
                    None => Step::drive(Drive::Loopback(outputs)),
                })
            }
        }
    }
}
