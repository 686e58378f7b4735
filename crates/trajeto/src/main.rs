//! `trajeto`: off-line programming, simulation and supervision of 6-axis robot arms.
//!
//! Exit codes: 0 success; 1 an error (bad input, unreachable pose, I/O); 2 a usage error;
//! 3 a plan that stopped before its last segment (the trajectory up to there is written,
//! marked incomplete); 4 `check` found a collision.

mod cmd;
mod format;
mod input;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Off-line programming, simulation and supervision of 6-axis robot arms.
#[derive(Debug, Parser)]
#[command(name = "trajeto", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List or show robot descriptions.
    #[command(subcommand)]
    Robot(cmd::robot::RobotCommand),
    /// Forward kinematics: the TCP pose of joint angles (deg).
    Fk(cmd::fk::FkArgs),
    /// Inverse kinematics: joint angles (deg) for a TCP pose.
    Ik(cmd::ik::IkArgs),
}

/// What a command asks the process to exit with, beyond success.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Success,
    Incomplete,
    Collision,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Robot(c) => cmd::robot::run(c),
        Command::Fk(a) => cmd::fk::run(a),
        Command::Ik(a) => cmd::ik::run(a),
    };
    match result {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::Incomplete) => ExitCode::from(3),
        Ok(Outcome::Collision) => ExitCode::from(4),
        Err(report) => {
            #[allow(clippy::print_stderr)]
            {
                eprintln!("{report:?}");
            }
            ExitCode::FAILURE
        }
    }
}
