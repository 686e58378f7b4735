//! What the controller publishes: a [`Snapshot`] every cycle and [`Event`]s when something
//! happens. Every type here is `Copy` and of fixed size, so the loop publishes without
//! allocating.

use serde::{Deserialize, Serialize};
use trajeto_kin::{DOF, JogFrame};

use crate::ControlError;
use crate::io::{ANALOG_INPUTS, ANALOG_OUTPUTS, LinkFault};
use crate::selftest::SelfTestReport;

/// The loop's and the board's state, named as ros2_control names a hardware component's:
/// a controls engineer reads the supervisor as one. Each change is an [`Event::Lifecycle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lifecycle {
    /// Not connected to the board: before its first answer.
    Unconfigured,
    /// Connected, outputs parked (KMC on, pressure off): no mode drives the arm.
    Inactive,
    /// A mode drives the arm (or the self-test the loopback).
    Active,
    /// A stop is latched (the snapshot's `stop` says why) and the outputs are parked, until an
    /// operator acknowledges it (or resets an emergency stop), which the loop refuses while the
    /// link is down: then inactive.
    Error,
}

impl Lifecycle {
    /// Its snake_case name, as the recording and the pages say it.
    pub fn name(self) -> &'static str {
        match self {
            Lifecycle::Unconfigured => "unconfigured",
            Lifecycle::Inactive => "inactive",
            Lifecycle::Active => "active",
            Lifecycle::Error => "error",
        }
    }

    /// The state that a loop `connected` to its board, with a stop latched or not, in `mode`,
    /// is in.
    pub fn of(connected: bool, stopped: bool, mode: Mode) -> Self {
        match (stopped, connected, mode) {
            (true, _, _) => Lifecycle::Error,
            (false, false, _) => Lifecycle::Unconfigured,
            (false, true, Mode::Idle) => Lifecycle::Inactive,
            (false, true, _) => Lifecycle::Active,
        }
    }
}

/// The operating modes (SPEC §6, Figs. 3.2–3.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Hydraulic pressure off; the computer's references track the arm.
    Idle,
    /// The original operation: the master drives the slave, the computer monitors.
    MasterSlave,
    /// A stored trajectory or task is being sent.
    Automatic,
    /// Jogging joints, or the tool along X Y Z and its orientation, a step at a time.
    Keyboard,
    /// A 6-axis Cartesian velocity: the space mouse, or a gamepad through the console.
    SpaceMouse,
    /// The controls drive the model only; the arm is held.
    Animation,
    /// The hardware self-test through the loopback relay (Annex XII.3).
    SelfTest,
}

impl Mode {
    /// Its snake_case name, as it is serialised.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::MasterSlave => "master_slave",
            Mode::Automatic => "automatic",
            Mode::Keyboard => "keyboard",
            Mode::SpaceMouse => "space_mouse",
            Mode::Animation => "animation",
            Mode::SelfTest => "self_test",
        }
    }

    /// True for the modes in which the computer drives the arm (and the lock holder's
    /// heartbeat must stay alive).
    pub fn computer_drives(self) -> bool {
        matches!(self, Mode::Automatic | Mode::Keyboard | Mode::SpaceMouse | Mode::Animation)
    }
}

/// What a gripper instruction at the end of a trajectory does (§3.2.1.2, mode 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GripperAction {
    Open,
    Close,
    /// Turn the gripper by the run's rotation step.
    Rotate,
}

/// One keyboard jog step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "space", rename_all = "snake_case")]
pub enum Jog {
    /// Joint `joint` (0-based) by `step_deg`.
    Joint { joint: usize, step_deg: f64 },
    /// Cartesian coordinate `axis` (0–5: x, y, z in mm, ψ, θ, φ in deg) by `step`, along the
    /// world's or the tool's axes, through the inverse kinematics.
    Cartesian { axis: usize, step: f64, frame: JogFrame },
}

