//! The register map and the channel assignment: the same for the virtual rig and a real remote
//! I/O module (README, "Supervisor (CMK)").
//!
//! Modbus TCP, unit id [`UNIT_ID`], zero-based addresses:
//!
//! | table | addresses | what |
//! |---|---|---|
//! | input registers | 0–15 | A/D channels, raw counts 0–4095 ([`AD_RANGE`]) |
//! | holding registers | 0–7 | D/A channels, raw counts 0–4095 ([`DA_RANGES`]); a write above 4095 is answered with exception 3 (illegal data value) |
//! | discrete inputs | 0–15 | digital input lines |
//! | coils | 0–15 | digital output lines |
//!
//! The rig adds registers of its own, above 100 ([`rig`]); a real module answers them with
//! exception 2 (illegal data address).

use super::{ANALOG_OUTPUTS, Range};

/// The unit id every request carries.
pub const UNIT_ID: u8 = 1;

/// First address and count of each table of the board.
pub const INPUT_REGISTERS: (u16, u16) = (0, 16);
pub const HOLDING_REGISTERS: (u16, u16) = (0, 8);
pub const DISCRETE_INPUTS: (u16, u16) = (0, 16);
pub const COILS: (u16, u16) = (0, 16);

/// The A/D board's range: ±10 V, wide enough to read back every D/A range in the self-test.
pub const AD_RANGE: Range = Range::Bipolar10V;

/// Each D/A channel's range (Table XII.2): the joint references span the master
/// potentiometers' 0–10 V, the gripper's reference its 0–5 V, the gripper's rotation rate is
/// signed.
pub const DA_RANGES: [Range; ANALOG_OUTPUTS] = [
    Range::Unipolar10V,
    Range::Unipolar10V,
    Range::Unipolar10V,
    Range::Unipolar10V,
    Range::Unipolar10V,
    Range::Unipolar10V,
    Range::Unipolar5V,
    Range::Bipolar10V,
];

/// A/D channels (input registers).
pub mod ai {
    /// The slave arm's joint potentiometers, J1–J6.
    pub const SLAVE_JOINTS: [usize; 6] = [0, 1, 2, 3, 4, 5];
    /// The slave gripper's opening potentiometer.
    pub const SLAVE_GRIPPER: usize = 6;
    /// The slave gripper's rotation potentiometer.
    pub const SLAVE_ROTATION: usize = 7;
    /// The master arm's joint potentiometers, J1–J6.
    pub const MASTER_JOINTS: [usize; 6] = [8, 9, 10, 11, 12, 13];
    /// The master's gripper potentiometer (opening).
    pub const MASTER_GRIPPER: usize = 14;
    /// The master's gripper rotation knob (spring-centred: a rate).
    pub const MASTER_ROTATION: usize = 15;
}

/// D/A channels (holding registers): what the KMC feeds the MSC instead of the master's
/// potentiometers when the computer drives.
pub mod ao {
    /// Joint references J1–J6, in the master potentiometers' volts.
    pub const JOINT_REFERENCES: [usize; 6] = [0, 1, 2, 3, 4, 5];
    /// The gripper's opening reference.
    pub const GRIPPER: usize = 6;
    /// The gripper's rotation rate.
    pub const ROTATION_RATE: usize = 7;
}

/// Digital output lines (coils).
pub mod coil {
    /// The KMC mode line: on, the computer drives the MSC; off, the master does.
    pub const KMC_COMPUTER: usize = 0;
    /// Hydraulic pressure enable: off cuts the pressure and the slave stops where it is.
    pub const HYDRAULIC_PRESSURE: usize = 1;
    /// The self-test loopback relay: D/A channel `k` into A/D channels `k` and `k + 8`,
    /// digital outputs into the digital inputs; the arm is disconnected and unpressurised.
    pub const LOOPBACK: usize = 2;
}

/// Digital input lines (discrete inputs).
pub mod di {
    /// The hydraulic pressure switch: pressure is up.
    pub const PRESSURE_OK: usize = 0;
    /// The KMC reports that the computer drives the MSC.
    pub const KMC_COMPUTER: usize = 1;
    /// The loopback relay is engaged.
    pub const LOOPBACK_ENGAGED: usize = 2;
    /// The pressure-cut switch on the master is pressed (an emergency stop).
    pub const MASTER_PRESSURE_CUT: usize = 3;
}

/// The D/A channel that A/D channel `input` reads while the loopback relay is engaged.
pub fn loopback_source(input: usize) -> usize {
    input % ANALOG_OUTPUTS
}

/// The rig's own registers, for tests and the console's master-arm panel.
pub mod rig {
    /// Holding registers 100–105: the master arm's joint targets, 0.01° as signed 16-bit;
    /// 106: the master gripper's opening target, 0.01 % (0–10000); 107: the master's rotation
    /// knob, 0.01 % of full rate, signed (−10000–10000). The master moves towards its targets
    /// at a hand's speed.
    pub const MASTER_TARGETS: (u16, u16) = (100, 8);
    /// Input registers 100–105: the slave's true joint angles, 0.01° signed; 106: the
    /// gripper's opening, 0.01 %; 107: its rotation, 0.01° signed (ground truth, no noise).
    pub const SLAVE_TRUTH: (u16, u16) = (100, 8);
    /// Coil 100: the master's pressure-cut switch (pressed = on).
    pub const MASTER_PRESSURE_CUT: u16 = 100;
}
