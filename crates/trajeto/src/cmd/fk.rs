//! `trajeto fk --robot R q1 … q6 [--points] [--jacobian] [--json]`; without angles, one
//! configuration per line of standard input (`{"q_deg":[…]}` or six numbers).

use std::io::Write;

use clap::Args;
use miette::{IntoDiagnostic, Result, miette};
use serde::{Deserialize, Serialize};
use trajeto_kin::{JointVector, Robot};

use crate::Outcome;
use crate::format;
use crate::input;

#[derive(Debug, Args)]
pub struct FkArgs {
    /// Built-in robot name or description file.
    #[arg(long)]
    robot: String,
    /// Joint angles q1 … q6 in degrees; read from standard input when absent.
    #[arg(allow_negative_numbers = true)]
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

pub fn run(args: FkArgs) -> Result<Outcome> {
    let robot = Robot::load(&args.robot).into_diagnostic()?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if !args.q_deg.is_empty() {
        let q = input::joints(&robot, &args.q_deg, args.strict, "joints")?;
        write_one(&robot, &q, &args, &mut out)?;
    } else {
        input::for_each_stdin_line(|n, line| {
            let q_deg = if line.starts_with('{') {
                serde_json::from_str::<FkLine>(line).map_err(|e| miette!("stdin line {n}: {e}"))?.q_deg
            } else {
                input::numbers(line).map_err(|e| miette!("stdin line {n}: {e}"))?
            };
            let q = input::joints(&robot, &q_deg, args.strict, &format!("stdin line {n}"))?;
            write_one(&robot, &q, &args, &mut out)
        })?;
    }
    out.flush().into_diagnostic()?;
    Ok(Outcome::Success)
}

fn write_one(robot: &Robot, q: &JointVector, args: &FkArgs, out: &mut impl Write) -> Result<()> {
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
                    .points
                    .iter()
                    .zip(p)
                    .map(|(poi, v)| PointJson { name: &poi.name, xyz_mm: [v.x, v.y, v.z] })
                    .collect()
            }),
        };
        serde_json::to_writer(&mut *out, &json).into_diagnostic()?;
        writeln!(out).into_diagnostic()?;
        return Ok(());
    }
    let q_deg = q.map(f64::to_degrees);
    writeln!(out, "q    {} °", format::joints_line(&q_deg)).into_diagnostic()?;
    writeln!(out, "TCP  {}", format::pose_line(&pose)).into_diagnostic()?;
    writeln!(out, "T =\n{}", format::matrix4(&pose.to_matrix4())).into_diagnostic()?;
    if let Some(p) = points {
        writeln!(out, "points of interest (mm):").into_diagnostic()?;
        for (poi, v) in robot.points.iter().zip(&p) {
            writeln!(out, "  {:<4} {:10.3} {:10.3} {:10.3}", poi.name, v.x, v.y, v.z).into_diagnostic()?;
        }
    }
    if let Some(j) = jacobian {
        writeln!(out, "Jacobian (world frame, at the TCP):\n{}", format::jacobian(&j)).into_diagnostic()?;
    }
    Ok(())
}
