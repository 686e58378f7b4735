//! `trajeto serve [--bind 127.0.0.1:8080] [--root DIR] [--open FILE]… [--robot R] [--cell C]
//! [--token-file F] [--io modbus://HOST:PORT] [--io-timeout-ms MS]`: the console in the
//! browser. Parses the flags, prints the address with its token, and runs the server until
//! Ctrl-C or SIGTERM, then stops the supervisor (its last write drops every line) and the rig.
//!
//! The CMK pages always come: without `--io`, on a virtual rig started in process and reached
//! through the real Modbus driver over loopback, so the demo runs what a cell runs. There is no
//! `--no-io`: the rig costs a thread or two and the tests need none. The supervisor's collision
//! guard checks the Kraft against `--cell` when that is a Kraft cell, otherwise against the
//! built-in Kraft cell (`examples/cells/kraft.toml`: the gripper and a valve panel).

use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

use clap::Args;
use std::time::Duration;

use trajeto_console::{CmkConfig, Config, Console, IoLink, Token};
use trajeto_control::io::parse_modbus_url;

use crate::Outcome;
use crate::args::{RealtimeArgs, RobotChoice};
use crate::error::{CliError, CliResult};
use crate::output::{Out, warn};

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on; port 0 takes a free port (the printed address tells which).
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:8080")]
    bind: SocketAddr,
    /// Every file the console opens, lists or saves is inside this directory.
    #[arg(long, value_name = "DIR", default_value = ".")]
    root: PathBuf,
    /// A trajectory, task, cell or definition to open (inside the root); may be repeated. The
    /// first trajectory is what Simula shows; without one, the built-in demo.
    #[arg(long, value_name = "FILE")]
    open: Vec<PathBuf>,
    #[command(flatten)]
    robot: RobotChoice,
    /// Cell to use instead of the one a trajectory's header names. A Kraft cell is also what
    /// the CMK supervisor's collision guard checks against; without one (no --cell, or another
    /// robot's cell) it guards with the built-in Kraft cell, examples/cells/kraft.toml (the
    /// gripper and a valve panel). The CMK page names the cell it guards with.
    #[arg(long, value_name = "CELL.toml")]
    cell: Option<PathBuf>,
    /// Read a fixed token from this file (first line) instead of making one for this run.
    #[arg(long, value_name = "FILE")]
    token_file: Option<PathBuf>,
    /// The supervisor's I/O (a remote I/O module or `trajeto rig`); default: a virtual rig in
    /// process.
    #[arg(long, value_name = "modbus://HOST:PORT")]
    io: Option<String>,
    /// The link budget, ms: the longest the arm moves on a stale sample. A late or lost answer
    /// holds the outputs last approved; no valid sample for this long stops the arm.
    #[arg(long, value_name = "MS", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    io_timeout_ms: u64,
    #[command(flatten)]
    realtime: RealtimeArgs,
    /// The CMK page's MCAP recordings also carry the joints as ROS 2 `/joint_states`
    /// (sensor_msgs/msg/JointState, CDR).
    #[arg(long)]
    ros: bool,
}

pub fn run(args: ServeArgs, out: &mut Out) -> CliResult<Outcome> {
    let token = match &args.token_file {
        Some(path) => Token::from_file(path)?,
        None => Token::random()?,
    };
    let io = match &args.io {
        Some(url) => IoLink::Modbus(parse_modbus_url(url)?),
        None => IoLink::VirtualRig,
    };
    let cmk = CmkConfig::new(io);
    let cmk = CmkConfig {
        request_timeout: Duration::from_millis(args.io_timeout_ms),
        realtime: args.realtime.realtime(),
        spin_us: args.realtime.spin_us(cmk.rate_hz),
        ros: args.ros,
        ..cmk
    };
    let config = Config {
        bind: args.bind,
        root: args.root,
        open: args.open,
        robot: args.robot.robot,
        tip: args.robot.tip,
        cell: args.cell,
        cmk: Some(cmk),
        ..Config::new(token)
    };
    if config.reachable_from_network() {
        warn(&format!(
            "the console listens on {}: it is reachable from the network, by anyone who has its token",
            config.bind
        ));
    }
    let console = Console::new(config)?;
    writeln!(out, "trajeto console: {}", console.url())?;
    out.flush()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError::message(format!("cannot start the server: {e}")))?;
    runtime.block_on(console.run_until(stop_signal()))?;
    Ok(Outcome::Success)
}

/// Ctrl-C or SIGTERM (how a service manager, or a test, stops the server).
async fn stop_signal() {
    let interrupt = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut terminate) => {
                tokio::select! {
                    _ = interrupt => {}
                    _ = terminate.recv() => {}
                }
            }
            Err(_) => {
                let _ = interrupt.await;
            }
        }
    }
    #[cfg(not(unix))]
    let _ = interrupt.await;
}
