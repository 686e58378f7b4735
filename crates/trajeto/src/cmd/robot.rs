//! `trajeto robot list | show NAME|FILE`.

use clap::{Args, Subcommand};
use miette::{IntoDiagnostic, Result};
use serde::Serialize;
use trajeto_kin::Robot;

use crate::Outcome;

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// The built-in robots.
    List(ListArgs),
    /// A robot's DH table, limits, base, tool and points of interest.
    Show(ShowArgs),
}

#[derive(Debug, Args)]
pub struct ListArgs {
    /// Machine-readable output.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Built-in name or description file.
    robot: String,
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JointJson {
    name: String,
    d_mm: f64,
    a_mm: f64,
    alpha_deg: f64,
    theta_offset_deg: f64,
    min_deg: f64,
    max_deg: f64,
    max_speed_deg_s: f64,
    max_accel_deg_s2: f64,
}

#[derive(Serialize)]
struct RobotJson {
    name: String,
    description: String,
    home_deg: [f64; 6],
    base: [f64; 6],
    tool: [f64; 6],
    joints: Vec<JointJson>,
    points: Vec<String>,
    body_parts: usize,
}

#[allow(clippy::print_stdout)]
pub fn run(command: RobotCommand) -> Result<Outcome> {
    match command {
        RobotCommand::List(args) => {
            let robots: Vec<Robot> =
                Robot::builtin_names().map(Robot::builtin).collect::<Result<_, _>>().into_diagnostic()?;
            if args.json {
                let list: Vec<_> =
                    robots.iter().map(|r| serde_json::json!({"name": r.name, "description": r.description})).collect();
                println!("{}", serde_json::to_string(&list).into_diagnostic()?);
            } else {
                for r in robots {
                    println!("{:<12} {}", r.name, r.description);
                }
            }
        }
        RobotCommand::Show(args) => {
            let robot = Robot::load(&args.robot).into_diagnostic()?;
            let json = RobotJson {
                name: robot.name.clone(),
                description: robot.description.clone(),
                home_deg: robot.home.map(f64::to_degrees),
                base: robot.base.to_array(),
                tool: robot.tool.to_array(),
                joints: robot
                    .joints
                    .iter()
                    .map(|j| JointJson {
                        name: j.name.clone(),
                        d_mm: j.dh.d_mm(),
                        a_mm: j.dh.a_mm(),
                        alpha_deg: j.dh.alpha_rad().to_degrees(),
                        theta_offset_deg: j.dh.theta_offset_rad().to_degrees(),
                        min_deg: j.min_rad.to_degrees(),
                        max_deg: j.max_rad.to_degrees(),
                        max_speed_deg_s: j.max_speed_rad_s.to_degrees(),
                        max_accel_deg_s2: j.max_accel_rad_s2.to_degrees(),
                    })
                    .collect(),
                points: robot.points.iter().map(|p| p.name.clone()).collect(),
                body_parts: robot.body.len(),
            };
            if args.json {
                println!("{}", serde_json::to_string(&json).into_diagnostic()?);
                return Ok(Outcome::Success);
            }
            println!("{} — {}", json.name, json.description);
            println!("joint        d mm      a mm   alpha °  offset °     min °     max °  speed °/s  accel °/s²");
            for j in &json.joints {
                println!(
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
                );
            }
            println!("home  {}", crate::format::joints_line(&json.home_deg));
            println!("base  {}", crate::format::pose_line(&robot.base));
            println!("tool  {}", crate::format::pose_line(&robot.tool));
            println!("points of interest: {}", json.points.join(" "));
            println!("body parts: {}", json.body_parts);
        }
    }
    Ok(Outcome::Success)
}
