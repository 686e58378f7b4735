//! What the rig's server reports by itself: into its `--log` lines and through
//! [`Rig::take_notices`](super::Rig::take_notices), for the CLI to print (the library prints
//! nothing).

use std::fmt;
use std::net::SocketAddr;

use serde::Serialize;

use super::server::MAX_CONNECTIONS;

/// A notice of the rig's server.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Notice {
    /// Accepting a connection failed (out of file descriptors, say): the server retries after
    /// `retry_ms`.
    AcceptFailed { error: String, retry_ms: u64 },
    /// A connection past [`MAX_CONNECTIONS`] open was closed at once.
    OverCapacity { peer: SocketAddr },
    /// A frame that cannot be read (a broken MBAP header, or one that did not arrive whole in
    /// time): its connection was closed.
    BrokenFrame { peer: SocketAddr, problem: &'static str },
    /// A malformed request, answered with `exception`.
    MalformedRequest { peer: SocketAddr, function: u8, exception: u8, problem: &'static str },
    /// `peer` wrote the outputs while no master was live: it controls them now.
    ControlTaken { peer: SocketAddr },
    /// The controller's connection closed: every coil dropped, control is free.
    ControllerGone { peer: SocketAddr },
    /// An output write from `peer` refused with exception 6 while `controller` controls the
    /// outputs (said once a connection).
    SecondMasterRefused { peer: SocketAddr, controller: SocketAddr },
    /// No output write from the controller for the watchdog time: every coil off, control free.
    WatchdogTripped { controller: SocketAddr, watchdog_ms: u64 },
}

impl fmt::Display for Notice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Notice::AcceptFailed { error, retry_ms } => {
                write!(f, "accepting a connection failed ({error}); retrying in {retry_ms} ms")
            }
            Notice::OverCapacity { peer } => {
                write!(f, "closed the connection from {peer} at once: {MAX_CONNECTIONS} are open, the most served")
            }
            Notice::BrokenFrame { peer, problem } => write!(f, "closed the connection from {peer}: {problem}"),
            Notice::MalformedRequest { peer, function, exception, problem } => {
                write!(
                    f,
                    "malformed request (function {function}) from {peer}: {problem}; answered exception {exception}"
                )
            }
            Notice::ControlTaken { peer } => write!(f, "{peer} controls the outputs"),
            Notice::ControllerGone { peer } => {
                write!(f, "the controller {peer} closed its connection: every coil dropped")
            }
            Notice::SecondMasterRefused { peer, controller } => {
                write!(f, "refused the output writes of {peer} (exception 6): {controller} controls the outputs")
            }
            Notice::WatchdogTripped { controller, watchdog_ms } => {
                write!(f, "watchdog: no output write from {controller} for {watchdog_ms} ms, every coil off")
            }
        }
    }
}