/// Largest joint jog step, deg: a jog is a nudge.
pub const MAX_JOINT_STEP_DEG: f64 = 10.0;
/// Largest Cartesian jog step along x, y or z, mm.
pub const MAX_LINEAR_STEP_MM: f64 = 100.0;
/// Largest Cartesian jog step about ψ, θ or φ, deg.
pub const MAX_ANGULAR_STEP_DEG: f64 = 10.0;
/// Fastest Cartesian velocity asked for, mm/s and deg/s per component.
pub const MAX_LINEAR_MM_S: f64 = 500.0;
pub const MAX_ANGULAR_DEG_S: f64 = 90.0;

/// `value` above 0 and at most `max` in magnitude, or the error that names it.
fn step_within(what: &'static str, value: f64, max: f64, range: &'static str) -> Result<(), ControlError> {
    if value.abs() > 0.0 && value.abs() <= max { Ok(()) } else { Err(ControlError::BadValue { what, value, range }) }
}

/// Joint or axis `index` (0-based) one of the six.
fn index_within(what: &'static str, index: usize) -> Result<(), ControlError> {
    match index < DOF {
        true => Ok(()),
        false => Err(ControlError::BadValue { what, value: index as f64, range: "0 to 5" }),
    }
}

impl Jog {
    /// A joint or an axis of the six, a finite step within its range (refused, never clamped):
    /// |joint step| in (0, 10] °, |linear step| in (0, 100] mm, |angular step| in (0, 10] °.
    pub fn validate(&self) -> Result<(), ControlError> {
        match *self {
            Jog::Joint { joint, step_deg } => {
                index_within("the joint", joint)?;
                step_within("the joint step", step_deg, MAX_JOINT_STEP_DEG, "non-zero and at most 10° either way")
            }
            Jog::Cartesian { axis, step, .. } => {
                index_within("the axis", axis)?;
                match axis < 3 {
                    true => step_within(
                        "the linear step",
                        step,
                        MAX_LINEAR_STEP_MM,
                        "non-zero and at most 100 mm either way",
                    ),
                    false => step_within(
                        "the angular step",
                        step,
                        MAX_ANGULAR_STEP_DEG,
                        "non-zero and at most 10° either way",
                    ),
                }
            }
        }
    }
}

/// A Cartesian velocity command for the tool centre point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Velocity {
    pub linear_mm_s: [f64; 3],
    pub angular_deg_s: [f64; 3],
    #[serde(default)]
    pub frame: JogFrame,
}

impl Velocity {
    /// Finite components within [`MAX_LINEAR_MM_S`] and [`MAX_ANGULAR_DEG_S`] (refused, never
    /// clamped).
    pub fn validate(&self) -> Result<(), ControlError> {
        let within =
            |what, values: [f64; 3], max: f64, range| match values.iter().find(|v| !v.is_finite() || v.abs() > max) {
                Some(&value) => Err(ControlError::BadValue { what, value, range }),
                None => Ok(()),
            };
        within("the linear velocity", self.linear_mm_s, MAX_LINEAR_MM_S, "finite, at most 500 mm/s either way")?;
        within("the angular velocity", self.angular_deg_s, MAX_ANGULAR_DEG_S, "finite, at most 90°/s either way")
    }
}

