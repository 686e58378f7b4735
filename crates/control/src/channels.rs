//! Every A/D channel the supervisor reads — the slave's joints, its gripper and the gripper's
//! rotation, the master's joints, gripper and knob — is checked every cycle before anything uses
//! its reading:
//! - **range**: within its potentiometer's span and a margin (an open or shorted input is not);
//! - **jump**: a step no joint can make in one sample. The reading is held at its last good
//!   value for that cycle and judged by the next: one that stays at its new level jumped, one
//!   that scatters is noise, a lone spike is forgiven once a second;
//! - **noise**: the scatter of the readings about a constant-speed prediction, beyond what the
//!   servo's acceleration explains;
//! - **follows its command** (the slave's joints, gripper and rotation, see [`Follow`]).

use trajeto_kin::{DOF, Robot};

use crate::calibration::{Calibration, Line};
use crate::io::ANALOG_INPUTS;
use crate::io::map::{AD_RANGE, ai};
use crate::safety::SafetyConfig;
use crate::state::ChannelFault;

/// Cycles in a row in which every slave channel read cleanly before a mode may start (a noisy
/// channel shows within two or three).
const CHECKED_CYCLES: u32 = 5;
/// A channel that read badly is bad until it has read well for this long, s.
const HEALTHY_AFTER_S: f64 = 1.0;
/// Readings that must agree with a held-back one before it is a jump rather than noise.
const JUMP_CONFIRMATIONS: u8 = 2;
/// A lone spike is forgiven; two within this time are noise, s.
const SPIKE_WINDOW_S: f64 = 1.0;
/// A channel is noisy when this many of its last eight readings stray from the
/// prediction by more than the noise limit: one late sample (a loaded machine, a device that
/// answers with an older conversion) is not noise, a channel that keeps scattering is.
const NOISE_OUTLIERS: u32 = 4;
/// The speed the prediction uses is measured over at least this long, s (two readings a few
/// microseconds apart give a speed that is all noise).
const SPEED_BASELINE_S: f64 = 0.002;
/// A reference that moves less than this share of the follow check's least motion is still.
const STILL_SHARE: f64 = 0.5;
/// The model's offset is learnt with these time constants while the reference is still: quickly
/// while the servo settles, then slowly (a finer average), s.
const SETTLING_OFFSET_TIME_S: f64 = 0.1;
const OFFSET_TIME_S: f64 = 1.0;
/// The offset is learnt only while the joint moves below this share of its top speed (at the
/// valve's limit, its speed no longer tells the offset).
const UNSATURATED_SHARE: f64 = 0.8;
/// What the learnt offset may still be off by, as a share of the least motion: a window of
/// `w` seconds looks for `min_motion × (1 + gain × w × share)`, so that this error, which the
/// servo's gain turns into a speed, cannot add up to a false alarm over a long window.
const OFFSET_UNCERTAINTY_SHARE: f64 = 1.0 / 12.0;
/// A check window shorter than this is dominated by the servo's lag, s.
const SHORTEST_WINDOW_S: f64 = 0.04;
/// The follow check's recent samples, one per cycle.
const FINE: usize = 32;
/// Its longer history: one sample per [`COARSE_STEP_S`], [`COARSE`] of them.
const COARSE: usize = 40;
const COARSE_STEP_S: f64 = 0.05;

/// How one channel is read and judged.
#[derive(Debug, Clone, Copy)]
struct Spec {
    line: Line,
    /// Plausible volts.
    window_v: [f64; 2],
    /// Fastest the value can change, unit/s.
    max_rate: f64,
    /// The value wraps around at ± half of this (the gripper's rotation, 360°).
    period: Option<f64>,
    /// One A/D count in the value's unit.
    lsb: f64,
}

impl Spec {
    fn new(line: Line, lo: f64, hi: f64, margin: f64, max_rate: f64) -> Self {
        let (a, b) = (line.volts(lo - margin), line.volts(hi + margin));
        let lsb = AD_RANGE.lsb_v() / line.slope().abs();
        Self { line, window_v: [a.min(b), a.max(b)], max_rate, period: None, lsb }
    }
}

