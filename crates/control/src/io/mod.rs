//! The I/O boundary: an [`IoBoard`] reads the A/D converters and digital inputs into an
//! [`InputImage`] and writes an [`OutputImage`] to the D/A converters and digital outputs, once
//! each per control cycle (read → update → write, as ros2_control's hardware interfaces).
//!
//! Two boards: [`MemoryBoard`], in-process, for unit tests; [`ModbusBoard`], a Modbus TCP
//! client on a thread of its own with timeouts and reconnect, for the virtual rig and real
//! remote I/O modules alike (its module doc says how a cycle's wait on it stays bounded). [`map`] is the register map and the channel assignment they share.

pub mod map;
mod memory;
mod modbus;

use serde::Serialize;

pub use memory::{MemoryBoard, MemoryIo};
pub use modbus::{ModbusBoard, ModbusOptions, parse_modbus_url};

/// Largest count of the 12-bit converters.
pub const MAX_COUNT: u16 = 4095;

/// Counts per full scale (LSB = span / 4096).
const LEVELS: f64 = 4096.0;

/// Analog inputs (A/D channels, single-ended).
pub const ANALOG_INPUTS: usize = 16;
/// Analog outputs (D/A channels).
pub const ANALOG_OUTPUTS: usize = 8;
/// Digital input lines.
pub const DIGITAL_INPUTS: usize = 16;
/// Digital output lines.
pub const DIGITAL_OUTPUTS: usize = 16;

/// A converter's voltage range (Table XII.2: the D/A board's selectable ranges). Counts are
/// offset binary: count 0 is the low end, each count one LSB = span / 4096 above it, so the
/// top count is one LSB short of the high end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Range {
    /// ±10 V.
    Bipolar10V,
    /// ±5 V.
    Bipolar5V,
    /// ±2.5 V.
    Bipolar2_5V,
    /// 0 to 10 V.
    Unipolar10V,
    /// 0 to 5 V.
    Unipolar5V,
}

impl Range {
    /// Low and high ends, V.
    pub fn bounds_v(self) -> (f64, f64) {
        match self {
            Range::Bipolar10V => (-10.0, 10.0),
            Range::Bipolar5V => (-5.0, 5.0),
            Range::Bipolar2_5V => (-2.5, 2.5),
            Range::Unipolar10V => (0.0, 10.0),
            Range::Unipolar5V => (0.0, 5.0),
        }
    }

    /// One count, V.
    pub fn lsb_v(self) -> f64 {
        let (lo, hi) = self.bounds_v();
        (hi - lo) / LEVELS
    }

    /// The voltage of `count` (counts above [`MAX_COUNT`] read as the top count).
    pub fn volts(self, count: u16) -> f64 {
        self.bounds_v().0 + f64::from(count.min(MAX_COUNT)) * self.lsb_v()
    }

    /// The nearest count to `volts`, clamped to the range; NaN gives count 0 (the low end,
    /// which is 0 V or the negative rail, never a drive towards the positive end).
    pub fn count(self, volts: f64) -> u16 {
        if volts.is_nan() {
            return 0;
        }
        let counts = ((volts - self.bounds_v().0) / self.lsb_v()).round();
        counts.clamp(0.0, f64::from(MAX_COUNT)) as u16
    }
}

/// Everything a cycle reads: raw A/D counts and the digital input lines (bit `i` is line `i`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct InputImage {
    pub analog_counts: [u16; ANALOG_INPUTS],
    pub digital: u16,
}

/// Everything a cycle writes: raw D/A counts (0 … [`MAX_COUNT`]) and the digital output lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct OutputImage {
    pub analog_counts: [u16; ANALOG_OUTPUTS],
    pub digital: u16,
}

/// Line `line` of a 16-line word.
pub fn bit(word: u16, line: usize) -> bool {
    line < 16 && word & (1 << line) != 0
}

/// `word` with line `line` set to `on`.
pub fn with_bit(word: u16, line: usize, on: bool) -> u16 {
    if line >= 16 {
        word
    } else if on {
        word | (1 << line)
    } else {
        word & !(1 << line)
    }
}

