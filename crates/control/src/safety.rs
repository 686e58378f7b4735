//! The safety layer: every mode's demand passes through it on its way to the outputs, and it
//! alone can make the [`Approved`] outputs the controller writes — the type has no other
//! constructor, so no mode can bypass it.
//!
//! It checks every sample (the link, the sample's age, the master's pressure-cut switch, every
//! A/D channel's plausibility and whether the slave's follow their servos' commands
//! ([`crate::channels`]), the joints against their limits, the following error, the lock
//! holder's heartbeat) and every demand (joint limits, joint and Cartesian speeds, a collision
//! guard that predicts the next step), and turns any failure into a stop:
//! - a **protective stop** cuts the hydraulic pressure and holds the references where the arm
//!   was; it lasts until acknowledged;
//! - an **emergency stop** drops every output line (pressure, KMC, all) and latches until reset.

use serde::{Deserialize, Serialize};
use trajeto_kin::{DOF, JointVector, Robot};
use trajeto_scene::{Checker, CollisionTest, Engine, PosedBody};

use crate::calibration::Calibration;
use crate::channels::{ChannelMonitor, Demand, Follow};
use crate::io::map::{AD_RANGE, DA_RANGES, ai, ao, coil, di};
use crate::io::{ANALOG_INPUTS, InputImage, LinkFault, OutputImage, bit};
use crate::state::{AdChannel, ChannelFault, EstopSource, Label, Mode, StopEvent, StopReason};

/// The safety layer's limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SafetyConfig {
    /// Fraction of each joint's top speed a reference may move at. Default 1.
    pub speed_fraction: f64,
    /// Top speed of the tool centre point's reference, mm/s. Default 500.
    pub max_tcp_speed_mm_s: f64,
    /// A measured joint this far beyond its limits stops the arm, deg. Default 2.
    pub limit_margin_deg: f64,
    /// A joint lagging its reference (or the master, in master-slave) by more stops the arm,
    /// deg. Default 8.
    pub following_error_deg: f64,
    /// The collision guard's margin, mm. Default 5.
    pub collision_margin_mm: f64,
    /// How far ahead the collision guard extrapolates the motion, s. Default 0.25.
    pub collision_horizon_s: f64,
    /// A potentiometer reading more than this beyond its joint's range (as an angle) is out of
    /// range, deg. Default 10.
    pub pot_range_margin_deg: f64,
    /// A joint reading that moves more than twice its top speed allows in the time between
    /// two samples, plus this, is a jump, deg. Default 5.
    pub pot_jump_deg: f64,
    /// The link budget: the longest the arm moves on a stale sample, ms. A late or lost answer
    /// is tolerated (the loop holds the outputs it last approved) until no valid sample has
    /// come for this long; then the arm stops. Default 100 (ten cycles at 100 Hz).
    pub max_sample_age_ms: f64,
    /// A channel whose readings scatter about a constant-speed prediction by more than this
    /// (root mean square) is noisy, A/D counts. Default 20 (the converter's own noise is about
    /// 1.5).
    pub pot_noise_lsb: f64,
    /// The servo model of the follow check (see `channels::Follow`): the MSC's proportional
    /// gain, joint speed per degree of error, 1/s. Default 15.
    pub servo_gain_per_s: f64,
    /// The servo valves' first-order lag, s. Default 0.03.
    pub valve_lag_s: f64,
    /// The gripper's top speed, %/s. Default 60.
    pub gripper_speed_percent_s: f64,
    /// The gripper rotation's top speed, deg/s. Default 90.
    pub rotation_speed_deg_s: f64,
    /// The follow check looks at motions the model predicts of at least this, deg (the gripper:
    /// five times this, in %). Default 1.
    pub follow_min_motion_deg: f64,
    /// A reading that moves less than this share of what the model predicts (or against it)
    /// does not follow its command. Default 0.25 (a servo four times slower than its model
    /// still passes).
    pub follow_ratio: f64,
    /// After the pressure comes on, the modes hold the arm still this long while the follow
    /// check learns what the calibration leaves between reference and reading, s. Default 0.3.
    pub settle_s: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        Self {
            speed_fraction: 1.0,
            max_tcp_speed_mm_s: 500.0,
            limit_margin_deg: 2.0,
            following_error_deg: 8.0,
            collision_margin_mm: 5.0,
            collision_horizon_s: 0.25,
            pot_range_margin_deg: 10.0,
            pot_jump_deg: 5.0,
            max_sample_age_ms: 100.0,
            pot_noise_lsb: 20.0,
            servo_gain_per_s: 15.0,
            valve_lag_s: 0.03,
            gripper_speed_percent_s: 60.0,
            rotation_speed_deg_s: 90.0,
            follow_min_motion_deg: 1.0,
            follow_ratio: 0.25,
            settle_s: 0.3,
        }
    }
}