/// The channels' specs from the robot, the calibration and the safety limits.
fn specs(robot: &Robot, calibration: &Calibration, config: &SafetyConfig) -> [Spec; ANALOG_INPUTS] {
    let m = config.pot_range_margin_deg;
    let joint = |i: usize, line: Line| {
        let j = &robot.joints()[i];
        Spec::new(line, j.min_rad.to_degrees(), j.max_rad.to_degrees(), m, j.max_speed_rad_s.to_degrees())
    };
    let gripper_rate = config.gripper_speed_percent_s;
    // The rotation's potentiometer turns without end: its reading wraps at ±180°.
    let mut rotation = Spec::new(calibration.rotation, -180.0, 180.0, 0.0, config.rotation_speed_deg_s);
    rotation.window_v = [0.0, 10.0];
    rotation.period = Some(360.0);
    std::array::from_fn(|c| match c {
        c if c < DOF => joint(c, calibration.joints[c].slave),
        ai::SLAVE_GRIPPER => Spec::new(calibration.gripper.slave, 0.0, 100.0, m, gripper_rate),
        ai::SLAVE_ROTATION => rotation,
        ai::MASTER_GRIPPER => Spec::new(calibration.gripper.master, 0.0, 100.0, m, gripper_rate),
        ai::MASTER_ROTATION => {
            // A rate over the converter's whole span: any voltage is in range, and a hand
            // swings the spring-centred knob from end to end in a tenth of a second.
            let rate = calibration.rotation_rate;
            let swing = 20.0 * rate.at[1].abs();
            Spec { window_v: [f64::NEG_INFINITY, f64::INFINITY], ..Spec::new(rate, -90.0, 90.0, 0.0, swing) }
        }
        c => joint(c - 8, calibration.joints[c - 8].master),
    })
}

/// One channel's recent readings.
#[derive(Debug, Clone, Copy, Default)]
struct History {
    /// The last good value (unwrapped), its volts and time.
    good: Option<(f64, f64, f64)>,
    /// The speed between the two last good values, unit/s.
    speed: f64,
    /// Which of the last readings strayed from the prediction (bit 0 the newest).
    outliers: u8,
    /// A reading held back as a possible jump, and how many readings since agreed with it.
    pending: Option<(f64, u8)>,
    last_spike_s: Option<f64>,
    /// When the channel last read badly, and whether it is still bad: it has not read well for
    /// [`HEALTHY_AFTER_S`] since (a noisy channel has good readings between its bad ones).
    last_bad_s: Option<f64>,
    bad: bool,
}

/// The plausibility checks of every channel.
#[derive(Debug, Clone)]
pub(crate) struct ChannelMonitor {
    specs: [Spec; ANALOG_INPUTS],
    config: SafetyConfig,
    history: [History; ANALOG_INPUTS],
    /// Cycles in a row in which every slave channel read cleanly.
    clean_cycles: u32,
}

/// A cycle's verdict on the channels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Verdict {
    /// The volts the cycle goes on with: a held reading's last good one.
    pub volts: [f64; ANALOG_INPUTS],
    /// Each channel's value in its unit (unwrapped: the rotation counts whole turns).
    pub values: [f64; ANALOG_INPUTS],
    /// The first fault of each channel this cycle.
    pub faults: [Option<ChannelFault>; ANALOG_INPUTS],
}

impl ChannelMonitor {
    pub fn new(robot: &Robot, calibration: &Calibration, config: SafetyConfig) -> Self {
        let history = [History::default(); ANALOG_INPUTS];
        Self { specs: specs(robot, calibration, &config), config, history, clean_cycles: 0 }
    }

    /// Forgets every reading (new lines read the same volts as other values; the loopback's
    /// inputs are not the arm's).
    pub fn reset(&mut self) {
        self.history = [History::default(); ANALOG_INPUTS];
        self.clean_cycles = 0;
    }

    /// Every channel has a good reading, and the slave's have read cleanly for a few cycles.
    pub fn primed(&self) -> bool {
        self.clean_cycles >= CHECKED_CYCLES && self.history.iter().all(|h| h.good.is_some())
    }

    /// The channels that read badly now, as bits.
    pub fn faulty(&self) -> u16 {
        self.history.iter().enumerate().fold(0, |w, (c, h)| if h.bad { w | 1 << c } else { w })
    }

