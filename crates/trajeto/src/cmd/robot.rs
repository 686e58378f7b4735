//! `trajeto robot list | show NAME|FILE | import FILE.urdf -o robot.toml | export NAME|FILE -o robot.urdf`.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use trajeto_io::Outputs;
use trajeto_kin::urdf::{is_urdf_path, to_urdf};
use trajeto_kin::{Chain, DEFAULT_ACCEL_DEG_S2, DEFAULT_SPEED_DEG_S, JointGeometry, Robot, RobotDescription};

use crate::Outcome;
use crate::args::RobotArg;
use crate::error::{CliError, CliResult};
use crate::format::{count, joints_line, pose_line};
use crate::output::Out;

#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// The built-in robots.
    List(ListArgs),
    /// A robot's chain, limits, speeds, base, tool, points of interest, body and closed form.
    Show(ShowArgs),
    /// Write the description file (.toml) of a URDF: DH rows when a DH table describes it,
    /// else a general chain.
    Import(ImportArgs),
    /// Write a URDF of any robot, with its body as collision and visual geometry.
    Export(ExportArgs),
}

#[derive(Debug, Args)]
pub struct ListArgs {
    /// One JSON array of `{"name", "description"}`.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Built-in name (manutec-r3, kraft), description file (.toml) or URDF (.urdf).
    #[arg(value_name = "NAME|FILE")]
    robot: String,
    /// A URDF's last link, instead of the leaf reached through the most movable joints.
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// The description as JSON (the description file's fields).
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The URDF to read.
    #[arg(value_name = "FILE.urdf")]
    input: PathBuf,
    /// The description file to write.
    #[arg(short, long, value_name = "OUT.toml")]
    output: PathBuf,
    /// The URDF's last link, instead of the leaf reached through the most movable joints.
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Built-in name, description file or URDF.
    #[arg(value_name = "NAME|FILE")]
    robot: String,
    /// The URDF to write.
    #[arg(short, long, value_name = "OUT.urdf")]
    output: PathBuf,
    /// A URDF's last link, instead of the leaf reached through the most movable joints.
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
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
            let robot = RobotArg { robot: args.robot, tip: args.tip }.load()?;
            if args.json {
                writeln!(out, "{}", serde_json::to_string(&robot.to_description())?)?;
            } else {
                show(&robot, out)?;
            }
        }
        RobotCommand::Import(args) => {
            if !is_urdf_path(&args.input) {
                return Err(CliError::usage(format!("{}: robot import reads a URDF (.urdf)", args.input.display())));
            }
            let robot = RobotArg { robot: args.input.display().to_string(), tip: args.tip }.load()?;
            write_file(&robot.to_toml()?, &args.output, Some(&args.input), "description")?;
            let form = robot.chain().form_name();
            writeln!(
                out,
                "{}: {} as a {form}, {}",
                args.output.display(),
                robot.name(),
                count(robot.notes().len(), "note")
            )?;
        }
        RobotCommand::Export(args) => {
            let input = Robot::names_a_file(&args.robot).then(|| Path::new(&args.robot));
            let robot = RobotArg { robot: args.robot.clone(), tip: args.tip }.load()?;
            write_file(&to_urdf(&robot), &args.output, input, "URDF")?;
            writeln!(out, "{}: {} ({} body parts)", args.output.display(), robot.name(), robot.body().len())?;
        }
    }
    Ok(Outcome::Success)
}

/// Writes `text` at `output` whole, refusing to overwrite `input`.
fn write_file(text: &str, output: &Path, input: Option<&Path>, what: &str) -> CliResult<()> {
    let mut outputs = Outputs::new();
    if let Some(input) = input {
        outputs.input("robot file", input);
    }
    outputs.claim(what, output)?;
    outputs.stage(output, |w| w.write_all(text.as_bytes()))?;
    outputs.commit()?;
    Ok(())
}

/// The robot as `robot show` prints it: the values in use, defaults included.
fn show(robot: &Robot, out: &mut Out) -> CliResult<()> {
    let d: RobotDescription = robot.to_description();
    writeln!(out, "{} — {} ({})", d.name, d.description, robot.chain().form_name())?;
    let w = d.joints.iter().map(|j| j.name.chars().count()).max().unwrap_or(0).max(5);
    let n = |v: f64| (v * 1e9).round() / 1e9 + 0.0; // no "-0.00" for rounding noise
    let tail = |j: &trajeto_kin::JointDescription| {
        format!("{:9.2} {:9.2} {:>10.1} {:>11.1}", n(j.min_deg), n(j.max_deg), j.max_speed_deg_s, j.max_accel_deg_s2)
    };
    let limits = "    min °     max °  speed °/s  accel °/s²";
    if let Chain::General(g) = robot.chain() {
        let head = "     x mm      y mm      z mm      ψ °      θ °      φ °   axis x      y      z";
        writeln!(out, "{:<w$} {head} {limits}", "joint")?;
        for (j, joint) in d.joints.iter().zip(g.joints()) {
            let [x, y, z, psi, theta, phi] = joint.origin.to_array().map(n);
            let a = joint.axis.map(n);
            let origin = format!("{x:9.3} {y:9.3} {z:9.3} {psi:8.3} {theta:8.3} {phi:8.3}");
            writeln!(out, "{:<w$} {origin}  {:6.3} {:6.3} {:6.3} {}", j.name, a.x, a.y, a.z, tail(j))?;
        }
        writeln!(out, "flange  {}", pose_line(g.flange()))?;
    } else {
        writeln!(out, "{:<w$}      d mm      a mm   alpha °  offset ° {limits}", "joint")?;
        for j in &d.joints {
            if let JointGeometry::Dh { d_mm, a_mm, alpha_deg, theta_offset_deg, .. } = j.geometry {
                let [d_mm, a_mm, alpha_deg, offset_deg] = [d_mm, a_mm, alpha_deg, theta_offset_deg].map(n);
                writeln!(out, "{:<w$} {d_mm:9.2} {a_mm:9.2} {alpha_deg:9.2} {offset_deg:9.2} {}", j.name, tail(j))?;
            }
        }
    }
    writeln!(out, "home  {}", joints_line(&robot.home().map(f64::to_degrees)))?;
    writeln!(out, "base  {}", pose_line(&robot.mounting().base))?;
    writeln!(out, "tool  {}", pose_line(&robot.mounting().tool))?;
    let points: Vec<&str> = d.points.iter().map(|p| p.name.as_str()).collect();
    writeln!(out, "points of interest: {}", if points.is_empty() { "none".to_string() } else { points.join(" ") })?;
    let origin = if robot.body_generated() {
        ", generated from the links (capsules along the link offsets: the description gives no [[body]])"
    } else {
        ""
    };
    writeln!(out, "body: {}{origin}", count(robot.body().len(), "part"))?;
    match robot.closed_form_refusal() {
        None => writeln!(out, "closed-form IK: yes (spherical wrist)")?,
        Some(reason) => writeln!(out, "closed-form IK: no, {reason}; ik uses the numeric method")?,
    }
    for note in robot.notes() {
        writeln!(out, "note: {note}")?;
    }
    writeln!(
        out,
        "defaults for what a description leaves out: home 0 (clamped into the limits), base and tool identity, \
         speed {DEFAULT_SPEED_DEG_S} °/s, acceleration {DEFAULT_ACCEL_DEG_S2} °/s², a generated body"
    )?;
    Ok(())
}
