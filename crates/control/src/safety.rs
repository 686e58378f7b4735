//! The safety layer: every mode's demand passes through it on its way to the outputs, and it
//! alone can make the [`Approved`] outputs the controller writes — the type has no other
//! constructor, so no mode can bypass it.
//!
//! It checks every sample (the link, the sample's age, the master's pressure-cut switch, the
//! potentiometers' plausibility, the joints against their limits, the following error, the lock
//! holder's heartbeat) and every demand (joint limits, joint and Cartesian speeds, a collision
//! guard that predicts the next step), and turns any failure into a stop:
//! - a **protective stop** cuts the hydraulic pressure and holds the references where the arm
//!   was; it lasts until acknowledged;
//! - an **emergency stop** drops every output line (pressure, KMC, all) and latches until reset.

use serde::{Deserialize, Serialize};
use trajeto_kin::{DOF, JointVector, Robot};
use trajeto_scene::{Checker, CollisionTest, Engine, PosedBody};

use crate::calibration::Calibration;
use crate::io::map::{DA_RANGES, ai, ao, coil, di};
use crate::io::{ANALOG_INPUTS, InputImage, LinkFault, OutputImage, bit};
use crate::state::{EstopSource, Mode, StopEvent, StopReason};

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
    /// A read that took longer than this gives a stale sample, ms. Default 120 (a read is two
    /// requests, each within the board's 50 ms timeout).
    pub max_sample_age_ms: f64,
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
            max_sample_age_ms: 120.0,
        }
    }
}