    /// Judges one sample taken at `time_s`, somewhere within the `read_s` the read took (the
    /// device sampled it at a moment the loop does not know).
    pub fn check(&mut self, volts: &[f64; ANALOG_INPUTS], time_s: f64, read_s: f64) -> Verdict {
        let mut verdict = Verdict { volts: *volts, values: [0.0; ANALOG_INPUTS], faults: [None; ANALOG_INPUTS] };
        for (c, &v) in volts.iter().enumerate() {
            let (spec, config) = (self.specs[c], self.config);
            let h = &mut self.history[c];
            let fault = judge(&spec, &config, h, v, Timing { time_s, read_s });
            if fault.is_some() {
                h.last_bad_s = Some(time_s);
            }
            h.bad = h.last_bad_s.is_some_and(|t| time_s - t < HEALTHY_AFTER_S);
            if let Some((value, good_volts, _)) = h.good {
                verdict.values[c] = value;
                verdict.volts[c] = good_volts;
            }
            verdict.faults[c] = fault;
        }
        let slave = &verdict.faults[..ai::MASTER_JOINTS[0]];
        let clean =
            slave.iter().all(Option::is_none) && self.history[..slave.len()].iter().all(|h| h.pending.is_none());
        self.clean_cycles = if clean { self.clean_cycles.saturating_add(1) } else { 0 };
        verdict
    }
}

/// When a sample was taken: at the cycle's start `time_s`, give or take the read's `read_s`.
#[derive(Debug, Clone, Copy)]
struct Timing {
    time_s: f64,
    read_s: f64,
}

/// One channel's reading: its fault, if any; `h` keeps the last good value.
fn judge(spec: &Spec, config: &SafetyConfig, h: &mut History, volts: f64, timing: Timing) -> Option<ChannelFault> {
    let Timing { time_s, read_s } = timing;
    let [lo, hi] = spec.window_v;
    if !(lo..=hi).contains(&volts) {
        return Some(ChannelFault::OutOfRange { volts });
    }
    let raw = spec.line.value(volts);
    let Some((last, _, last_s)) = h.good else {
        h.good = Some((raw, volts, time_s));
        return None;
    };
    let value = match spec.period {
        Some(p) => last + (raw - last + p / 2.0).rem_euclid(p) - p / 2.0,
        None => raw,
    };
    let dt_s = (time_s - last_s).max(1e-6);
    let max_rate = spec.max_rate;
    // A step beyond twice the top speed and a margin: hold it back and judge it by the next.
    let allowed = 2.0 * max_rate * dt_s + config.pot_jump_deg;
    let far = (value - last).abs() > allowed;
    if let Some((held, agreed)) = h.pending.take() {
        if far {
            // Readings after a jump agree but for the motion and the converter's noise.
            let agree = 2.0 * max_rate * dt_s + config.pot_noise_lsb * spec.lsb;
            if (value - held).abs() > agree {
                return Some(ChannelFault::Noise { scatter: (value - held).abs() });
            }
            if agreed + 1 < JUMP_CONFIRMATIONS {
                h.pending = Some((value, agreed + 1));
                return None;
            }
            return Some(ChannelFault::Jump { by: value - last });
        }
        let again = h.last_spike_s.is_some_and(|s| time_s - s < SPIKE_WINDOW_S);
        h.last_spike_s = Some(time_s);
        if again {
            return Some(ChannelFault::Noise { scatter: (held - last).abs() });
        }
    } else if far {
        h.pending = Some((value, 0));
        return None;
    }
    // The scatter about a constant-speed prediction, less what the servo's acceleration
    // (its top speed within its valve lag) and the uncertain moments of the two samples
    // (each within its read) can explain.
    let acceleration = max_rate / config.valve_lag_s;
    let explained = 0.5 * acceleration * dt_s * dt_s + 2.0 * h.speed.abs() * read_s;
    let residual = ((value - last - h.speed * dt_s).abs() - explained).max(0.0);
    let strays = residual > config.pot_noise_lsb * spec.lsb;
    h.outliers = (h.outliers << 1) | u8::from(strays);
    if strays && h.outliers.count_ones() >= NOISE_OUTLIERS {
        return Some(ChannelFault::Noise { scatter: residual });
    }
    if dt_s >= SPEED_BASELINE_S {
        h.speed = ((value - last) / dt_s).clamp(-max_rate, max_rate);
    }
    h.good = Some((value, volts, time_s));
    None
}

