//! The hardware self-test (Annex XII.3): with the loopback relay engaged (the D/A outputs wired
//! into the A/D inputs, the digital outputs into the digital inputs, the arm disconnected and
//! unpressurised), drive each D/A channel through a set of values, read them back and keep the
//! largest error of each A/D channel against a tolerance; then walk a one and a zero through the
//! digital lines.

use serde::Serialize;

use crate::io::map::{AD_RANGE, DA_RANGES, coil, di, loopback_source};
use crate::io::{ANALOG_INPUTS, DIGITAL_OUTPUTS, InputImage, MAX_COUNT, OutputImage, bit};

/// The D/A values of the test, as fractions of full scale.
const FRACTIONS: [f64; 5] = [0.05, 0.25, 0.5, 0.75, 0.95];
/// Analog steps: each channel takes every value once, neighbours never the same one.
const ANALOG_STEPS: usize = FRACTIONS.len();
/// Digital steps: a walking one and a walking zero over every line but the relay's.
const DIGITAL_STEPS: usize = 2 * (DIGITAL_OUTPUTS - 1);
/// Cycles to wait for the relay to engage before failing.
const ENGAGE_CYCLES: usize = 50;

/// How the self-test runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SelfTestOptions {
    /// Largest error accepted, A/D counts. Default 4 (the board's noise and the conversion's
    /// rounding take about 2).
    pub tolerance_lsb: f64,
    /// Cycles each step waits before it reads back. Default 2.
    pub settle_cycles: usize,
    /// Cycles each step reads back. Default 3.
    pub samples: usize,
}

/// Largest self-test tolerance, A/D counts: a looser one passes a broken channel.
pub const MAX_TOLERANCE_LSB: f64 = 100.0;

impl SelfTestOptions {
    /// The tolerance above 0 and at most [`MAX_TOLERANCE_LSB`]; at least one sample.
    pub fn validate(&self) -> Result<(), crate::ControlError> {
        if !(self.tolerance_lsb > 0.0 && self.tolerance_lsb <= MAX_TOLERANCE_LSB) {
            let range = "above 0 and at most 100 counts";
            return Err(crate::ControlError::BadValue { what: "the tolerance", value: self.tolerance_lsb, range });
        }
        if self.samples == 0 {
            return Err(crate::ControlError::BadValue { what: "the samples", value: 0.0, range: "at least 1" });
        }
        Ok(())
    }
}

impl Default for SelfTestOptions {
    fn default() -> Self {
        Self { tolerance_lsb: 4.0, settle_cycles: 2, samples: 3 }
    }
}

/// One A/D channel's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnalogResult {
    pub channel: usize,
    pub max_error_lsb: f64,
    pub ok: bool,
}

/// One digital line's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DigitalResult {
    pub line: usize,
    pub ok: bool,
}

/// The table of errors (`trajeto selftest --json` prints it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SelfTestReport {
    pub ok: bool,
    pub analog: [AnalogResult; ANALOG_INPUTS],
    pub digital: [DigitalResult; DIGITAL_OUTPUTS],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Engage { waited: usize },
    Steps,
    Done,
}

/// The self-test's progress: it gives the outputs of each cycle and reads the inputs back.
#[derive(Debug, Clone)]
pub(crate) struct SelfTest {
    options: SelfTestOptions,
    phase: Phase,
    step: usize,
    cycle: usize,
    max_error_lsb: [f64; ANALOG_INPUTS],
    digital_ok: [bool; DIGITAL_OUTPUTS],
}

impl SelfTest {
    pub fn new(options: SelfTestOptions) -> Self {
        Self {
            options,
            phase: Phase::Engage { waited: 0 },
            step: 0,
            cycle: 0,
            max_error_lsb: [0.0; ANALOG_INPUTS],
            digital_ok: [true; DIGITAL_OUTPUTS],
        }
    }

