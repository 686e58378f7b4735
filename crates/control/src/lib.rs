//! CMK, the supervisor of the hydraulic Kraft arm (thesis §2.4.3, §3, §9.3, Annex XII).
//!
//! - [`io`]: the [`IoBoard`](io::IoBoard) trait (16 A/D, 8 D/A, 16 + 16 digital lines), the
//!   register map, a Modbus TCP board and an in-process one.
//! - [`rig`]: the virtual Kraft cell as a Modbus TCP device, with its watchdog and faults.
//! - [`Supervisor`]: the control loop on its own thread and the handle to drive it — commands
//!   in, checked against the control lock ([`access`]); snapshots and events out ([`state`]).
//! - The modes (master-slave, automatic, keyboard, space mouse, animation, self-test) send
//!   their demands through one safety layer that no mode can bypass ([`SafetyConfig`]).
//! - [`calibration`], [`selftest`], [`baseid`] (base identification), [`spacemouse`]
//!   (spacenavd), and MCAP recording ([`RecordingSummary`]).
//!
//! No HTTP here: the console serves its pages on top of a [`Supervisor`]. Nothing prints,
//! exits or holds global state; every public type is `Send + Sync`.

// A `StopReason` travels by value through the loop, which must not allocate: it names the
// colliding parts inline, so a `Result` carrying one is larger than clippy's default.
#![allow(clippy::result_large_err)]

pub mod access;
pub mod baseid;
mod batch;
pub mod calibration;
mod channels;
mod controller;
mod error;
pub mod io;
mod latest;
mod leftovers;
mod modes;
pub mod mutex;
mod realtime;
mod recorder;
pub mod rig;
mod safety;
pub mod secret;
pub mod selftest;
pub mod spacemouse;
pub mod state;
mod supervisor;

pub use batch::{Connection, LifecycleStep, RunReport, run_once, self_test_once};
pub use error::ControlError;
pub use latest::Latest;
pub use modes::{ModeConfig, RunItem, RunOptions};
pub use realtime::{MAX_PRIORITY as MAX_RT_PRIORITY, Realtime};
pub use recorder::{QUEUE as RECORD_QUEUE, RecordOptions, RecordingSummary};
pub use safety::SafetyConfig;
pub use supervisor::{ControllerConfig, MAX_RATE_HZ, Supervisor};

#[cfg(test)]
mod tests {
    #[test]
    fn types_are_send_and_sync() {
        fn shareable<T: Send + Sync>() {}
        shareable::<crate::Supervisor>();
        shareable::<crate::access::AccessControl>();
        shareable::<crate::rig::Rig>();
        shareable::<crate::io::ModbusBoard>();
        shareable::<crate::io::MemoryBoard>();
        shareable::<crate::state::Snapshot>();
        shareable::<crate::ControlError>();
        shareable::<crate::spacemouse::SpaceMouseReader>();
        shareable::<crate::calibration::CalibrationWizard>();
    }
}