/// What the servo of a slave channel was told during the last cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Demand {
    /// Pressure off: the valves hold the joint.
    None,
    /// A position reference (a joint's angle, the gripper's opening), in the channel's unit.
    Position(f64),
    /// A rate (the gripper's rotation), unit/s.
    Rate(f64),
}

/// The follow check of one slave channel: a model of its hydraulic servo — the MSC's
/// proportional valve command `gain × (reference − reading − offset)`, limited to the top speed
/// and lagged by the valve — predicts how far the reading should move. A reading that moves
/// less than [`SafetyConfig::follow_ratio`] of that prediction, or against it, once the
/// prediction exceeds [`SafetyConfig::follow_min_motion_deg`] (more over longer windows, see
/// [`OFFSET_UNCERTAINTY_SHARE`]) over any window of the last two seconds, does not follow its
/// command: a stuck potentiometer is found while its joint has run
/// less than that far, long before a following error builds up (the servo, which reads the same
/// potentiometer, drives the joint on).
///
/// The offset (what the calibration leaves between the reference's and the reading's lines)
/// is learnt while the reference is still under pressure; the check is armed once it has been
/// still for [`SafetyConfig::settle_s`] after the pressure came on (the modes hold the arm
/// that long), and disarmed while the pressure is off.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Follow {
    gain_per_s: f64,
    max_rate: f64,
    min_motion: f64,
    /// Modelled speed, unit/s, and the motion it adds up to.
    speed: f64,
    expected: f64,
    offset: f64,
    /// The reference where it last came to rest, and since when; the reading likewise.
    still_at: Option<(f64, f64)>,
    reading_still_at: Option<(f64, f64)>,
    armed: bool,
    fine: [(f64, f64, f64); FINE],
    coarse: [(f64, f64, f64); COARSE],
    samples: usize,
    coarse_samples: usize,
}

impl Follow {
    pub fn new(gain_per_s: f64, max_rate: f64, min_motion: f64) -> Self {
        Self {
            gain_per_s,
            max_rate,
            min_motion,
            speed: 0.0,
            expected: 0.0,
            offset: 0.0,
            still_at: None,
            reading_still_at: None,
            armed: false,
            fine: [(0.0, 0.0, f64::NEG_INFINITY); FINE],
            coarse: [(0.0, 0.0, f64::NEG_INFINITY); COARSE],
            samples: 0,
            coarse_samples: 0,
        }
    }

    /// The check is armed (the servo settled under pressure).
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// One cycle: `previous` and `value` the reading at the start and the end of the cycle,
    /// `demand` what the servo was told in between.
    pub fn update(
        &mut self,
        config: &SafetyConfig,
        demand: Demand,
        previous: f64,
        value: f64,
        time_s: f64,
        dt_s: f64,
    ) -> Option<ChannelFault> {
        let lag = 1.0 - (-dt_s / config.valve_lag_s).exp();
        let speed_before = self.speed;
        match demand {
            Demand::None => {
                self.speed = 0.0;
                self.still_at = None;
                self.reading_still_at = None;
                self.armed = false;
            }
            Demand::Position(reference) => {
                let still_s = still_for(&mut self.still_at, reference, STILL_SHARE * self.min_motion, time_s);
                let reading_still_s =
                    still_for(&mut self.reading_still_at, value, STILL_SHARE * self.min_motion, time_s);
                // The offset follows what the reading's speed says of it: a faster reading than
                // modelled means a smaller offset. Learnt quickly while the servo settles, then
                // slowly (a finer average, and a stuck reading hides a runaway only slowly), and
                // only while the joint is not at its top speed.
                // The error over the cycle, as the servo saw it: between the readings at its ends
                // (the servo closes it as the joint moves).
                let error = reference - (previous + value) / 2.0 - self.offset;
                let command = self.gain_per_s * error;
                let read_speed = (value - previous) / dt_s;
                if read_speed.abs() < UNSATURATED_SHARE * self.max_rate {
                    let time_s = if self.armed { OFFSET_TIME_S } else { SETTLING_OFFSET_TIME_S };
                    let weight = (dt_s / time_s).min(1.0);
                    self.offset += weight * (self.speed - read_speed) / self.gain_per_s;
                }
                // Armed once the reference has been still for the settling time and the learnt
                // offset explains the reading (the model predicts no motion).
                let explained = (reference - value - self.offset).abs() < STILL_SHARE * self.min_motion;
                if !self.armed && still_s >= config.settle_s && reading_still_s >= config.settle_s / 2.0 && explained {
                    // What the model predicted while it learnt is no measure of the sensor.
                    self.armed = true;
                    self.forget();
                }
                self.speed += (command.clamp(-self.max_rate, self.max_rate) - self.speed) * lag;
            }
            Demand::Rate(rate) => {
                self.speed = rate.clamp(-self.max_rate, self.max_rate);
                self.armed = true;
            }
        }
        self.expected += self.step(demand, speed_before, previous, dt_s);
        self.remember(value, time_s);
        if !self.armed {
            return None;
        }
        let slack_per_s = self.gain_per_s * OFFSET_UNCERTAINTY_SHARE;
        self.windows().find_map(|(expected, moved, window_s)| {
            let short = expected.abs() < self.min_motion * (1.0 + slack_per_s * window_s);
            (!short && moved * expected.signum() < config.follow_ratio * expected.abs())
                .then_some(ChannelFault::NotFollowing { expected, moved })
        })
    }