impl SafetyConfig {
    pub fn validate(&self) -> Result<(), crate::ControlError> {
        let checks: [(&'static str, f64, f64, f64); 17] = [
            ("the speed fraction", self.speed_fraction, 0.0, 1.0),
            ("the top TCP speed", self.max_tcp_speed_mm_s, 0.0, 5000.0),
            ("the limit margin", self.limit_margin_deg, 0.0, 30.0),
            ("the following error", self.following_error_deg, 0.0, 90.0),
            ("the collision margin", self.collision_margin_mm, 0.0, 1000.0),
            ("the collision horizon", self.collision_horizon_s, 0.0, 5.0),
            ("the potentiometer range margin", self.pot_range_margin_deg, 0.0, 90.0),
            ("the potentiometer jump", self.pot_jump_deg, 0.0, 90.0),
            ("the sample age", self.max_sample_age_ms, 0.0, 10_000.0),
            ("the potentiometer noise", self.pot_noise_lsb, 0.0, 4096.0),
            ("the servo gain", self.servo_gain_per_s, 0.0, 1000.0),
            ("the valve lag", self.valve_lag_s, 0.0, 1.0),
            ("the gripper speed", self.gripper_speed_percent_s, 0.0, 1000.0),
            ("the rotation speed", self.rotation_speed_deg_s, 0.0, 1000.0),
            ("the follow check's least motion", self.follow_min_motion_deg, 0.0, 30.0),
            ("the follow ratio", self.follow_ratio, 0.0, 1.0),
            ("the settling time", self.settle_s, 0.0, 10.0),
        ];
        for (what, value, lo, hi) in checks {
            if !(value > lo && value <= hi) {
                return Err(crate::ControlError::BadValue { what, value, range: "positive and within its bound" });
            }
        }
        Ok(())
    }
}

/// One cycle's inputs in engineering units, through the calibration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Measured {
    pub slave_deg: [f64; DOF],
    pub master_deg: [f64; DOF],
    pub gripper_percent: f64,
    pub master_gripper_percent: f64,
    pub rotation_deg: f64,
    pub master_rate_deg_s: f64,
    pub volts: [f64; ANALOG_INPUTS],
    pub digital: u16,
}

impl Measured {
    /// The readings of `volts` through `calibration`, with the digital lines `digital`.
    pub fn new(volts: [f64; ANALOG_INPUTS], digital: u16, calibration: &Calibration) -> Self {
        Self {
            slave_deg: std::array::from_fn(|i| calibration.joints[i].slave.value(volts[ai::SLAVE_JOINTS[i]])),
            master_deg: std::array::from_fn(|i| calibration.joints[i].master.value(volts[ai::MASTER_JOINTS[i]])),
            gripper_percent: calibration.gripper.slave.value(volts[ai::SLAVE_GRIPPER]),
            master_gripper_percent: calibration.gripper.master.value(volts[ai::MASTER_GRIPPER]),
            rotation_deg: calibration.rotation.value(volts[ai::SLAVE_ROTATION]),
            master_rate_deg_s: calibration.rotation_rate.value(volts[ai::MASTER_ROTATION]),
            volts,
            digital,
        }
    }

    /// The readings of a raw sample, unchecked.
    pub fn raw(inputs: &InputImage, calibration: &Calibration) -> Self {
        Self::new(inputs.analog_counts.map(|c| AD_RANGE.volts(c)), inputs.digital, calibration)
    }
}

