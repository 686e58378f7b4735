//! Calibration (Annex XII.4): each potentiometer's voltage as a straight line of its angle,
//! for the slave (what the joints are at) and the master (what the MSC drives the slave to, so
//! what the computer must send through the KMC in the master's place).
//!
//! [`CalibrationWizard`] is the guided procedure a UI drives: for each joint, the operator
//! moves the master until the slave sits at its lower mark, records, then at its upper mark,
//! records; the two readings of each potentiometer give its line. The result is saved as JSON
//! and loaded back.

use std::path::Path;

use serde::{Deserialize, Serialize};
use trajeto_io::{Disk, Source, TEXT_FILE_LIMIT, decode_utf8, write_atomically};
use trajeto_kin::{DOF, Robot};

use crate::ControlError;
use crate::io::ANALOG_INPUTS;
use crate::io::map::ai;

/// Least voltage between the two readings of a potentiometer: closer, the line is noise.
pub const MIN_SPAN_V: f64 = 0.5;

/// A potentiometer's characteristic: volts at two values (angles in deg, or opening in %),
/// a straight line through them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Line {
    /// The two values, in the potentiometer's unit.
    pub at: [f64; 2],
    /// The volts at each.
    pub volts: [f64; 2],
}

impl Line {
    /// The line through `(at[0], volts[0])` and `(at[1], volts[1])`.
    pub const fn new(at: [f64; 2], volts: [f64; 2]) -> Self {
        Self { at, volts }
    }

    /// Volts at `value`.
    pub fn volts(&self, value: f64) -> f64 {
        self.volts[0] + (value - self.at[0]) * (self.volts[1] - self.volts[0]) / (self.at[1] - self.at[0])
    }

    /// The value at `volts`.
    pub fn value(&self, volts: f64) -> f64 {
        self.at[0] + (volts - self.volts[0]) * (self.at[1] - self.at[0]) / (self.volts[1] - self.volts[0])
    }

    /// Volts per unit of value.
    pub fn slope(&self) -> f64 {
        (self.volts[1] - self.volts[0]) / (self.at[1] - self.at[0])
    }

    fn validate(&self, what: &str) -> Result<(), ControlError> {
        let finite = self.at.iter().chain(&self.volts).all(|v| v.is_finite());
        if !finite || self.at[0] == self.at[1] || (self.volts[1] - self.volts[0]).abs() < MIN_SPAN_V {
            return Err(ControlError::Calibration {
                problem: format!("{what}: the two points must be finite, at different values and {MIN_SPAN_V} V apart"),
            });
        }
        Ok(())
    }
}

/// One joint's (or the gripper's) two potentiometers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PotPair {
    pub slave: Line,
    pub master: Line,
}

/// Every potentiometer's line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// J1–J6, angles in deg.
    pub joints: [PotPair; DOF],
    /// The gripper's opening, %.
    pub gripper: PotPair,
    /// The slave gripper's rotation potentiometer, deg.
    pub rotation: Line,
    /// The rotation rate (D/A reference and the master's knob), deg/s.
    pub rotation_rate: Line,
}

impl Calibration {
    /// The lines the Kraft's potentiometers were trimmed to: each slave joint's range on
    /// 1–9 V, each master joint's on 1.5–8.5 V (reversed on J2 and J3, whose master joints turn
    /// the other way), the gripper on 0.5–4.5 V, its rotation on 0.5–9.5 V over ±180°, its rate
    /// ±10 V for ±90°/s. The virtual rig's potentiometers follow these unless told otherwise.
    pub fn nominal(robot: &Robot) -> Self {
        let joints = std::array::from_fn(|i| {
            let j = &robot.joints()[i];
            // The limits as written in the description (degrees through radians gain noise).
            let at = [j.min_rad, j.max_rad].map(|r| (r.to_degrees() * 1e6).round() / 1e6);
            let master = if i == 1 || i == 2 { [8.5, 1.5] } else { [1.5, 8.5] };
            PotPair { slave: Line::new(at, [1.0, 9.0]), master: Line::new(at, master) }
        });
        let gripper = Line::new([0.0, 100.0], [0.5, 4.5]);
        Self {
            joints,
            gripper: PotPair { slave: gripper, master: gripper },
            rotation: Line::new([-180.0, 180.0], [0.5, 9.5]),
            rotation_rate: Line::new([-90.0, 90.0], [-10.0, 10.0]),
        }
    }