impl SafetyConfig {
    pub fn validate(&self) -> Result<(), crate::ControlError> {
        let checks: [(&'static str, f64, f64, f64); 9] = [
            ("the speed fraction", self.speed_fraction, 0.0, 1.0),
            ("the top TCP speed", self.max_tcp_speed_mm_s, 0.0, 5000.0),
            ("the limit margin", self.limit_margin_deg, 0.0, 30.0),
            ("the following error", self.following_error_deg, 0.0, 90.0),
            ("the collision margin", self.collision_margin_mm, 0.0, 1000.0),
            ("the collision horizon", self.collision_horizon_s, 0.0, 5.0),
            ("the potentiometer range margin", self.pot_range_margin_deg, 0.0, 90.0),
            ("the potentiometer jump", self.pot_jump_deg, 0.0, 90.0),
            ("the sample age", self.max_sample_age_ms, 0.0, 10_000.0),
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
    pub fn new(inputs: &InputImage, calibration: &Calibration) -> Self {
        let volts = inputs.analog_counts.map(|c| crate::io::map::AD_RANGE.volts(c));
        Self {
            slave_deg: std::array::from_fn(|i| calibration.joints[i].slave.value(volts[ai::SLAVE_JOINTS[i]])),
            master_deg: std::array::from_fn(|i| calibration.joints[i].master.value(volts[ai::MASTER_JOINTS[i]])),
            gripper_percent: calibration.gripper.slave.value(volts[ai::SLAVE_GRIPPER]),
            master_gripper_percent: calibration.gripper.master.value(volts[ai::MASTER_GRIPPER]),
            rotation_deg: calibration.rotation.value(volts[ai::SLAVE_ROTATION]),
            master_rate_deg_s: calibration.rotation_rate.value(volts[ai::MASTER_ROTATION]),
            volts,
            digital: inputs.digital,
        }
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
    pub time_s: f64,
    /// Since the previous cycle, s.
    pub dt_s: f64,
    /// How long the read took, ms.
    pub read_ms: f64,
    pub mode: Mode,
    /// The lock holder's heartbeat age, ms, if the heartbeat lapsed.
    pub heartbeat_lapsed_ms: Option<f64>,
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
    /// Plausible volts of each slave and master joint potentiometer: `[lo, hi]`.
    slave_windows: [[f64; 2]; DOF],
    master_windows: [[f64; 2]; DOF],
    /// The last plausible sample and its time.
    previous: Option<(Measured, f64)>,
    /// The last references sent while the computer drove.
    computer_reference: Option<[f64; DOF]>,
    /// While the master drives: where the slave can be by now, following the master at its
    /// top speeds (the MSC saturates when the master moves faster).
    master_model: Option<[f64; DOF]>,
    stop: Option<StopEvent>,
    /// Where the references stay during a stop.
    held_deg: [f64; DOF],
    held_gripper: f64,
}

fn window(line: &crate::calibration::Line, lo_deg: f64, hi_deg: f64) -> [f64; 2] {
    let (a, b) = (line.volts(lo_deg), line.volts(hi_deg));
    [a.min(b), a.max(b)]
}

impl SafetyLayer {
    /// `checker` is the robot in its cell (the collision guard tests it with the cell's
    /// automatic tests, `tests`).
    pub fn new(config: SafetyConfig, calibration: Calibration, checker: Checker, tests: Vec<CollisionTest>) -> Self {
        let robot = checker.robot().clone();
        let mut layer = Self {
            config,
            robot,
            calibration,
            checker,
            body: PosedBody::new(),
            tests,
            slave_windows: [[0.0; 2]; DOF],
            master_windows: [[0.0; 2]; DOF],
            previous: None,
            computer_reference: None,
            master_model: None,
            stop: None,
            held_deg: [0.0; DOF],
            held_gripper: 50.0,
        };
        layer.set_calibration(calibration);
        layer
    }

    pub fn set_calibration(&mut self, calibration: Calibration) {
        let m = self.config.pot_range_margin_deg;
        for (i, joint) in self.robot.joints().iter().enumerate() {
            let (lo, hi) = (joint.min_rad.to_degrees() - m, joint.max_rad.to_degrees() + m);
            self.slave_windows[i] = window(&calibration.joints[i].slave, lo, hi);
            self.master_windows[i] = window(&calibration.joints[i].master, lo, hi);
        }
        self.calibration = calibration;
        // New lines read the same volts as other angles: no jump to compare against.
        self.previous = None;
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn calibration(&self) -> &Calibration {
        &self.calibration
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
            self.held_gripper = self.previous.map_or(self.held_gripper, |(m, _)| m.gripper_percent);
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

    /// Checks one cycle's sample: `Err` for a failed read. A stop reason when the arm must
    /// stop.
    pub fn check_sample(&mut self, sample: Result<&Measured, LinkFault>, facts: &CycleFacts) -> Option<StopReason> {
        let m = match sample {
            Err(fault) => return Some(StopReason::LinkLost { fault }),
            Ok(m) => m,
        };
        if facts.read_ms > self.config.max_sample_age_ms {
            return Some(StopReason::StaleSample { age_ms: facts.read_ms });
        }
        if facts.mode == Mode::SelfTest || bit(m.digital, di::LOOPBACK_ENGAGED) {
            // The inputs are the loopback's, not the arm's (which the relay disconnects and
            // depressurises): nothing to judge, and no previous sample to compare the next real
            // one with.
            self.previous = None;
            return None;
        }
        if bit(m.digital, di::MASTER_PRESSURE_CUT) {
            return Some(StopReason::EmergencyStop { from: EstopSource::MasterSwitch });
        }
        let reason = self.plausibility(m, facts).or_else(|| self.following(m, facts.mode));
        if reason.is_none() {
            self.previous = Some((*m, facts.time_s));
        }
        if let Some(age_ms) = facts.heartbeat_lapsed_ms.filter(|_| facts.mode.computer_drives()) {
            return reason.or(Some(StopReason::HeartbeatLost { age_ms }));
        }
        reason
    }

    fn plausibility(&self, m: &Measured, facts: &CycleFacts) -> Option<StopReason> {
        let master_matters = facts.mode == Mode::MasterSlave;
        for i in 0..DOF {
            let checks = [
                (ai::SLAVE_JOINTS[i], self.slave_windows[i], true),
                (ai::MASTER_JOINTS[i], self.master_windows[i], master_matters),
            ];
            for (channel, [lo, hi], matters) in checks {
                let volts = m.volts[channel];
                if matters && !(lo..=hi).contains(&volts) {
                    return Some(StopReason::PotOutOfRange { channel, volts });
                }
            }
        }
        if let Some((before, t0)) = &self.previous {
            let interval_s = (facts.time_s - t0).max(facts.dt_s);
            for (i, joint) in self.robot.joints().iter().enumerate() {
                let allowed = 2.0 * joint.max_speed_rad_s.to_degrees() * interval_s + self.config.pot_jump_deg;
                let pairs = [
                    (ai::SLAVE_JOINTS[i], m.slave_deg[i] - before.slave_deg[i], true),
                    (ai::MASTER_JOINTS[i], m.master_deg[i] - before.master_deg[i], master_matters),
                ];
                for (channel, jump, matters) in pairs {
                    if matters && jump.abs() > allowed {
                        return Some(StopReason::PotJump { channel, jump_deg: jump.abs() });
                    }
                }
            }
        }
        for (i, joint) in self.robot.joints().iter().enumerate() {
            let q = m.slave_deg[i];
            let margin = self.config.limit_margin_deg;
            if q < joint.min_rad.to_degrees() - margin || q > joint.max_rad.to_degrees() + margin {
                return Some(StopReason::JointOutOfLimits { joint: i + 1, value_deg: q });
            }
        }
        None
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
                Ok(self.outputs(m.slave_deg, m.gripper_percent, 0.0, computer))
            }
            Drive::Master => {
                let velocity = self.previous_velocity(m, dt_s);
                self.guard(&m.slave_deg, &velocity)?;
                self.computer_reference = None;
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
                Ok(self.outputs(reference, gripper_percent.clamp(0.0, 100.0), rate, pressure | computer))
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
        if self.checker.any_contact_with(&mut self.body, &predicted, &self.tests, margin, Engine::Thesis) {
            return Err(StopReason::Collision { predicted_deg });
        }
        Ok(())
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
