//! `trajeto robot list | show NAME|FILE`.

use std::io::Write;

use clap::{Args, Subcommand};
use trajeto_kin::{Robot, RobotDescription};

use crate::Outcome;
use crate::error::CliResult;
use crate::format::{joints_line, pose_line};
use crate::output::Out;

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// The built-in robots.
    List(ListArgs),
    /// A robot's DH table, limits, base, tool and points of interest.
    Show(ShowArgs),
}

#[derive(Debug, Args)]
pub struct ListArgs {
    /// One JSON array of `{"name", "description"}`.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Built-in name (manutec-r3, kraft) or description file (.toml).
    #[arg(value_name = "NAME|FILE")]
    robot: String,
    /// The description as JSON (the description file's fields).
    #[arg(long)]
    json: bool,
}

pub fn run(command: RobotCommand, out: &mut Out) -> CliResult<Outcome> {
    match command {
        RobotCommand::List(args) => {
            let robots: Vec<Robot> = Robot::builtin_names().map(Robot::builtin).collect::<Result<_, _>>()?;
            if args.json {
                let list: Vec<_> = robots
                    .iter()
                    .map(|r| serde_json::json!({"name": r.name(), "description": r.description()}))
                    .collect();
                writeln!(out, "{}", serde_json::to_string(&list)?)?;
            } else {
                for r in robots {
                    writeln!(out, "{:<12} {}", r.name(), r.description())?;
                }
            }
        }
        RobotCommand::Show(args) => {
            let robot = Robot::load(&args.robot)?;
            let d: RobotDescription = robot.to_description();
            if args.json {
                writeln!(out, "{}", serde_json::to_string(&d)?)?;
                return Ok(Outcome::Success);
            }
            writeln!(out, "{} — {} ({:?} DH)", d.name, d.description, d.convention)?;
            writeln!(
                out,
                "joint        d mm      a mm   alpha °  offset °     min °     max °  speed °/s  accel °/s²"
            )?;
            for j in &d.joints {
                writeln!(
                    out,
                    "{:<6} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>10.1} {:>11.1}",
                    j.name,
                    j.d_mm,
                    j.a_mm,
                    j.alpha_deg,
                    j.theta_offset_deg,
                    j.min_deg,
                    j.max_deg,
                    j.max_speed_deg_s,
                    j.max_accel_deg_s2
                )?;
            }
            writeln!(out, "home  {}", joints_line(&d.home_deg))?;
            writeln!(out, "base  {}", pose_line(&robot.mounting().base))?;
            writeln!(out, "tool  {}", pose_line(&robot.mounting().tool))?;
            let points: Vec<&str> = d.points.iter().map(|p| p.name.as_str()).collect();
            writeln!(out, "points of interest: {}", points.join(" "))?;
            writeln!(out, "body parts: {}", d.body.len())?;
        }
    }
    Ok(Outcome::Success)
}