/// Why the arm was stopped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    #[error("emergency stop from {from}")]
    EmergencyStop { from: EstopSource },
    #[error("the I/O link failed: {fault}")]
    LinkLost { fault: LinkFault },
    #[error("the sample is {age_ms:.1} ms old")]
    StaleSample { age_ms: f64 },
    #[error("{channel} reads {volts:.2} V, outside its potentiometer's range")]
    PotOutOfRange { channel: AdChannel, volts: f64 },
    #[error("{channel} jumped by {jump:.1}{} in one sample", channel.unit())]
    PotJump { channel: AdChannel, jump: f64 },
    #[error("{channel} is noisy: its readings scatter by {scatter:.1}{} from one sample to the next", channel.unit())]
    PotNoise { channel: AdChannel, scatter: f64 },
    #[error(
        "{channel} does not follow its command: the servo should have moved it {expected:.1}{unit}, it read {moved:.1}{unit}",
        unit = channel.unit()
    )]
    NotFollowing { channel: AdChannel, expected: f64, moved: f64 },
    #[error("joint {joint} is at {value_deg:.1}°, beyond its limits")]
    JointOutOfLimits { joint: usize, value_deg: f64 },
    #[error("joint {joint} lags its reference by {error_deg:.1}°")]
    FollowingError { joint: usize, error_deg: f64 },
    #[error("the next step would come within the collision margin: {} × {}", parts[0], parts[1])]
    Collision { parts: [Label; 2], predicted_deg: [f64; DOF] },
    #[error("the lock holder's heartbeat stopped ({age_ms:.0} ms ago)")]
    HeartbeatLost { age_ms: f64 },
    #[error("the gripper did not reach its position in time: {channel} reads {percent:.1} %")]
    GripperTimeout { channel: AdChannel, percent: f64 },
}

/// An A/D channel, named after what is wired to it (the message says "A/D channel 4 (joint 5)").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct AdChannel(pub usize);

impl AdChannel {
    /// What the channel reads, in words.
    pub fn signal(self) -> &'static str {
        const NAMES: [&str; ANALOG_INPUTS] = [
            "joint 1",
            "joint 2",
            "joint 3",
            "joint 4",
            "joint 5",
            "joint 6",
            "gripper",
            "gripper rotation",
            "master joint 1",
            "master joint 2",
            "master joint 3",
            "master joint 4",
            "master joint 5",
            "master joint 6",
            "master gripper",
            "master rotation knob",
        ];
        NAMES.get(self.0).copied().unwrap_or("not wired")
    }

    /// The unit of the value it carries.
    pub fn unit(self) -> &'static str {
        match self.0 {
            6 | 14 => " %",
            15 => "°/s",
            _ => "°",
        }
    }

    /// A channel of the master arm.
    pub fn is_master(self) -> bool {
        self.0 >= 8
    }
}

impl std::fmt::Display for AdChannel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "A/D channel {} ({})", self.0, self.signal())
    }
}

/// A short name kept inline (a part of the cell, say), so that the types the loop sends stay
/// `Copy` and allocation-free; longer names are cut at a character boundary, marked with "…".
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Label {
    bytes: [u8; Label::CAPACITY],
    len: u8,
}

impl Label {
    pub const CAPACITY: usize = 64;

    pub fn new(text: &str) -> Self {
        let mut bytes = [0; Self::CAPACITY];
        let (text, cut) = if text.len() <= Self::CAPACITY {
            (text, "")
        } else {
            let mut end = Self::CAPACITY - '…'.len_utf8();
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            (&text[..end], "…")
        };
        let len = text.len() + cut.len();
        bytes[..text.len()].copy_from_slice(text.as_bytes());
        bytes[text.len()..len].copy_from_slice(cut.as_bytes());
        Self { bytes, len: len as u8 }
    }

    pub fn as_str(&self) -> &str {
        // Built from whole characters of a `str` only.
        std::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or_default()
    }
}

impl std::fmt::Display for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Debug for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