/// Why an exchange with the board failed. A [`LinkFault::Timeout`] is a cycle without a
/// fresh sample, which the loop tolerates for the link budget; the others stop the arm at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LinkFault {
    /// No answer within the wait (for one cycle), or within the request timeout (then the
    /// connection starts over).
    #[error("no answer within the timeout")]
    Timeout,
    /// No connection (refused, closed, or waiting to reconnect).
    #[error("not connected")]
    Disconnected,
    /// The previous exchange has not finished: the link is too slow for the cycle.
    #[error("the previous exchange is still running")]
    Busy,
    /// The device answered with a Modbus exception.
    #[error("the device answered with exception {code}")]
    Exception { code: u8 },
    /// The device answered with the wrong number of values.
    #[error("the device answered with a malformed response")]
    Malformed,
}

/// When a sample was asked for and when its answer came: the reading was taken in between.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleTime {
    pub asked: std::time::Instant,
    pub answered: std::time::Instant,
}

/// A board with the channels of [`map`]: what the controller exchanges with once per cycle.
///
/// Implementations keep each call well within a control period (a read without a sample in
/// time fails with [`LinkFault::Timeout`] for that cycle) and allocate nothing on the caller's
/// thread, so that a control cycle never waits on the network beyond a slice of its period.
pub trait IoBoard: Send + Sync + std::fmt::Debug {
    /// Reads every input into `inputs` (left untouched on failure). Each sample is given once:
    /// `Ok` means a fresh one.
    fn read(&mut self, inputs: &mut InputImage) -> Result<(), LinkFault>;
    /// Writes every output.
    fn write(&mut self, outputs: &OutputImage) -> Result<(), LinkFault>;
    /// When the sample of the last successful `read` was taken, if the board knows better than
    /// the call's own start and end (a sample that came in after an earlier cycle gave up).
    fn sample_time(&self) -> Option<SampleTime> {
        None
    }
    /// Connections made to the device so far: one more is a reconnect, which the loop reports
    /// (a board without connections has the one).
    fn connections(&self) -> u64 {
        1
    }
    /// The last `write` reached the device within the call (a slower one still goes out after
    /// it): the safety layer's servo model starts a demand when the device has it.
    fn written(&self) -> bool {
        true
    }
}

impl<B: IoBoard + ?Sized> IoBoard for Box<B> {
    fn read(&mut self, inputs: &mut InputImage) -> Result<(), LinkFault> {
        (**self).read(inputs)
    }
    fn write(&mut self, outputs: &OutputImage) -> Result<(), LinkFault> {
        (**self).write(outputs)
    }
    fn sample_time(&self) -> Option<SampleTime> {
        (**self).sample_time()
    }
    fn connections(&self) -> u64 {
        (**self).connections()
    }
    fn written(&self) -> bool {
        (**self).written()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_volts_round_trip_in_every_range() {
        for range in [Range::Bipolar10V, Range::Bipolar5V, Range::Bipolar2_5V, Range::Unipolar10V, Range::Unipolar5V] {
            for count in [0, 1, 2047, 2048, 4094, MAX_COUNT] {
                assert_eq!(range.count(range.volts(count)), count, "{range:?} {count}");
            }
            let (lo, hi) = range.bounds_v();
            assert_eq!(range.count(lo - 1.0), 0);
            assert_eq!(range.count(hi + 1.0), MAX_COUNT);
            assert_eq!(range.count(f64::NAN), 0);
        }
        assert_eq!(Range::Bipolar10V.volts(2048), 0.0);
        assert!((Range::Unipolar5V.lsb_v() - 5.0 / 4096.0).abs() < 1e-15);
    }

    #[test]
    fn bits() {
        let w = with_bit(with_bit(0, 3, true), 15, true);
        assert!(bit(w, 3) && bit(w, 15) && !bit(w, 0));
        assert_eq!(with_bit(w, 3, false), 1 << 15);
        assert!(!bit(w, 16));
    }
}
