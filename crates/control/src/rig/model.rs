//! The simulated Kraft cell: the slave's hydraulic joints under the analog PD servo (the MSC,
//! its valves and actuators in `servo.rs`),
//! the master arm, the KMC switch, the potentiometers seen through the 12-bit A/D board and the
//! loopback relay of the self-test. It steps on the rig's own clock; the Modbus service samples
//! and drives it between steps.

use std::net::SocketAddr;

use serde::Serialize;
use trajeto_kin::{DOF, Robot};

use super::servo::Actuator;
use super::{Fault, RigConfig};
use crate::calibration::Calibration;
use crate::io::map::{AD_RANGE, DA_RANGES, ai, ao, coil, di, loopback_source};
use crate::io::{ANALOG_INPUTS, ANALOG_OUTPUTS, InputImage, bit, with_bit};

/// The gripper opens or closes at this rate, %/s.
const GRIPPER_SPEED_PERCENT_S: f64 = 60.0;
/// The mechanical stops lie this far beyond each joint's software limits, deg.
const STOP_BEYOND_LIMITS_DEG: f64 = 3.0;

/// The cell's true state (no noise): what the tests and the rig's own registers report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RigState {
    /// Seconds on the rig's clock.
    pub time_s: f64,
    pub slave_deg: [f64; DOF],
    pub slave_speed_deg_s: [f64; DOF],
    pub gripper_percent: f64,
    pub rotation_deg: f64,
    pub master_deg: [f64; DOF],
    pub master_gripper_percent: f64,
    /// The digital outputs as last written (or dropped by the watchdog).
    pub coils: u16,
    pub da_counts: [u16; ANALOG_OUTPUTS],
    /// Hydraulic pressure is up: enabled, not cut at the master, loopback off.
    pub pressurised: bool,
    pub watchdog_tripped: bool,
    pub link_dropped: bool,
    /// The master's pressure-cut switch is pressed.
    pub master_cut: bool,
    /// Requests that reached the device so far.
    pub requests: u64,
    /// The connection that controls the outputs (its peer's address), if one does.
    pub controller: Option<SocketAddr>,
    /// Output writes refused (exception 6) because another master controlled the outputs.
    pub refused_writes: u64,
    /// Connections open now.
    pub connections: usize,
}

/// Something the rig did by itself, for its log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Happening {
    LinkDropped,
}

/// The cell's physics and I/O state.
#[derive(Debug, Clone)]
pub struct Model {
    config: RigConfig,
    min_deg: [f64; DOF],
    max_deg: [f64; DOF],
    max_speed_deg_s: [f64; DOF],
    time_s: f64,
    slave_deg: [f64; DOF],
    actuators: [Actuator; DOF],
    gripper_percent: f64,
    rotation_deg: f64,
    master_deg: [f64; DOF],
    master_target_deg: [f64; DOF],
    master_gripper_percent: f64,
    master_gripper_target: f64,
    /// The master's rotation knob, −1 … 1 of full rate.
    master_knob: f64,
    master_cut: bool,
    holding: [u16; ANALOG_OUTPUTS],
    coils: u16,
    /// The joint whose potentiometer is stuck, and the angle it reads (once it stuck).
    stuck: Option<(usize, f64)>,
    rng: u64,
    /// When the controller last wrote the outputs.
    last_feed_s: f64,
    watchdog_tripped: bool,
    link_dropped: bool,
    requests: u64,
}

impl Model {
    /// The cell at rest: slave and master at `config.start_deg`, pressure off, every coil off.
    pub fn new(robot: &Robot, config: RigConfig) -> Self {
        let joints = robot.joints();
        let start = config.start_deg;
        let idle = config.pots.rotation_rate.volts(0.0);
        let mut holding = [0; ANALOG_OUTPUTS];
        holding[ao::ROTATION_RATE] = DA_RANGES[ao::ROTATION_RATE].count(idle);
        Self {
            min_deg: std::array::from_fn(|i| joints[i].min_rad.to_degrees()),
            max_deg: std::array::from_fn(|i| joints[i].max_rad.to_degrees()),
            max_speed_deg_s: std::array::from_fn(|i| joints[i].max_speed_rad_s.to_degrees()),
            time_s: 0.0,
            slave_deg: start,
            actuators: [Actuator::at_rest(); DOF],
            gripper_percent: 50.0,
            rotation_deg: 0.0,
            master_deg: start,
            master_target_deg: start,
            master_gripper_percent: 50.0,
            master_gripper_target: 50.0,
            master_knob: 0.0,
            master_cut: false,
            holding,
            coils: 0,
            stuck: None,
            rng: config.seed | 1,
            last_feed_s: 0.0,
            watchdog_tripped: false,
            link_dropped: false,
            requests: 0,
            config,
        }
    }