impl Serialize for Label {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// What is wrong with an A/D channel's readings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "fault", rename_all = "snake_case")]
pub enum ChannelFault {
    /// Beyond its potentiometer's range, V.
    OutOfRange { volts: f64 },
    /// A step no joint can make in one sample, in the channel's unit.
    Jump { by: f64 },
    /// Readings that scatter from sample to sample, in the channel's unit.
    Noise { scatter: f64 },
    /// The servo was commanded to move it and the reading did not follow.
    NotFollowing { expected: f64, moved: f64 },
}

impl ChannelFault {
    /// The stop this fault is on `channel`.
    pub fn stop(self, channel: AdChannel) -> StopReason {
        match self {
            ChannelFault::OutOfRange { volts } => StopReason::PotOutOfRange { channel, volts },
            ChannelFault::Jump { by } => StopReason::PotJump { channel, jump: by },
            ChannelFault::Noise { scatter } => StopReason::PotNoise { channel, scatter },
            ChannelFault::NotFollowing { expected, moved } => StopReason::NotFollowing { channel, expected, moved },
        }
    }
}

/// Where an emergency stop came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EstopSource {
    /// An operator's command.
    Operator,
    /// The pressure-cut switch on the master.
    MasterSwitch,
}

impl std::fmt::Display for EstopSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EstopSource::Operator => "an operator",
            EstopSource::MasterSwitch => "the master's pressure-cut switch",
        })
    }
}

impl StopReason {
    /// Emergency stops latch until reset; protective stops until acknowledged.
    pub fn is_emergency(&self) -> bool {
        matches!(self, StopReason::EmergencyStop { .. })
    }
}

/// A stop, when it happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopEvent {
    pub reason: StopReason,
    pub cycle: u64,
    pub time_s: f64,
}

/// How an automatic run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "end", rename_all = "snake_case")]
pub enum RunEnd {
    Completed,
    Stopped {
        reason: StopReason,
    },
    /// Another mode was selected.
    Interrupted,
    /// The loop would not start it (the arm stopped, or moved since the run was prepared).
    Refused {
        reason: Refusal,
    },
}

impl RunEnd {
    /// Why the run did not complete, if it did not.
    pub fn reason(&self) -> Option<String> {
        match self {
            RunEnd::Completed => None,
            RunEnd::Stopped { reason } => Some(reason.to_string()),
            RunEnd::Interrupted => Some("another mode was selected".to_string()),
            RunEnd::Refused { reason } => Some(format!("refused: {reason}")),
        }
    }
}

/// Why the loop refused a command: what the event says, and what the caller that waits for
/// the loop's verdict is answered ([`crate::ControlError::Refused`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Refusal {
    /// A stop is in force.
    ArmStopped,
    /// Not every channel has read well for long enough yet, or one reads badly.
    SensorsChecking,
    /// No plausible sample of the arm yet.
    NoSample,
    /// Master-slave with a master channel that reads badly.
    MasterFaulty,
    /// The run was timed from where the arm was; it has moved since.
    ArmMoved,
    /// The self-test needs the emergency stop reset first.
    EmergencyLatched,
    /// A Cartesian jog the inverse kinematics could not reach: the arm did not move.
    Unreachable,
    /// A joint jog beyond the joint's limit (1-based joint): the arm did not move.
    BeyondLimit { joint: usize, value_deg: f64, min_deg: f64, max_deg: f64 },
    /// A joint index (0-based) the arm does not have.
    NoJoint { joint: usize },
    /// The command needs another mode.
    WrongMode { needs: Mode },
}

impl Refusal {
    /// The id pages word it by (the console's error kinds).
    pub fn id(self) -> &'static str {
        match self {
            Refusal::ArmStopped => "arm_stopped",
            Refusal::SensorsChecking => "sensors_checking",
            Refusal::NoSample => "no_sample",
            Refusal::MasterFaulty => "master_faulty",
            Refusal::ArmMoved => "arm_moved",
            Refusal::EmergencyLatched => "emergency_latched",
            Refusal::Unreachable => "unreachable",
            Refusal::BeyondLimit { .. } => "beyond_limit",
            Refusal::NoJoint { .. } => "no_joint",
            Refusal::WrongMode { .. } => "wrong_mode",
        }
    }
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::ArmStopped => f.write_str("the arm is stopped: acknowledge (or reset the emergency stop) first"),
            Refusal::SensorsChecking => f.write_str("the arm's sensors are still being checked, or one reads badly"),
            Refusal::NoSample => f.write_str("there is no good sample of the arm yet"),
            Refusal::MasterFaulty => {
                f.write_str("a master channel reads badly (the snapshot's faulty channels name it)")
            }
            Refusal::ArmMoved => f.write_str("the arm moved since the run was prepared"),
            Refusal::EmergencyLatched => f.write_str("reset the emergency stop first"),
            Refusal::Unreachable => f.write_str("the tool cannot reach that: the step was not taken"),
            Refusal::BeyondLimit { joint, value_deg, min_deg, max_deg } => {
                write!(f, "joint {joint} would go to {value_deg:.3}°, beyond its limits [{min_deg:.3}°, {max_deg:.3}°]")
            }
            Refusal::NoJoint { joint } => write!(f, "there is no joint {}: the arm has 6", joint + 1),
            Refusal::WrongMode { needs } => write!(f, "it needs {} mode", needs.name()),
        }
    }
}

