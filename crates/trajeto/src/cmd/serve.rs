//! `trajeto serve [--bind 127.0.0.1:8080] [--root DIR] [--open FILE]… [--robot R] [--cell C]
//! [--token-file F]`: the console in the browser. Parses the flags, prints the address with
//! its token, and runs the server until the process is stopped.

use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

use clap::Args;
use trajeto_console::{Config, Console, Token};

use crate::Outcome;
use crate::args::RobotChoice;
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
    /// Cell to use instead of the one a trajectory's header names.
    #[arg(long, value_name = "CELL.toml")]
    cell: Option<PathBuf>,
    /// Read a fixed token from this file (first line) instead of making one for this run.
    #[arg(long, value_name = "FILE")]
    token_file: Option<PathBuf>,
}

pub fn run(args: ServeArgs, out: &mut Out) -> CliResult<Outcome> {
    let token = match &args.token_file {
        Some(path) => Token::from_file(path)?,
        None => Token::random()?,
    };
    let config = Config {
        bind: args.bind,
        root: args.root,
        open: args.open,
        robot: args.robot.robot,
        tip: args.robot.tip,
        cell: args.cell,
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
    runtime.block_on(console.run())?;
    Ok(Outcome::Success)
}