    /// Every line finite, with distinct points [`MIN_SPAN_V`] apart.
    pub fn validate(&self) -> Result<(), ControlError> {
        for (i, pair) in self.joints.iter().enumerate() {
            pair.slave.validate(&format!("J{} slave", i + 1))?;
            pair.master.validate(&format!("J{} master", i + 1))?;
        }
        self.gripper.slave.validate("gripper slave")?;
        self.gripper.master.validate("gripper master")?;
        self.rotation.validate("rotation")?;
        self.rotation_rate.validate("rotation rate")
    }

    /// Reads a calibration file (JSON).
    pub fn load(path: &Path) -> Result<Self, ControlError> {
        Self::load_from(&Disk::unbounded(), path)
    }

    pub fn load_from(source: &dyn Source, path: &Path) -> Result<Self, ControlError> {
        let text = decode_utf8(source.read(path, TEXT_FILE_LIMIT)?, path)?;
        let calibration: Calibration = serde_json::from_str(&text)
            .map_err(|e| ControlError::BadFile { path: path.to_path_buf(), problem: e.to_string() })?;
        calibration.validate()?;
        Ok(calibration)
    }

    /// Writes the calibration as JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<(), ControlError> {
        self.validate()?;
        let text = serde_json::to_vec_pretty(self)
            .map_err(|e| ControlError::BadFile { path: path.to_path_buf(), problem: e.to_string() })?;
        write_atomically(path, |w| {
            w.write_all(&text)?;
            w.write_all(b"\n")
        })?;
        Ok(())
    }
}

/// One end of a joint's calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum End {
    Lower,
    Upper,
}

/// What the wizard asks for now.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationStep {
    /// 0-based joint.
    pub joint: usize,
    pub end: End,
    /// Where the slave's joint must be when the operator records, deg.
    pub mark_deg: f64,
}

/// The guided calibration of the six joints: a state machine a UI drives with
/// [`record`](CalibrationWizard::record), [`back`](CalibrationWizard::back) and
/// [`finish`](CalibrationWizard::finish).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationWizard {
    base: Calibration,
    marks_deg: [[f64; 2]; DOF],
    /// Recorded (slave volts, master volts) per joint and end.
    readings: [[Option<[f64; 2]>; 2]; DOF],
    /// Steps done, 0 … 12.
    done: usize,
}

impl CalibrationWizard {
    /// Marks a few degrees inside each joint's limits (the slave is driven there by the master,
    /// which the safety layer would stop at the limits themselves); the gripper's lines are kept
    /// from `base`.
    pub fn new(robot: &Robot, base: Calibration) -> Self {
        let marks_deg = std::array::from_fn(|i| {
            let j = &robot.joints()[i];
            let inset = 0.05 * (j.max_rad - j.min_rad).to_degrees();
            [j.min_rad.to_degrees() + inset, j.max_rad.to_degrees() - inset]
        });
        Self { base, marks_deg, readings: [[None; 2]; DOF], done: 0 }
    }

    /// Marks of the cell's own (`[lower, upper]` per joint, deg), such as its mechanical
    /// stops or a fixture's notches.
    pub fn with_marks(base: Calibration, marks_deg: [[f64; 2]; DOF]) -> Result<Self, ControlError> {
        if marks_deg.iter().flatten().any(|m| !m.is_finite()) || marks_deg.iter().any(|[lo, hi]| lo == hi) {
            return Err(ControlError::Calibration { problem: "each joint needs two different, finite marks".into() });
        }
        Ok(Self { base, marks_deg, readings: [[None; 2]; DOF], done: 0 })
    }

    /// The marks, deg: `[lower, upper]` per joint.
    pub fn marks_deg(&self) -> &[[f64; 2]; DOF] {
        &self.marks_deg
    }

    /// The step to do, or `None` when every reading is in.
    pub fn current(&self) -> Option<CalibrationStep> {
        (self.done < 2 * DOF).then(|| {
            let (joint, end) = (self.done / 2, if self.done.is_multiple_of(2) { End::Lower } else { End::Upper });
            CalibrationStep { joint, end, mark_deg: self.marks_deg[joint][self.done % 2] }
        })
    }