    /// The motion the model expects over the cycle: at the mean of its speeds at the cycle's
    /// ends — but over a long cycle (the loop held up) a position servo closes its error and
    /// stops, so never past the reference it had (the error at the cycle's start).
    fn step(&self, demand: Demand, speed_before: f64, previous: f64, dt_s: f64) -> f64 {
        let step = (speed_before + self.speed) / 2.0 * dt_s;
        match demand {
            Demand::Position(reference) => {
                let room = reference - previous - self.offset;
                match step * room > 0.0 {
                    true => step.signum() * step.abs().min(room.abs()),
                    false => step,
                }
            }
            Demand::None | Demand::Rate(_) => step,
        }
    }

    fn forget(&mut self) {
        self.fine = [(0.0, 0.0, f64::NEG_INFINITY); FINE];
        self.coarse = [(0.0, 0.0, f64::NEG_INFINITY); COARSE];
    }

    fn remember(&mut self, value: f64, time_s: f64) {
        self.fine[self.samples % FINE] = (self.expected, value, time_s);
        self.samples += 1;
        let last_coarse = self.coarse[(self.coarse_samples + COARSE - 1) % COARSE].2;
        if time_s - last_coarse >= COARSE_STEP_S {
            self.coarse[self.coarse_samples % COARSE] = (self.expected, value, time_s);
            self.coarse_samples += 1;
        }
    }

    /// The expected and the read motion over windows of about 2, 4, 8, 16 and 31 cycles and
    /// 0.1, 0.2, 0.4, 0.8 and 1.95 s back, each long enough for the servo's lag.
    fn windows(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        let (now_expected, now_value, now_s) = self.fine[(self.samples + FINE - 1) % FINE];
        let fine = [2, 4, 8, 16, FINE - 1].map(|back| self.fine[(self.samples + FINE - 1 - back) % FINE]);
        let coarse =
            [2, 4, 8, 16, COARSE - 1].map(|back| self.coarse[(self.coarse_samples + COARSE - 1 - back) % COARSE]);
        fine.into_iter()
            .chain(coarse)
            .filter(move |&(_, _, t)| now_s - t >= SHORTEST_WINDOW_S && t.is_finite())
            .map(move |(expected, value, t)| (now_expected - expected, now_value - value, now_s - t))
    }
}