    /// Steps done and in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.step, ANALOG_STEPS + DIGITAL_STEPS)
    }

    /// The outputs of step `step`.
    fn outputs(step: usize) -> OutputImage {
        let relay = 1u16 << coil::LOOPBACK;
        let mut out = OutputImage { digital: relay, ..OutputImage::default() };
        if step < ANALOG_STEPS {
            for (c, count) in out.analog_counts.iter_mut().enumerate() {
                let fraction = FRACTIONS[(step + c) % FRACTIONS.len()];
                *count = (fraction * f64::from(MAX_COUNT)).round() as u16;
            }
        } else {
            let k = (step - ANALOG_STEPS) % (DIGITAL_OUTPUTS - 1);
            let line = if k >= coil::LOOPBACK { k + 1 } else { k };
            let walking_one = step - ANALOG_STEPS < DIGITAL_OUTPUTS - 1;
            out.digital = if walking_one { relay | (1 << line) } else { !(1u16 << line) };
        }
        out
    }

    /// Reads `inputs` (which answer the previous cycle's outputs) and gives this cycle's
    /// outputs, and the report once the last step is read.
    pub fn update(&mut self, inputs: &InputImage) -> (OutputImage, Option<SelfTestReport>) {
        match self.phase {
            Phase::Engage { waited } => {
                if bit(inputs.digital, di::LOOPBACK_ENGAGED) {
                    self.phase = Phase::Steps;
                } else if waited >= ENGAGE_CYCLES {
                    // The relay never engaged: nothing can be read back.
                    self.max_error_lsb = [f64::from(MAX_COUNT); ANALOG_INPUTS];
                    self.digital_ok = [false; DIGITAL_OUTPUTS];
                    self.phase = Phase::Done;
                    return (OutputImage::default(), Some(self.report()));
                } else {
                    self.phase = Phase::Engage { waited: waited + 1 };
                }
                (Self::outputs(0), None)
            }
            Phase::Steps => {
                if self.cycle >= self.options.settle_cycles {
                    self.compare(inputs);
                }
                self.cycle += 1;
                if self.cycle >= self.options.settle_cycles + self.options.samples {
                    self.cycle = 0;
                    self.step += 1;
                    if self.step == ANALOG_STEPS + DIGITAL_STEPS {
                        self.phase = Phase::Done;
                        return (OutputImage::default(), Some(self.report()));
                    }
                }
                (Self::outputs(self.step), None)
            }
            Phase::Done => (OutputImage::default(), None),
        }
    }

    fn compare(&mut self, inputs: &InputImage) {
        let sent = Self::outputs(self.step);
        if self.step < ANALOG_STEPS {
            for (input, worst) in self.max_error_lsb.iter_mut().enumerate() {
                let source = loopback_source(input);
                let expected = AD_RANGE.count(DA_RANGES[source].volts(sent.analog_counts[source]));
                let error = (f64::from(inputs.analog_counts[input]) - f64::from(expected)).abs();
                *worst = worst.max(error);
            }
        } else {
            for (line, ok) in self.digital_ok.iter_mut().enumerate() {
                *ok &= bit(inputs.digital, line) == bit(sent.digital, line);
            }
        }
    }

    fn report(&self) -> SelfTestReport {
        let analog = std::array::from_fn(|channel| {
            let max_error_lsb = self.max_error_lsb[channel];
            AnalogResult { channel, max_error_lsb, ok: max_error_lsb <= self.options.tolerance_lsb }
        });
        let digital = std::array::from_fn(|line| DigitalResult { line, ok: self.digital_ok[line] });
        let ok = analog.iter().all(|a: &AnalogResult| a.ok) && digital.iter().all(|d: &DigitalResult| d.ok);
        SelfTestReport { ok, analog, digital }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{IoBoard, MemoryBoard};

    fn run(board: &mut MemoryBoard) -> SelfTestReport {
        let mut test = SelfTest::new(SelfTestOptions::default());
        let mut inputs = InputImage::default();
        for _ in 0..1000 {
            board.read(&mut inputs).unwrap();
            let (out, report) = test.update(&inputs);
            board.write(&out).unwrap();
            if let Some(report) = report {
                return report;
            }
        }
        panic!("the self-test did not end");
    }

    #[test]
    fn a_good_loopback_passes_and_a_missing_relay_fails_everything() {
        let mut board = MemoryBoard::new();
        board.io().loopback = true;
        let report = run(&mut board);
        assert!(report.ok, "{report:?}");
        assert!(report.analog.iter().all(|a| a.max_error_lsb <= 1.0));
        let mut board = MemoryBoard::new();
        let report = run(&mut board);
        assert!(!report.ok && report.digital.iter().all(|d| !d.ok));
    }
}