    pub fn config(&self) -> &RigConfig {
        &self.config
    }

    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    fn pots(&self) -> &Calibration {
        &self.config.pots
    }

    /// True when the link has dropped (from the `link-drop-after` fault's time on).
    pub fn link_down(&self) -> bool {
        self.link_dropped
    }

    fn pressurised(&self) -> bool {
        bit(self.coils, coil::HYDRAULIC_PRESSURE) && !bit(self.coils, coil::LOOPBACK) && !self.master_cut
    }

    fn computer_drives(&self) -> bool {
        bit(self.coils, coil::KMC_COMPUTER) && !bit(self.coils, coil::LOOPBACK)
    }

    fn da_volts(&self, channel: usize) -> f64 {
        DA_RANGES[channel].volts(self.holding[channel])
    }

    /// Advances the cell by `dt_s` (at most a few milliseconds at a time). The watchdog is
    /// [`Model::trip_watchdog`]'s.
    pub fn step(&mut self, dt_s: f64) -> Option<Happening> {
        self.time_s += dt_s;
        let mut happening = None;
        if !self.link_dropped
            && let Some(after_s) = self.config.faults.iter().find_map(|f| match f {
                Fault::LinkDropAfter { after_s } => Some(*after_s),
                _ => None,
            })
            && self.time_s >= after_s
        {
            self.link_dropped = true;
            happening = Some(Happening::LinkDropped);
        }
        self.stick_pots();
        self.move_master(dt_s);
        self.move_slave(dt_s);
        happening
    }

    /// A potentiometer whose time to stick has come sticks where its joint is.
    fn stick_pots(&mut self) {
        if self.stuck.is_some() {
            return;
        }
        self.stuck = self.config.faults.iter().find_map(|f| match *f {
            Fault::StuckPot { joint, from_s } if self.time_s >= from_s => Some((joint - 1, self.slave_deg[joint - 1])),
            _ => None,
        });
    }

    fn move_master(&mut self, dt_s: f64) {
        let step = self.config.master_speed_deg_s * dt_s;
        for (q, target) in self.master_deg.iter_mut().zip(&self.master_target_deg) {
            *q += (target - *q).clamp(-step, step);
        }
        let step = GRIPPER_SPEED_PERCENT_S * dt_s;
        self.master_gripper_percent += (self.master_gripper_target - self.master_gripper_percent).clamp(-step, step);
    }

    fn move_slave(&mut self, dt_s: f64) {
        let pressurised = self.pressurised();
        let computer = self.computer_drives();
        let lag = (dt_s / self.config.valve_lag_s).min(1.0);
        for i in 0..DOF {
            // The MSC's reference: the master's angle, or the D/A volts in the master's place.
            let reference = if computer {
                self.pots().joints[i].master.value(self.da_volts(ao::JOINT_REFERENCES[i]))
            } else {
                self.master_deg[i]
            };
            let sensed = match self.stuck {
                Some((joint, deg)) if joint == i => deg,
                _ => self.slave_deg[i],
            };
            let wanted = self.config.servo_gain_per_s * (reference - sensed);
            if pressurised {
                let (servo, drift) = (&self.config.servo, self.config.drift_deg_s[i]);
                let rate = self.actuators[i].step(servo, wanted, self.max_speed_deg_s[i], lag, drift);
                let moved = self.slave_deg[i] + rate * dt_s;
                let (lo, hi) = (self.min_deg[i] - STOP_BEYOND_LIMITS_DEG, self.max_deg[i] + STOP_BEYOND_LIMITS_DEG);
                self.slave_deg[i] = moved.clamp(lo, hi);
            } else {
                // Without pressure the valves hold the joint where it is.
                self.actuators[i] = Actuator::at_rest();
            }
        }
        if pressurised {
            let gripper_target = if computer {
                self.pots().gripper.master.value(self.da_volts(ao::GRIPPER))
            } else {
                self.master_gripper_percent
            };
            let step = GRIPPER_SPEED_PERCENT_S * dt_s;
            self.gripper_percent =
                (self.gripper_percent + (gripper_target - self.gripper_percent).clamp(-step, step)).clamp(0.0, 100.0);
            let rate = if computer {
                self.pots().rotation_rate.value(self.da_volts(ao::ROTATION_RATE))
            } else {
                self.master_knob * self.pots().rotation_rate.at[1]
            };
            self.rotation_deg = wrap_deg(self.rotation_deg + rate * dt_s);
        }
    }