/// An automatic run's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunSummary {
    pub end: RunEnd,
    /// Points of the trajectories (without the approach moves).
    pub points: usize,
    pub items: usize,
    /// Largest difference between each joint's reference and its measured angle, deg.
    pub max_tracking_error_deg: [f64; DOF],
    pub duration_s: f64,
    /// Late cycles during the run (see [`Snapshot::late_cycles`]).
    pub late_cycles: u64,
    /// Cycles that never ran during the run (see [`Snapshot::missed_cycles`]).
    pub missed_cycles: u64,
    /// The run's longest period, ms.
    pub max_period_ms: f64,
    /// How much longer than its timing the run took because its clock could not follow the
    /// wall clock (a gap between fresh samples longer than the loop credits), s.
    pub slowed_s: f64,
}

/// The phase of an automatic run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunPhase {
    /// Holding the start while the servos settle under pressure.
    Settling,
    Moving,
    Gripper,
}

/// The active mode and how it is doing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum ModeStatus {
    Idle,
    /// `aligned` once the master came close enough to the slave to take over.
    MasterSlave {
        aligned: bool,
    },
    Automatic {
        /// 1-based trajectory of the task.
        item: usize,
        items: usize,
        phase: RunPhase,
        /// Fraction of the whole run's time done.
        progress: f64,
        max_tracking_error_deg: [f64; DOF],
    },
    Keyboard,
    SpaceMouse,
    Animation,
    SelfTest {
        step: usize,
        steps: usize,
    },
}

impl ModeStatus {
    pub fn mode(&self) -> Mode {
        match self {
            ModeStatus::Idle => Mode::Idle,
            ModeStatus::MasterSlave { .. } => Mode::MasterSlave,
            ModeStatus::Automatic { .. } => Mode::Automatic,
            ModeStatus::Keyboard => Mode::Keyboard,
            ModeStatus::SpaceMouse => Mode::SpaceMouse,
            ModeStatus::Animation => Mode::Animation,
            ModeStatus::SelfTest { .. } => Mode::SelfTest,
        }
    }
}

/// The animation mode's model: where the operator jogged it (the arm stays put).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnimationModel {
    pub joints_deg: [f64; DOF],
    /// The TCP's x, y, z (mm) and ψ, θ, φ (deg).
    pub tcp: [f64; 6],
}