/// How long `value` has stayed within `band` of where it came to rest (`anchor`, moved along).
fn still_for(anchor: &mut Option<(f64, f64)>, value: f64, band: f64, time_s: f64) -> f64 {
    if anchor.is_none_or(|(at, _)| (value - at).abs() > band) {
        *anchor = Some((value, time_s));
    }
    anchor.map_or(0.0, |(_, since)| time_s - since)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kraft() -> Robot {
        Robot::builtin("kraft").unwrap_or_else(|e| panic!("{e}"))
    }

    fn monitor() -> (ChannelMonitor, Calibration) {
        let robot = kraft();
        let calibration = Calibration::nominal(&robot);
        (ChannelMonitor::new(&robot, &calibration, SafetyConfig::default()), calibration)
    }

    /// Volts of every channel with joint 2 at `q1_deg` and the rest at home, plus `noise`.
    fn volts(calibration: &Calibration, q1_deg: f64) -> [f64; ANALOG_INPUTS] {
        let home = kraft().home().map(f64::to_degrees);
        std::array::from_fn(|c| match c {
            1 => calibration.joints[1].slave.volts(q1_deg),
            c if c < DOF => calibration.joints[c].slave.volts(home[c]),
            6 | 14 => calibration.gripper.slave.volts(50.0),
            7 => calibration.rotation.volts(0.0),
            15 => 0.0,
            c => calibration.joints[c - 8].master.volts(home[c - 8]),
        })
    }

    #[test]
    fn a_jump_that_stays_is_a_jump_and_one_that_scatters_is_noise() {
        let (mut m, cal) = monitor();
        for k in 0..10 {
            assert!(m.check(&volts(&cal, 60.0), 0.01 * k as f64, 0.0).faults.iter().all(Option::is_none));
        }
        // Jumps by 30° and stays: held for two cycles, then a jump.
        for t in [0.10, 0.11] {
            let held = m.check(&volts(&cal, 90.0), t, 0.0);
            assert!(held.faults[1].is_none());
            assert!((held.values[1] - 60.0).abs() < 1e-9, "the jump is held back: {}", held.values[1]);
        }
        let judged = m.check(&volts(&cal, 90.0), 0.12, 0.0);
        assert!(matches!(judged.faults[1], Some(ChannelFault::Jump { by }) if (by - 30.0).abs() < 1e-6));

        let (mut m, cal) = monitor();
        for k in 0..10 {
            m.check(&volts(&cal, 60.0), 0.01 * k as f64, 0.0);
        }
        m.check(&volts(&cal, 90.0), 0.10, 0.0);
        let judged = m.check(&volts(&cal, 30.0), 0.11, 0.0);
        assert!(matches!(judged.faults[1], Some(ChannelFault::Noise { .. })), "{:?}", judged.faults[1]);
    }

    #[test]
    fn a_lone_spike_is_forgiven_two_are_noise_and_small_scatter_is_noise_too() {
        let (mut m, cal) = monitor();
        let mut t = 0.0;
        let mut step = |m: &mut ChannelMonitor, q: f64| {
            t += 0.01;
            m.check(&volts(&cal, q), t, 0.0).faults[1]
        };
        for _ in 0..10 {
            step(&mut m, 60.0);
        }
        assert_eq!(step(&mut m, 95.0), None);
        assert_eq!(step(&mut m, 60.0), None, "one spike is forgiven");
        assert_eq!(step(&mut m, 60.0), None);
        assert_eq!(step(&mut m, 95.0), None);
        assert!(matches!(step(&mut m, 60.0), Some(ChannelFault::Noise { .. })), "a second spike within a second");
        // One late reading that catches up by 2° is not noise.
        let (mut m, _) = monitor();
        let late = (0..20).find_map(|k| step(&mut m, if k < 10 { 60.0 } else { 62.0 }));
        assert_eq!(late, None);
        // Scatter of ±2° every sample, below the jump allowance: noise.
        let (mut m, _) = monitor();
        let found = (0..20).find_map(|k| step(&mut m, 60.0 + if k % 2 == 0 { 2.0 } else { -2.0 }));
        assert!(matches!(found, Some(ChannelFault::Noise { .. })), "{found:?}");
    }

    #[test]
    fn an_open_input_is_out_of_range() {
        let (mut m, cal) = monitor();
        let mut v = volts(&cal, 60.0);
        v[6] = -10.0;
        let verdict = m.check(&v, 0.0, 0.0);
        assert!(matches!(verdict.faults[6], Some(ChannelFault::OutOfRange { volts }) if volts == -10.0));
        assert_eq!(m.faulty(), 1 << 6);
    }

    /// How far the joint ran past its reading, and the fault found.
    fn follow_run(stuck_after_s: Option<f64>) -> (f64, Option<ChannelFault>) {
        follow_run_with_gap(stuck_after_s, None)
    }

    /// As [`follow_run`], with the supervisor held up for `gap` = (from, for how long) s: no
    /// sample is judged and no reference written meanwhile (the rig's servo holds the last one),
    /// and the next sample spans the whole gap. As the controller does, each sample is judged
    /// against the reference written after the one before, then the next is written.
    fn follow_run_with_gap(stuck_after_s: Option<f64>, gap: Option<(f64, f64)>) -> (f64, Option<ChannelFault>) {
        // A joint under a proportional servo (the rig's model), its reference ramping at
        // 20°/s after a second at rest; its reading sticks at `stuck_after_s` if given.
        let config = SafetyConfig::default();
        let mut follow = Follow::new(config.servo_gain_per_s, 45.0, config.follow_min_motion_deg);
        let (mut x, mut speed, dt) = (10.0_f64, 0.0, 0.01);
        let (mut reading, mut reference) = (x, 10.0);
        let (mut judged, mut judged_s) = (reading, 0.0);
        for k in 1..400 {
            let t = k as f64 * dt;
            let previous = reading;
            let sensed = if stuck_after_s.is_some_and(|s| t > s) { previous } else { x };
            let wanted = (15.0 * (reference - sensed)).clamp(-45.0, 45.0);
            speed += (wanted - speed) * (dt / 0.03_f64).min(1.0);
            x += speed * dt;
            reading = if stuck_after_s.is_some_and(|s| t > s) { previous } else { x };
            if gap.is_some_and(|(from, length)| t >= from && t < from + length) {
                continue;
            }
            let since_s = t - judged_s;
            if let Some(fault) = follow.update(&config, Demand::Position(reference), judged, reading, t, since_s) {
                return (x - reading, Some(fault));
            }
            (judged, judged_s) = (reading, t);
            reference = if t < 1.0 { 10.0 } else { 10.0 + 20.0 * (t - 1.0).min(2.0) };
        }
        (x - reading, None)
    }

    #[test]
    fn a_reading_that_follows_its_servo_passes_and_a_stuck_one_is_found_within_a_degree_or_two() {
        assert_eq!(follow_run(None).1, None);
        for stuck_s in [0.5, 1.2, 1.9, 2.95] {
            let (ran_deg, fault) = follow_run(Some(stuck_s));
            assert!(matches!(fault, Some(ChannelFault::NotFollowing { .. })), "stuck at {stuck_s} s: {fault:?}");
            assert!(ran_deg.abs() < 2.0, "stuck at {stuck_s} s: the joint ran {ran_deg:.2}° past its reading");
        }
        // Stuck at rest, the servo sees no error: the joint stays, nothing to find.
        let (ran_deg, fault) = follow_run(Some(3.5));
        assert!(fault.is_none() && ran_deg.abs() < 0.1, "{ran_deg} {fault:?}");
    }

    #[test]
    fn a_supervisor_held_up_mid_motion_is_no_fault_and_a_stuck_reading_is_still_found_across_it() {
        // Held up 0.3 s (measured: a 292 ms period of a test's loop beside three test builds):
        // meanwhile the servo closes its error on the last reference and stops, which the next
        // sample shows — not the motion the model had at the gap's start.
        for (from_s, length_s) in [(1.5, 0.3), (2.0, 0.12), (1.2, 0.5)] {
            let (_, fault) = follow_run_with_gap(None, Some((from_s, length_s)));
            assert_eq!(fault, None, "held up {length_s} s at {from_s} s");
        }
        // A reading stuck just before the gap: the servo, which reads it too, drives the joint
        // on through the gap, which nothing sees; the first samples after it find it (the joint
        // at its top speed, 45°/s, through the gap and at most 0.1 s more).
        let (ran_deg, fault) = follow_run_with_gap(Some(1.45), Some((1.5, 0.3)));
        assert!(matches!(fault, Some(ChannelFault::NotFollowing { .. })), "{fault:?}");
        assert!(ran_deg.abs() < 45.0 * (0.3 + 0.1), "the joint ran {ran_deg:.2}° past its reading");
    }
}