    /// A request reached the device.
    pub fn count_request(&mut self) {
        self.requests += 1;
    }

    /// The controller wrote the outputs: feeds the watchdog.
    pub fn feed_watchdog(&mut self) {
        self.last_feed_s = self.time_s;
        self.watchdog_tripped = false;
    }

    /// No output write for the watchdog time.
    pub fn watchdog_expired(&self) -> bool {
        (self.time_s - self.last_feed_s) * 1e3 > self.config.watchdog_ms as f64
    }

    /// As a real I/O module does: no output write for the watchdog time, every output off.
    /// True when it trips now.
    pub fn trip_watchdog(&mut self) -> bool {
        if self.watchdog_tripped || self.coils == 0 || !self.watchdog_expired() {
            return false;
        }
        self.coils = 0;
        self.watchdog_tripped = true;
        true
    }

    /// The A/D channels and digital inputs as the board converts them now.
    pub fn sample(&mut self) -> InputImage {
        let loopback = bit(self.coils, coil::LOOPBACK);
        let mut inputs = InputImage::default();
        for channel in 0..ANALOG_INPUTS {
            let volts = if loopback { self.da_volts(loopback_source(channel)) } else { self.pot_volts(channel) };
            inputs.analog_counts[channel] = self.convert(channel, volts);
        }
        inputs.digital = if loopback {
            self.coils
        } else {
            let mut lines = with_bit(0, di::PRESSURE_OK, self.pressurised());
            lines = with_bit(lines, di::KMC_COMPUTER, self.computer_drives());
            with_bit(lines, di::MASTER_PRESSURE_CUT, self.master_cut)
        };
        inputs
    }

    /// What the potentiometer wired to A/D `channel` puts out.
    fn pot_volts(&self, channel: usize) -> f64 {
        let pots = self.pots();
        if let Some(j) = ai::SLAVE_JOINTS.iter().position(|&c| c == channel) {
            let deg = match self.stuck {
                Some((joint, deg)) if joint == j => deg,
                _ => self.slave_deg[j],
            };
            return pots.joints[j].slave.volts(deg);
        }
        if let Some(j) = ai::MASTER_JOINTS.iter().position(|&c| c == channel) {
            return pots.joints[j].master.volts(self.master_deg[j]);
        }
        match channel {
            ai::SLAVE_GRIPPER => pots.gripper.slave.volts(self.gripper_percent),
            ai::SLAVE_ROTATION => pots.rotation.volts(self.rotation_deg),
            ai::MASTER_GRIPPER => pots.gripper.master.volts(self.master_gripper_percent),
            ai::MASTER_ROTATION => pots.rotation_rate.volts(self.master_knob * pots.rotation_rate.at[1]),
            _ => 0.0,
        }
    }

    /// 12-bit conversion with the board's noise and the injected faults.
    fn convert(&mut self, channel: usize, volts: f64) -> u16 {
        let mut noise = self.config.noise_lsb;
        for fault in &self.config.faults {
            match *fault {
                Fault::BrokenChannel { channel: c, from_s } if c == channel && self.time_s >= from_s => return 0,
                Fault::NoisyChannel { channel: c, from_s } if c == channel && self.time_s >= from_s => {
                    noise = super::fault::NOISY_LSB
                }
                _ => {}
            }
        }
        // Triangular noise of ±`noise` counts.
        let n = noise * (self.uniform() + self.uniform() - 1.0);
        let counts = (volts - AD_RANGE.bounds_v().0) / AD_RANGE.lsb_v() + n;
        AD_RANGE.count(AD_RANGE.bounds_v().0 + counts * AD_RANGE.lsb_v())
    }