    /// What to tell the operator.
    pub fn instruction(&self) -> String {
        match self.current() {
            Some(s) => format!(
                "Move the master until the slave's J{} is at its {} mark, {:.1}°, then record.",
                s.joint + 1,
                if s.end == End::Lower { "lower" } else { "upper" },
                s.mark_deg
            ),
            None => "Every joint is recorded: finish to compute the calibration.".to_string(),
        }
    }

    /// Records the current step from the A/D voltages (a snapshot's `analog_in_v`) and moves on.
    pub fn record(&mut self, analog_in_v: &[f64; ANALOG_INPUTS]) -> Result<Option<CalibrationStep>, ControlError> {
        let Some(step) = self.current() else {
            return Err(ControlError::Calibration { problem: "every joint is already recorded".into() });
        };
        let slave = analog_in_v[ai::SLAVE_JOINTS[step.joint]];
        let master = analog_in_v[ai::MASTER_JOINTS[step.joint]];
        self.readings[step.joint][self.done % 2] = Some([slave, master]);
        self.done += 1;
        Ok(self.current())
    }

    /// Goes back one step, to record it again.
    pub fn back(&mut self) {
        self.done = self.done.saturating_sub(1);
    }

    /// The calibration from the readings.
    pub fn finish(&self) -> Result<Calibration, ControlError> {
        let mut calibration = self.base;
        for (joint, (readings, marks)) in self.readings.iter().zip(&self.marks_deg).enumerate() {
            let [Some(lower), Some(upper)] = readings else {
                return Err(ControlError::Calibration { problem: format!("J{} is not recorded", joint + 1) });
            };
            calibration.joints[joint] = PotPair {
                slave: Line::new(*marks, [lower[0], upper[0]]),
                master: Line::new(*marks, [lower[1], upper[1]]),
            };
        }
        calibration.validate()?;
        Ok(calibration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_invert() {
        let line = Line::new([-90.0, 90.0], [8.5, 1.5]);
        assert!((line.value(line.volts(30.0)) - 30.0).abs() < 1e-12);
        assert!((line.volts(-90.0) - 8.5).abs() < 1e-12);
        assert!(line.slope() < 0.0);
    }

    #[test]
    fn the_nominal_calibration_is_valid_and_saves_and_loads() {
        let robot = Robot::builtin("kraft").unwrap();
        let c = Calibration::nominal(&robot);
        c.validate().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cal.json");
        c.save(&path).unwrap();
        assert_eq!(Calibration::load(&path).unwrap(), c);
        std::fs::write(&path, "{\"joints\": 3}").unwrap();
        assert_eq!(Calibration::load(&path).unwrap_err().kind(), trajeto_io::ErrorKind::BadInput);
    }

    #[test]
    fn the_wizard_walks_every_joint_and_refuses_flat_readings() {
        let robot = Robot::builtin("kraft").unwrap();
        let truth = Calibration::nominal(&robot);
        let mut wizard = CalibrationWizard::new(&robot, truth);
        while let Some(step) = wizard.current() {
            let mut v = [0.0; ANALOG_INPUTS];
            let pair = truth.joints[step.joint];
            v[ai::SLAVE_JOINTS[step.joint]] = pair.slave.volts(step.mark_deg);
            v[ai::MASTER_JOINTS[step.joint]] = pair.master.volts(step.mark_deg);
            wizard.record(&v).unwrap();
        }
        assert!(wizard.instruction().contains("finish"));
        let found = wizard.finish().unwrap();
        for (f, t) in found.joints.iter().zip(&truth.joints) {
            for q in [-20.0, 10.0, 50.0] {
                assert!((f.slave.volts(q) - t.slave.volts(q)).abs() < 1e-9);
                assert!((f.master.value(t.master.volts(q)) - q).abs() < 1e-9);
            }
        }
        wizard.back();
        let step = wizard.current().unwrap();
        assert_eq!((step.joint, step.end), (5, End::Upper));
        // The upper reading taken at the lower mark: no span, no line.
        let mut v = [0.0; ANALOG_INPUTS];
        v[ai::SLAVE_JOINTS[5]] = truth.joints[5].slave.volts(wizard.marks_deg()[5][0]);
        v[ai::MASTER_JOINTS[5]] = truth.joints[5].master.volts(wizard.marks_deg()[5][0]);
        wizard.record(&v).unwrap();
        assert!(wizard.finish().is_err());
    }
}
