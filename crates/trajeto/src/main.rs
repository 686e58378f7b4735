//! `trajeto`: off-line programming, simulation and supervision of 6-axis robot arms.
//!
//! Exit codes: 0 success; 1 an error (bad input, unreachable pose, I/O); 2 a usage error;
//! 3 a plan that stopped before its last segment (the trajectory up to there is written,
//! marked incomplete); 4 a collision found by `check` or `scene collide`; 5 a `run` the
//! supervisor stopped; 6 a `selftest` that found a fault.

mod args;
mod cmd;
mod error;
mod format;
mod input;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::CliError;
use crate::output::Out;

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
    /// Plan a Cartesian task into a joint trajectory (.ref), with its report.
    Plan(cmd::plan::PlanArgs),
    /// Interpolate and filter joint via points (§5.2).
    Interp(cmd::trajectory::InterpArgs),
    /// Concatenate trajectories.
    Join(cmd::trajectory::JoinArgs),
    /// Keep fewer points (the thesis's `…sm.ref`), or a range of points.
    Reduce(cmd::trajectory::ReduceArgs),
    /// Write the TCP's spatial trace (.esp) of a joint trajectory.
    Spatial(cmd::trajectory::SpatialArgs),
    /// Name, header links, points, joint ranges and duration of a trajectory.
    Info(cmd::trajectory::InfoArgs),
    /// Delete a point, or insert one after a point.
    Edit(cmd::trajectory::EditArgs),
    /// Plot the joints, or the TCP trace projected on a plane (colliding points in red).
    Plot(cmd::plot::PlotArgs),
    /// Work environments: compile, show, render, collide (the thesis's Obstáculo).
    #[command(subcommand)]
    Scene(cmd::scene::SceneCommand),
    /// Check every point of a trajectory for collisions (exit code 4 when any).
    Check(cmd::check::CheckArgs),
    /// The console in the browser (Sistema, Simula, Trajeto, Obstáculo) on this machine.
    Serve(cmd::serve::ServeArgs),
    /// The virtual Kraft cell as a Modbus TCP device (the supervisor's test rig).
    Rig(cmd::control::RigArgs),
    /// Send a trajectory to the arm in automatic mode (exit code 5 when it is stopped).
    Run(cmd::control::RunArgs),
    /// The hardware self-test through the loopback (exit code 6 when a channel fails).
    Selftest(cmd::control::SelfTestArgs),
}

/// What a command asks the process to exit with, beyond success.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Success,
    Incomplete,
    Collision,
    Stopped,
    TestFailed,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut out = Out::stdout();
    let result = match cli.command {
        Command::Robot(c) => cmd::robot::run(c, &mut out),
        Command::Fk(a) => cmd::fk::run(a, &mut out),
        Command::Ik(a) => cmd::ik::run(a, &mut out),
        Command::Plan(a) => cmd::plan::run(a, &mut out),
        Command::Interp(a) => cmd::trajectory::interp(a, &mut out),
        Command::Join(a) => cmd::trajectory::join(a, &mut out),
        Command::Reduce(a) => cmd::trajectory::reduce(a, &mut out),
        Command::Spatial(a) => cmd::trajectory::spatial(a, &mut out),
        Command::Info(a) => cmd::trajectory::info(a, &mut out),
        Command::Edit(a) => cmd::trajectory::edit(a, &mut out),
        Command::Plot(a) => cmd::plot::run(a, &mut out),
        Command::Scene(c) => cmd::scene::run(c, &mut out),
        Command::Check(a) => cmd::check::run(a, &mut out),
        Command::Serve(a) => cmd::serve::run(a, &mut out),
        Command::Rig(a) => cmd::control::rig(a, &mut out),
        Command::Run(a) => cmd::control::run(a, &mut out),
        Command::Selftest(a) => cmd::control::selftest(a, &mut out),
    };
    drop(out);
    match result {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::Incomplete) => ExitCode::from(3),
        Ok(Outcome::Collision) => ExitCode::from(4),
        Ok(Outcome::Stopped) => ExitCode::from(5),
        Ok(Outcome::TestFailed) => ExitCode::from(6),
        Err(e) => {
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {}", e.text());
            }
            ExitCode::from(if matches!(e, CliError::Usage(_)) { 2 } else { 1 })
        }
    }
}