    /// xorshift64*: a uniform number in [0, 1).
    fn uniform(&mut self) -> f64 {
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        (self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn holding(&self) -> &[u16; ANALOG_OUTPUTS] {
        &self.holding
    }

    pub fn set_holding(&mut self, channel: usize, count: u16) {
        self.holding[channel] = count;
    }

    pub fn coils(&self) -> u16 {
        self.coils
    }

    pub fn set_coils(&mut self, coils: u16) {
        self.coils = coils;
    }

    /// Moves the master arm towards `target_deg` (clamped to the joints' limits) at a hand's
    /// speed.
    pub fn set_master_target(&mut self, target_deg: [f64; DOF]) {
        self.master_target_deg = std::array::from_fn(|i| target_deg[i].clamp(self.min_deg[i], self.max_deg[i]));
    }

    pub fn master_target(&self) -> [f64; DOF] {
        self.master_target_deg
    }

    pub fn set_master_gripper(&mut self, percent: f64) {
        self.master_gripper_target = percent.clamp(0.0, 100.0);
    }

    pub fn master_gripper_target(&self) -> f64 {
        self.master_gripper_target
    }

    /// The rotation knob, −1 … 1 of full rate.
    pub fn set_master_knob(&mut self, fraction: f64) {
        self.master_knob = fraction.clamp(-1.0, 1.0);
    }

    pub fn master_knob(&self) -> f64 {
        self.master_knob
    }

    /// Presses or releases the master's pressure-cut switch.
    pub fn set_master_cut(&mut self, pressed: bool) {
        self.master_cut = pressed;
    }

    pub fn state(&self) -> RigState {
        RigState {
            time_s: self.time_s,
            slave_deg: self.slave_deg,
            slave_speed_deg_s: self.actuators.map(|a| a.speed_deg_s()),
            gripper_percent: self.gripper_percent,
            rotation_deg: self.rotation_deg,
            master_deg: self.master_deg,
            master_gripper_percent: self.master_gripper_percent,
            coils: self.coils,
            da_counts: self.holding,
            pressurised: self.pressurised(),
            watchdog_tripped: self.watchdog_tripped,
            link_dropped: self.link_dropped,
            master_cut: self.master_cut,
            requests: self.requests,
            controller: None,
            refused_writes: 0,
            connections: 0,
        }
    }
}

/// `deg` wrapped into [−180, 180).
fn wrap_deg(deg: f64) -> f64 {
    (deg + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        let robot = Robot::builtin("kraft").unwrap();
        Model::new(&robot, RigConfig::for_robot(&robot))
    }

    fn run(m: &mut Model, seconds: f64) {
        for _ in 0..(seconds * 1000.0) as usize {
            m.feed_watchdog();
            m.step(0.001);
        }
    }

    #[test]
    fn the_slave_follows_the_master_under_pressure_only() {
        let mut m = model();
        let start = m.state().slave_deg;
        let mut target = start;
        target[0] += 20.0;
        m.set_master_target(target);
        run(&mut m, 1.0);
        assert!((m.state().slave_deg[0] - start[0]).abs() < 0.5, "no pressure, no motion");
        m.set_coils(with_bit(0, coil::HYDRAULIC_PRESSURE, true));
        run(&mut m, 2.0);
        assert!((m.state().slave_deg[0] - target[0]).abs() < 1.0, "{:?}", m.state());
    }

    #[test]
    fn the_computer_drives_through_the_kmc() {
        let mut m = model();
        let pots = m.config().pots;
        let mut goal = m.state().slave_deg;
        goal[1] = 70.0;
        for (i, g) in goal.iter().enumerate() {
            m.set_holding(i, DA_RANGES[i].count(pots.joints[i].master.volts(*g)));
        }
        m.set_coils(with_bit(with_bit(0, coil::HYDRAULIC_PRESSURE, true), coil::KMC_COMPUTER, true));
        run(&mut m, 2.0);
        let s = m.state();
        assert!((s.slave_deg[1] - 70.0).abs() < 0.5, "{s:?}");
        let inputs = m.sample();
        assert!(bit(inputs.digital, di::KMC_COMPUTER) && bit(inputs.digital, di::PRESSURE_OK));
    }

    #[test]
    fn the_watchdog_drops_every_coil_and_the_slave_stays() {
        let mut m = model();
        m.set_coils(!(1 << coil::LOOPBACK));
        m.feed_watchdog();
        let tripped_ms: Vec<usize> = (1..=600).filter(|_| m.step(0.001).is_none() && m.trip_watchdog()).collect();
        assert!(matches!(tripped_ms[..], [500 | 501]), "once, at the 500 ms: {tripped_ms:?}");
        assert_eq!(m.state().coils, 0);
        assert!(!m.state().pressurised);
    }

    #[test]
    fn loopback_reads_the_outputs_back() {
        let mut m = model();
        m.set_coils(with_bit(0, coil::LOOPBACK, true) | 0b1000_0000_0001_0000);
        m.set_holding(7, 1000);
        let inputs = m.sample();
        assert!((i32::from(inputs.analog_counts[7]) - 1000).abs() <= 2);
        assert!((i32::from(inputs.analog_counts[15]) - 1000).abs() <= 2);
        assert_eq!(inputs.digital, m.state().coils);
        assert!(!m.state().pressurised, "the loopback disconnects the arm");
    }
}
