//! `trajeto fk --robot R q1 … q6 [--points] [--jacobian] [--json]`; without angles, one
//! configuration per line of standard input (`{"q_deg":[…]}` or six numbers). A bad line is
//! answered in place (an error line, or `{"ok":false,"error":…}` with `--json`) and the next
//! one read; the command then exits 1.

use std::io::Write;

use clap::Args;
use serde::{Deserialize, Serialize};
use trajeto_kin::{JointVector, Robot};

use crate::Outcome;
use crate::args::RobotArg;
use crate::error::{CliError, CliResult};
use crate::format;
use crate::input;
use crate::output::Out;

#[derive(Debug, Args)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// Joint angles q1 … q6 in degrees; read from standard input when absent.
    #[arg(allow_negative_numbers = true, value_name = "Q_DEG")]
    q_deg: Vec<f64>,
    /// Also the points of interest O0… of the local-vector model.
    #[arg(long)]
    points: bool,
    /// Also the Jacobian (world frame, rows vx vy vz in mm/rad then wx wy wz).
    #[arg(long)]
    jacobian: bool,
    /// One JSON object per configuration.
    #[arg(long)]
    json: bool,
    /// Joints outside their limits are an error instead of a warning.
    #[arg(long)]
    strict: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FkLine {
    q_deg: Vec<f64>,
}

#[derive(Serialize)]
struct PointJson<'a> {
    name: &'a str,
    xyz_mm: [f64; 3],
}

#[derive(Serialize)]
struct FkJson<'a> {
    #[serde(rename = "T")]
    t: Vec<[f64; 4]>,
    xyz_mm: [f64; 3],
    rpy_deg: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    jacobian: Option<Vec<[f64; 6]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<Vec<PointJson<'a>>>,
}

pub fn run(args: FkArgs, out: &mut Out) -> CliResult<Outcome> {
    let robot = args.robot.load()?;
    if !args.q_deg.is_empty() {
        let q = input::joints(&robot, &args.q_deg, args.strict, "joints").map_err(CliError::usage)?;
        write_one(&robot, &q, &args, out)?;
        return Ok(Outcome::Success);
    }
    let batch = input::for_each_stdin_line("joint angles", out, args.json, |out, line| {
        match parse_line(line).and_then(|q_deg| input::joints(&robot, &q_deg, args.strict, "joints")) {
            Ok(q) => write_one(&robot, &q, &args, out).map(Ok),
            Err(error) => Ok(Err(error)),
        }
    })?;
    batch.outcome()?;
    Ok(Outcome::Success)
}

fn parse_line(line: &str) -> Result<Vec<f64>, String> {
    if line.starts_with('{') {
        serde_json::from_str::<FkLine>(line).map(|l| l.q_deg).map_err(|e| e.to_string())
    } else {
        input::numbers(line)
    }
}

fn write_one(robot: &Robot, q: &JointVector, args: &FkArgs, out: &mut Out) -> CliResult<()> {
    let pose = robot.tcp_pose(q);
    let jacobian = args.jacobian.then(|| robot.jacobian(q));
    let points = args.points.then(|| robot.points_of_interest(q));
    if args.json {
        let json = FkJson {
            t: format::rows(&pose.to_matrix4()),
            xyz_mm: pose.xyz(),
            rpy_deg: pose.rpy(),
            jacobian: jacobian.as_ref().map(format::rows),
            points: points.as_ref().map(|p| {
                robot
                    .points()
                    .iter()
                    .zip(p)
                    .map(|(poi, v)| PointJson { name: &poi.name, xyz_mm: [v.x, v.y, v.z] })
                    .collect()
            }),
        };
        serde_json::to_writer(&mut *out, &json)?;
        writeln!(out)?;
        return Ok(());
    }
    let q_deg = q.map(f64::to_degrees);
    writeln!(out, "q    {} °", format::joints_line(&q_deg))?;
    writeln!(out, "TCP  {}", format::pose_line(&pose))?;
    writeln!(out, "T =\n{}", format::matrix4(&pose.to_matrix4()))?;
    if let Some(p) = points {
        let title = if p.is_empty() { "none (the description gives no [[point]])" } else { "(mm)" };
        writeln!(out, "points of interest {title}:")?;
        for (poi, v) in robot.points().iter().zip(&p) {
            writeln!(out, "  {:<4} {:10.3} {:10.3} {:10.3}", poi.name, v.x, v.y, v.z)?;
        }
    }
    if let Some(j) = jacobian {
        writeln!(out, "Jacobian (world frame, at the TCP):\n{}", format::jacobian(&j))?;
    }
    Ok(())
}