/// What a mode asks for this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Drive {
    /// Pressure off; the references track the arm.
    Off,
    /// The master drives the MSC.
    Master,
    /// The computer drives the MSC.
    Computer { reference_deg: [f64; DOF], gripper_percent: f64, rotation_rate_deg_s: f64 },
    /// The self-test's raw outputs, through the loopback relay.
    Loopback(OutputImage),
}

/// Outputs the safety layer let through: the only thing the controller writes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approved {
    outputs: OutputImage,
    reference_deg: [f64; DOF],
}

impl Approved {
    pub fn outputs(&self) -> &OutputImage {
        &self.outputs
    }

    /// The joint references sent, deg.
    pub fn reference_deg(&self) -> [f64; DOF] {
        self.reference_deg
    }
}

/// What the controller tells the safety layer about the cycle, beside the sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CycleFacts {
    /// When the sample was answered, s on the loop's clock.
    pub time_s: f64,
    /// When it was asked for, s (the reading was taken in between).
    pub asked_s: f64,
    /// How long its request took (the reading was taken within), ms.
    pub read_ms: f64,
    pub mode: Mode,
    /// The lock holder's heartbeat age, ms, if the heartbeat lapsed.
    pub heartbeat_lapsed_ms: Option<f64>,
}

/// The slave's channels the follow check watches: its joints, then the gripper and its
/// rotation (A/D channels 0–7).
const FOLLOWED: usize = DOF + 2;
/// The slave arm's A/D channels, as bits.
const SLAVE_CHANNELS: u16 = 0x00ff;
/// The gripper's follow check looks at motions this many times the joints' least, in %.
const GRIPPER_MOTION_SCALE: f64 = 5.0;

/// A cycle's sample as the safety layer judged it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Inspection {
    /// The readings the cycle goes on with (a held-back reading replaced by its last good
    /// one); `None` when the read failed.
    pub measured: Option<Measured>,
    /// Why the arm must stop, if it must.
    pub stop: Option<StopReason>,
    /// A master channel that went bad while the master does not drive: the operator is told.
    pub notice: Option<(AdChannel, ChannelFault)>,
}

/// The safety layer's state.
#[derive(Debug)]
pub(crate) struct SafetyLayer {
    config: SafetyConfig,
    robot: Robot,
    calibration: Calibration,
    checker: Checker,
    body: PosedBody,
    tests: Vec<CollisionTest>,
    channels: ChannelMonitor,
    follow: [Follow; FOLLOWED],
    /// What each followed channel's servo was told by the last write.
    demand: [Demand; FOLLOWED],
    /// The followed channels' readings of the last good sample, and when it was answered.
    followed: Option<([f64; FOLLOWED], f64)>,
    /// Master channels already reported as bad.
    reported: u16,
    /// The last plausible sample and its time.
    previous: Option<(Measured, f64)>,
    /// The last references sent while the computer drove.
    computer_reference: Option<[f64; DOF]>,
    /// While the master drives: where the slave can be by now, following the master at its
    /// top speeds (the MSC saturates when the master moves faster).
    master_model: Option<[f64; DOF]>,
    /// The gripper's reference: latched once from a checked reading when the computer takes
    /// over, then changed by instructions only — never driven toward a reading.
    gripper_reference: Option<f64>,
    stop: Option<StopEvent>,
    /// Where the references stay during a stop.
    held_deg: [f64; DOF],
    held_gripper: f64,
}

fn follows(robot: &Robot, config: &SafetyConfig) -> [Follow; FOLLOWED] {
    let (gain, motion) = (config.servo_gain_per_s, config.follow_min_motion_deg);
    std::array::from_fn(|c| match c {
        c if c < DOF => Follow::new(gain, robot.joints()[c].max_speed_rad_s.to_degrees(), motion),
        ai::SLAVE_GRIPPER => Follow::new(gain, config.gripper_speed_percent_s, GRIPPER_MOTION_SCALE * motion),
        _ => Follow::new(gain, config.rotation_speed_deg_s, GRIPPER_MOTION_SCALE * motion),
    })
}

