//! The master-arm panel: moves the virtual rig's master arm through the rig's own registers
//! (holding registers 100–107, coil 100: `trajeto_control::io::map::rig`), over a Modbus
//! connection of its own beside the loop's. A real I/O module answers those addresses with an
//! exception, and the panel says so.

use std::net::SocketAddr;
use std::time::Duration;

use serde::Deserialize;
use tokio_modbus::Slave;
use tokio_modbus::client::{Context, Reader, Writer, tcp};
use trajeto_control::io::map::{UNIT_ID, rig};
use trajeto_kin::DOF;

use crate::error::ConsoleError;

/// Where the master arm should go (it moves there at a hand's speed).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MasterTarget {
    /// Joint targets, deg (±327 at most: the registers hold hundredths in 16 bits).
    pub joints_deg: [f64; DOF],
    /// The master gripper's opening, 0 … 100 %.
    pub gripper_percent: f64,
    /// The spring-centred rotation knob, −100 … 100 % of its full rate. Default 0.
    #[serde(default)]
    pub knob_percent: f64,
}

impl MasterTarget {
    /// The eight registers: hundredths of a degree or of a percent, as signed 16-bit words;
    /// joints within `limits_deg` (the arm's, which the master copies), the gripper 0 … 100 %,
    /// the knob −100 … 100 %.
    fn words(&self, limits_deg: &[[f64; 2]; DOF]) -> Result<Vec<u16>, ConsoleError> {
        let bad = |field, value, range| Err(ConsoleError::BadValue { field, value, range });
        if let Some((&value, _)) =
            self.joints_deg.iter().zip(limits_deg).find(|(q, [min, max])| !(*min..=*max).contains(*q))
        {
            return bad("a master joint", value, "within the arm's joint limits");
        }
        if !(0.0..=100.0).contains(&self.gripper_percent) {
            return bad("the master's gripper", self.gripper_percent, "0 to 100 %");
        }
        if !(-100.0..=100.0).contains(&self.knob_percent) {
            return bad("the master's knob", self.knob_percent, "-100 to 100 %");
        }
        let hundredths = |v: f64| ((v * 100.0).round() as i16) as u16;
        let mut words: Vec<u16> = self.joints_deg.iter().map(|q| hundredths(*q)).collect();
        words.push(hundredths(self.gripper_percent));
        words.push(hundredths(self.knob_percent));
        Ok(words)
    }
}

/// The panel's link to the device.
#[derive(Debug, Clone)]
pub struct MasterPanel {
    address: SocketAddr,
    timeout: Duration,
    /// The arm's joint limits, deg (the master's targets stay within them).
    limits_deg: [[f64; 2]; DOF],
}

const NO_ANSWER: ConsoleError = ConsoleError::MasterNoAnswer;
const NOT_A_RIG: ConsoleError = ConsoleError::MasterNotRig;

impl MasterPanel {
    /// The device at `address`, each request within `timeout` (and never less than a second:
    /// the panel is a hand's control, not in the loop, and a busy machine should not fail it).
    pub fn new(address: SocketAddr, timeout: Duration, limits_deg: [[f64; 2]; DOF]) -> Self {
        Self { address, timeout: timeout.max(Duration::from_secs(1)), limits_deg }
    }

    async fn within<T>(
        &self,
        request: impl std::future::Future<Output = tokio_modbus::Result<T>>,
    ) -> Result<T, ConsoleError> {
        match tokio::time::timeout(self.timeout, request).await {
            Ok(Ok(Ok(value))) => Ok(value),
            Ok(Ok(Err(_exception))) => Err(NOT_A_RIG),
            Ok(Err(_)) | Err(_) => Err(NO_ANSWER),
        }
    }

    async fn connect(&self) -> Result<Context, ConsoleError> {
        let connecting = tcp::connect_slave(self.address, Slave(UNIT_ID));
        match tokio::time::timeout(self.timeout, connecting).await {
            Ok(Ok(context)) => Ok(context),
            _ => Err(NO_ANSWER),
        }
    }

    /// True if the device answers the master's registers (the rig does).
    pub async fn probe(&self) -> bool {
        let Ok(mut context) = self.connect().await else { return false };
        let (first, count) = rig::MASTER_TARGETS;
        self.within(context.read_holding_registers(first, count)).await.is_ok()
    }

    /// Sends the master towards `target`.
    pub async fn move_to(&self, target: &MasterTarget) -> Result<(), ConsoleError> {
        let words = target.words(&self.limits_deg)?;
        let mut context = self.connect().await?;
        self.within(context.write_multiple_registers(rig::MASTER_TARGETS.0, &words)).await
    }

    /// Presses (or releases) the master's pressure-cut switch: an emergency stop.
    pub async fn press_cut(&self, pressed: bool) -> Result<(), ConsoleError> {
        let mut context = self.connect().await?;
        self.within(context.write_single_coil(rig::MASTER_PRESSURE_CUT, pressed)).await
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_become_signed_hundredths_and_bad_ones_are_refused() {
        let limits = [[-327.0, 327.0]; DOF];
        let target =
            MasterTarget { joints_deg: [10.0, -0.5, 0.0, 0.0, 0.0, 327.0], gripper_percent: 50.0, knob_percent: -1.0 };
        let words = target.words(&limits).unwrap();
        assert_eq!(words, vec![1000, (-50i16) as u16, 0, 0, 0, 32700, 5000, (-100i16) as u16]);
        for bad in [
            MasterTarget { joints_deg: [400.0; DOF], ..target },
            MasterTarget { joints_deg: [f64::NAN; DOF], ..target },
            MasterTarget { gripper_percent: 101.0, ..target },
            MasterTarget { knob_percent: f64::NAN, ..target },
        ] {
            assert!(bad.words(&limits).is_err(), "{bad:?}");
        }
        // Beyond the arm's own limits: refused, not clamped.
        assert!(target.words(&[[-90.0, 90.0]; DOF]).is_err());
    }
}