/// The controller's state after one cycle: what Monitoring shows (Fig. XII.7) and what the
/// recording's state channel holds, one per cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Snapshot {
    pub cycle: u64,
    /// Since the controller started, s.
    pub time_s: f64,
    /// Wall-clock time of the cycle's start, ns since the Unix epoch.
    pub unix_time_ns: u64,
    /// Since the previous cycle's start, s.
    pub period_s: f64,
    /// The read and the write of this cycle, µs.
    pub io_read_us: f64,
    pub io_write_us: f64,
    /// Cycles that started late by more than a period.
    pub overruns: u64,
    /// Late cycles so far: cycles without a fresh sample (the loop held its outputs), or whose
    /// period exceeded 1.5 × the nominal one.
    pub late_cycles: u64,
    /// Cycles that never ran so far: the deadlines that long periods passed without a cycle
    /// (a period of n nominal ones, rounded, missed n − 1).
    pub missed_cycles: u64,
    /// The longest period so far, ms.
    pub max_period_ms: f64,
    /// How old the last valid sample is at this cycle's start, ms (from when it was asked
    /// for); past the link budget (`max_sample_age_ms`) the arm stops.
    pub sample_age_ms: f64,
    /// The last read's failure, if it failed.
    pub link_fault: Option<LinkFault>,
    /// This cycle read a fresh, valid sample of the arm. When false (the read failed or its
    /// answer is late: the loop holds its outputs), the measured fields below (joints, gripper,
    /// rotation, `tcp`, tracking error, inputs) are the last valid sample's, or zeros before
    /// the first, and a recording writes them as null.
    pub measured: bool,
    pub slave_deg: [f64; DOF],
    pub master_deg: [f64; DOF],
    pub gripper_percent: f64,
    pub rotation_deg: f64,
    /// The tool centre point from the slave's joints: x y z (mm), ψ θ φ (deg).
    pub tcp: [f64; 6],
    /// The joint references the safety layer let through this cycle, deg.
    pub reference_deg: [f64; DOF],
    /// Last cycle's reference less this cycle's measured angle, deg.
    pub tracking_error_deg: [f64; DOF],
    pub analog_in_v: [f64; ANALOG_INPUTS],
    pub analog_out_v: [f64; ANALOG_OUTPUTS],
    pub digital_in: u16,
    pub digital_out: u16,
    pub status: ModeStatus,
    /// The lock holder (if their heartbeat is alive).
    pub lock_holder: Option<u64>,
    /// The stop in force, if any.
    pub stop: Option<StopEvent>,
    pub lifecycle: Lifecycle,
    /// A/D channels whose readings are bad now (bit `c` for channel `c`), the master's too.
    pub faulty_channels: u16,
    /// Every channel has been read well enough to judge: a mode may start.
    pub sensors_checked: bool,
    /// The servos settled under pressure (the follow check is armed); until then the computer's
    /// modes hold the arm still.
    pub settled: bool,
    /// Records the recorder could not take (it fell behind), since recording started.
    pub dropped_records: u64,
    /// Events nobody read in time, dropped.
    pub dropped_events: u64,
}

/// Something that happened in the loop.
// Unboxed on purpose: the loop sends events by value, without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    ModeChanged {
        from: Mode,
        to: Mode,
    },
    Lifecycle {
        from: Lifecycle,
        to: Lifecycle,
    },
    /// The link went down, or came up: the board answered (first, or again after the link
    /// was down), or the driver made a new connection (`connections`: so far, one more is a
    /// reconnect).
    Link {
        connected: bool,
        connections: u64,
    },
    Stopped {
        stop: StopEvent,
    },
    /// A protective stop was acknowledged, or an emergency stop reset.
    StopCleared,
    /// A command that the loop could not carry out (`command`: its snake_case op name).
    Refused {
        command: &'static str,
        reason: Refusal,
    },
    RunFinished {
        summary: RunSummary,
    },
    SelfTestFinished {
        report: SelfTestReport,
    },
    /// A Cartesian jog or velocity step the inverse kinematics could not reach.
    Unreachable,
    /// A channel the arm's motion does not depend on in this mode went bad (the master's, out
    /// of master-slave): the operator is told, the arm goes on. A slave channel's fault is a
    /// stop instead.
    ChannelFault {
        channel: AdChannel,
        #[serde(flatten)]
        fault: ChannelFault,
    },
}

/// An event and when it happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimedEvent {
    pub cycle: u64,
    pub time_s: f64,
    pub unix_time_ns: u64,
    #[serde(flatten)]
    pub event: Event,
}