impl SafetyLayer {
    /// `checker` is the robot in its cell (the collision guard tests it with the cell's
    /// automatic tests, `tests`).
    pub fn new(config: SafetyConfig, calibration: Calibration, checker: Checker, tests: Vec<CollisionTest>) -> Self {
        let robot = checker.robot().clone();
        let body = checker.posed_body();
        Self {
            channels: ChannelMonitor::new(&robot, &calibration, config),
            follow: follows(&robot, &config),
            demand: [Demand::None; FOLLOWED],
            followed: None,
            reported: 0,
            config,
            robot,
            calibration,
            checker,
            body,
            tests,
            previous: None,
            computer_reference: None,
            master_model: None,
            gripper_reference: None,
            stop: None,
            held_deg: [0.0; DOF],
            held_gripper: 50.0,
        }
    }

    pub fn set_calibration(&mut self, calibration: Calibration) {
        // New lines read the same volts as other angles: no reading to compare against, and
        // the follow check learns the new lines' offsets again.
        self.channels = ChannelMonitor::new(&self.robot, &calibration, self.config);
        self.follow = follows(&self.robot, &self.config);
        self.followed = None;
        self.calibration = calibration;
        self.previous = None;
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn config(&self) -> &SafetyConfig {
        &self.config
    }

    pub fn set_config(&mut self, config: SafetyConfig) {
        self.config = config;
        self.set_calibration(self.calibration);
    }

    /// The last references sent while the computer drove: where a computer mode's next
    /// reference starts from.
    pub fn computer_reference(&self) -> Option<[f64; DOF]> {
        self.computer_reference
    }

    /// Every channel has been read well enough to judge the next reading, and the slave's read
    /// well: a mode may start (master-slave also needs the master's: see the faulty channels).
    pub fn channels_checked(&self) -> bool {
        self.channels.primed() && self.channels.faulty() & SLAVE_CHANNELS == 0
    }

    /// The channels that read badly now (bit per A/D channel).
    pub fn faulty_channels(&self) -> u16 {
        self.channels.faulty()
    }

    /// The servos settled under pressure: the follow check of every slave channel is armed,
    /// and the modes may move the arm.
    pub fn settled(&self) -> bool {
        self.follow.iter().take(ai::SLAVE_GRIPPER + 1).all(Follow::armed)
    }

    /// The gripper's reference a mode starts from: the one in force, or (the first time, or
    /// after the master drove it) the checked reading `m`, latched.
    pub fn gripper_hold(&mut self, m: &Measured) -> f64 {
        *self.gripper_reference.get_or_insert(m.gripper_percent.clamp(0.0, 100.0))
    }

    pub fn stop(&self) -> Option<StopEvent> {
        self.stop
    }

    /// Puts the arm in a stop (the first reason stands until cleared; an emergency stop
    /// overrides a protective one). True when this is a new stop.
    pub fn trip(&mut self, reason: StopReason, cycle: u64, time_s: f64) -> bool {
        let escalates = reason.is_emergency() && !self.stop.is_some_and(|s| s.reason.is_emergency());
        if self.stop.is_some() && !escalates {
            return false;
        }
        if self.stop.is_none() {
            self.held_deg = self.previous.map_or(self.held_deg, |(m, _)| m.slave_deg);
            self.held_gripper =
                self.gripper_reference.or(self.previous.map(|(m, _)| m.gripper_percent)).unwrap_or(self.held_gripper);
        }
        self.stop = Some(StopEvent { reason, cycle, time_s });
        self.computer_reference = None;
        self.master_model = None;
        true
    }

    /// Clears a protective stop (the acknowledge); an emergency stop needs
    /// [`SafetyLayer::reset_emergency`]. True when a stop was cleared.
    pub fn acknowledge(&mut self) -> bool {
        match self.stop {
            Some(s) if !s.reason.is_emergency() => {
                self.stop = None;
                true
            }
            _ => false,
        }
    }

    pub fn reset_emergency(&mut self) -> bool {
        match self.stop {
            Some(s) if s.reason.is_emergency() => {
                self.stop = None;
                true
            }
            _ => false,
        }
    }

    /// Judges one fresh sample (`Err` for a failed read), at the time it was taken
    /// (`facts.time_s`): every channel's plausibility, the servos' follow check, the joints'
    /// limits, the following error, the heartbeat. The loop does not call it for a cycle that
    /// holds an old sample, which would look like a joint standing still.
    pub fn inspect(&mut self, sample: Result<&InputImage, LinkFault>, facts: &CycleFacts) -> Inspection {
        let quiet = |measured, stop| Inspection { measured, stop, notice: None };
        let inputs = match sample {
            Err(fault) => return quiet(None, Some(StopReason::LinkLost { fault })),
            Ok(inputs) => inputs,
        };
        if facts.mode == Mode::SelfTest || bit(inputs.digital, di::LOOPBACK_ENGAGED) {
            // The inputs are the loopback's, not the arm's (which the relay disconnects and
            // depressurises): nothing to judge, and no previous reading to compare the next
            // real one with.
            self.channels.reset();
            self.followed = None;
            self.previous = None;
            return quiet(Some(Measured::raw(inputs, &self.calibration)), None);
        }
        let raw = inputs.analog_counts.map(|c| AD_RANGE.volts(c));
        let verdict = self.channels.check(&raw, facts.time_s, facts.read_ms / 1e3);
        let m = Measured::new(verdict.volts, inputs.digital, &self.calibration);
        if bit(m.digital, di::MASTER_PRESSURE_CUT) {
            return quiet(Some(m), Some(StopReason::EmergencyStop { from: EstopSource::MasterSwitch }));
        }
        let master_drives = facts.mode == Mode::MasterSlave;
        let mut stop = None;
        let mut notice = None;
        for (c, fault) in verdict.faults.iter().enumerate() {
            let (Some(fault), channel) = (*fault, AdChannel(c)) else { continue };
            if !channel.is_master() || master_drives {
                stop = stop.or(Some(fault.stop(channel)));
            } else if self.reported & (1 << c) == 0 && notice.is_none() {
                notice = Some((channel, fault));
                self.reported |= 1 << c;
            }
        }
        // A master channel that reads well again is reported again when it next goes bad.
        self.reported &= self.channels.faulty();
        let stop = stop
            .or_else(|| self.follow_check(&verdict.values, &m, facts))
            .or_else(|| self.limits(&m))
            .or_else(|| self.following(&m, facts.mode));
        if stop.is_none() {
            self.previous = Some((m, facts.time_s));
        }
        let heartbeat = facts.heartbeat_lapsed_ms.filter(|_| facts.mode.computer_drives());
        let stop = stop.or(heartbeat.map(|age_ms| StopReason::HeartbeatLost { age_ms }));
        Inspection { measured: Some(m), stop, notice }
    }

    /// The follow check of the slave's channels against what their servos were told. The
    /// servo is given the shortest time the two readings can be apart (from the last one's
    /// answer to this one's request): a late answer, or a client thread scheduled late, must
    /// not make the model expect motion the servo had no time for.
    fn follow_check(&mut self, values: &[f64; ANALOG_INPUTS], m: &Measured, facts: &CycleFacts) -> Option<StopReason> {
        let now: [f64; FOLLOWED] = std::array::from_fn(|c| values[c]);
        let before = self.followed.replace((now, facts.time_s));
        let (previous, t0) = before?;
        let dt_s = (facts.asked_s - t0).max(1e-6);
        let pressure = bit(m.digital, di::PRESSURE_OK);
        (0..FOLLOWED).find_map(|c| {
            let demand = if pressure { self.demand[c] } else { Demand::None };
            self.follow[c]
                .update(&self.config, demand, previous[c], now[c], facts.time_s, dt_s)
                .map(|fault| fault.stop(AdChannel(c)))
        })
    }

    fn limits(&self, m: &Measured) -> Option<StopReason> {
        self.robot.joints().iter().enumerate().find_map(|(i, joint)| {
            let q = m.slave_deg[i];
            let margin = self.config.limit_margin_deg;
            (q < joint.min_rad.to_degrees() - margin || q > joint.max_rad.to_degrees() + margin)
                .then_some(StopReason::JointOutOfLimits { joint: i + 1, value_deg: q })
        })
    }

    fn following(&self, m: &Measured, mode: Mode) -> Option<StopReason> {
        let reference = match (self.computer_reference, self.master_model.filter(|_| mode == Mode::MasterSlave)) {
            (Some(r), _) | (None, Some(r)) => r,
            (None, None) => return None,
        };
        (0..DOF).find_map(|i| {
            let error_deg = (reference[i] - m.slave_deg[i]).abs();
            (error_deg > self.config.following_error_deg)
                .then_some(StopReason::FollowingError { joint: i + 1, error_deg })
        })
    }

    /// Notes what the outputs just written tell each followed channel's servo: the D/A
    /// references as the MSC reads them back (counts through the calibration) while the
    /// computer drives; nothing without pressure, nor while the master drives — the master-slave
    /// mode is where the calibration is made, with lines not yet known, so no model of the servo
    /// holds there; the following error against the master stays in force.
    pub fn wrote(&mut self, outputs: &OutputImage) {
        let computer = bit(outputs.digital, coil::HYDRAULIC_PRESSURE)
            && bit(outputs.digital, coil::KMC_COMPUTER)
            && !bit(outputs.digital, coil::LOOPBACK);
        let cal = &self.calibration;
        let da = |channel: usize| DA_RANGES[channel].volts(outputs.analog_counts[channel]);
        let demand = std::array::from_fn(|c| match (computer, c) {
            (false, _) => Demand::None,
            (true, c) if c < DOF => Demand::Position(cal.joints[c].master.value(da(ao::JOINT_REFERENCES[c]))),
            (true, ai::SLAVE_GRIPPER) => Demand::Position(cal.gripper.master.value(da(ao::GRIPPER))),
            (true, _) => Demand::Rate(cal.rotation_rate.value(da(ao::ROTATION_RATE))),
        });
        self.demand = demand;
    }

    /// The outputs of the stop in force (protective: pressure off, references held; emergency:
    /// every line off).
    pub fn stopped_outputs(&self) -> Approved {
        let emergency = self.stop.is_some_and(|s| s.reason.is_emergency());
        let lines = if emergency { 0 } else { 1 << coil::KMC_COMPUTER };
        self.outputs(self.held_deg, self.held_gripper, 0.0, lines)
    }

    /// Every line off, the references where the arm last was: what the loop leaves behind when
    /// it ends (as the board's watchdog would).
    pub fn parked_outputs(&self) -> Approved {
        let at = self.previous.map_or(self.held_deg, |(m, _)| m.slave_deg);
        self.outputs(at, self.held_gripper, 0.0, 0)
    }

    /// Turns `drive` into outputs within the limits, or the reason to stop.
    pub fn approve(&mut self, drive: Drive, m: &Measured, dt_s: f64) -> Result<Approved, StopReason> {
        let pressure = 1 << coil::HYDRAULIC_PRESSURE;
        let computer = 1 << coil::KMC_COMPUTER;
        match drive {
            Drive::Off => {
                self.computer_reference = None;
                self.master_model = None;
                let gripper = self.gripper_reference.unwrap_or(m.gripper_percent);
                Ok(self.outputs(m.slave_deg, gripper, 0.0, computer))
            }
            Drive::Master => {
                let velocity = self.previous_velocity(m, dt_s);
                self.guard(&m.slave_deg, &velocity)?;
                self.computer_reference = None;
                // The master moves the gripper: the computer takes its reference over from a
                // reading when it next drives.
                self.gripper_reference = None;
                let model = self.master_model.unwrap_or(m.slave_deg);
                self.master_model = Some(self.limited(&model, &m.master_deg, dt_s));
                // The references follow the arm, so the computer can take over without a jump.
                Ok(self.outputs(m.slave_deg, m.gripper_percent, 0.0, pressure))
            }
            Drive::Computer { reference_deg, gripper_percent, rotation_rate_deg_s } => {
                let from = self.computer_reference.unwrap_or(m.slave_deg);
                let reference = self.limited(&from, &reference_deg, dt_s);
                let velocity: [f64; DOF] = std::array::from_fn(|i| (reference[i] - from[i]) / dt_s.max(1e-6));
                self.guard(&reference, &velocity)?;
                self.computer_reference = Some(reference);
                self.master_model = None;
                let rate_max = self.calibration.rotation_rate.at[1].abs();
                let rate = rotation_rate_deg_s.clamp(-rate_max, rate_max);
                let gripper = gripper_percent.clamp(0.0, 100.0);
                self.gripper_reference = Some(gripper);
                Ok(self.outputs(reference, gripper, rate, pressure | computer))
            }
            Drive::Loopback(raw) => {
                self.computer_reference = None;
                self.master_model = None;
                // Only once the relay reports engaged are the outputs off the arm: until then,
                // every line but the relay's stays off.
                let relay = 1 << coil::LOOPBACK;
                let engaged = bit(m.digital, di::LOOPBACK_ENGAGED);
                let digital = if engaged { raw.digital | relay } else { relay };
                let analog_counts =
                    if engaged { raw.analog_counts } else { self.stopped_outputs().outputs.analog_counts };
                Ok(Approved { outputs: OutputImage { analog_counts, digital }, reference_deg: m.slave_deg })
            }
        }
    }

    /// `target` within the joint limits, reached from `from` no faster than the joint and
    /// Cartesian speed limits allow in `dt_s` (the step is scaled down as a whole).
    fn limited(&self, from: &[f64; DOF], target: &[f64; DOF], dt_s: f64) -> [f64; DOF] {
        let joints = self.robot.joints();
        let target: [f64; DOF] =
            std::array::from_fn(|i| target[i].clamp(joints[i].min_rad.to_degrees(), joints[i].max_rad.to_degrees()));
        let mut scale: f64 = 1.0;
        for (i, joint) in joints.iter().enumerate() {
            let allowed = joint.max_speed_rad_s.to_degrees() * self.config.speed_fraction * dt_s;
            let step = (target[i] - from[i]).abs();
            if step > allowed {
                scale = scale.min(allowed / step);
            }
        }
        let at = |s: f64| -> [f64; DOF] { std::array::from_fn(|i| from[i] + s * (target[i] - from[i])) };
        let rad = |q: [f64; DOF]| -> JointVector { q.map(f64::to_radians) };
        let travel =
            (self.robot.tcp_pose(&rad(at(scale))).position_mm - self.robot.tcp_pose(&rad(*from)).position_mm).norm();
        let allowed = self.config.max_tcp_speed_mm_s * dt_s;
        if travel > allowed {
            scale *= allowed / travel;
        }
        at(scale)
    }

    fn previous_velocity(&self, m: &Measured, dt_s: f64) -> [f64; DOF] {
        match &self.previous {
            Some((before, _)) => std::array::from_fn(|i| (m.slave_deg[i] - before.slave_deg[i]) / dt_s.max(1e-6)),
            None => [0.0; DOF],
        }
    }

    /// The collision guard: `Err` when the configuration the arm heads for, `horizon` ahead at
    /// `velocity_deg_s`, comes within the margin of the cell or itself.
    fn guard(&mut self, at_deg: &[f64; DOF], velocity_deg_s: &[f64; DOF]) -> Result<(), StopReason> {
        let horizon = self.config.collision_horizon_s;
        let predicted_deg: [f64; DOF] = std::array::from_fn(|i| at_deg[i] + velocity_deg_s[i] * horizon);
        let predicted = predicted_deg.map(f64::to_radians);
        let margin = self.config.collision_margin_mm;
        match self.checker.first_contact_with(&mut self.body, &predicted, &self.tests, margin, Engine::Thesis) {
            Some(contact) => Err(StopReason::Collision { parts: contact.parts.map(Label::new), predicted_deg }),
            None => Ok(()),
        }
    }

    fn outputs(&self, reference_deg: [f64; DOF], gripper_percent: f64, rate_deg_s: f64, digital: u16) -> Approved {
        let cal = &self.calibration;
        let mut out = OutputImage { digital, ..OutputImage::default() };
        for (i, &channel) in ao::JOINT_REFERENCES.iter().enumerate() {
            out.analog_counts[channel] = DA_RANGES[channel].count(cal.joints[i].master.volts(reference_deg[i]));
        }
        out.analog_counts[ao::GRIPPER] = DA_RANGES[ao::GRIPPER].count(cal.gripper.master.volts(gripper_percent));
        out.analog_counts[ao::ROTATION_RATE] = DA_RANGES[ao::ROTATION_RATE].count(cal.rotation_rate.volts(rate_deg_s));
        Approved { outputs: out, reference_deg }
    }
}
