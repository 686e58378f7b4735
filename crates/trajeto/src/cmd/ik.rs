//! `trajeto ik --robot R --pose x y z ψ θ φ [--seed q…] [--all] [--method …] [--json]`;
//! without `--pose`, one target per line of standard input, each answered in place.

use std::io::Write;

use clap::{Args, ValueEnum};
use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};
use trajeto_app::{IkAnswer, IkMethod, solve_ik};
use trajeto_kin::{AnalyticSolution, Elbow, IkOptions, Inverse, JointVector, Pose, Robot, Shoulder, Wrist};

use crate::Outcome;
use crate::args::RobotArg;
use crate::error::{CliError, CliResult};
use crate::format;
use crate::input;
use crate::output::Out;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// Closed form when the robot has one (the solution nearest the seed), else numeric.
    Auto,
    /// The thesis's recursive method from the seed.
    Numeric,
    /// Closed form (spherical wrist only).
    Analytic,
}

impl From<Method> for IkMethod {
    fn from(m: Method) -> Self {
        match m {
            Method::Auto => IkMethod::Auto,
            Method::Numeric => IkMethod::Numeric,
            Method::Analytic => IkMethod::Analytic,
        }
    }
}

#[derive(Debug, Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// Target TCP pose: x y z (mm) ψ θ φ (deg). Read from standard input when absent.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "PSI", "THETA", "PHI"])]
    pose: Option<Vec<f64>>,
    /// Starting joints (deg); the robot's home by default.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_name = "Q_DEG")]
    seed: Option<Vec<f64>>,
    /// Every closed-form solution within the joint limits.
    #[arg(long)]
    all: bool,
    /// How to solve.
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    method: Method,
    /// Numeric: position tolerance, mm.
    #[arg(long, value_name = "MM", default_value_t = IkOptions::default().position_tolerance_mm)]
    position_tolerance_mm: f64,
    /// Numeric: orientation tolerance, deg.
    #[arg(long, value_name = "DEG", default_value_t = IkOptions::default().orientation_tolerance_deg)]
    orientation_tolerance_deg: f64,
    /// Numeric: iteration budget (1 to 100000).
    #[arg(long, value_name = "N", default_value_t = IkOptions::default().max_iterations)]
    max_iterations: usize,
    /// Numeric: largest joint change per iteration, deg (`inf` for the thesis's unlimited step).
    #[arg(long, value_name = "DEG", default_value_t = 35.0)]
    max_step_deg: f64,
    /// Numeric: damped least squares with this damping (mm) instead of Greville's pseudoinverse.
    #[arg(long, value_name = "MM")]
    damping_mm: Option<f64>,
    /// Numeric: how many times a solve that does not converge starts again (0 to 64).
    #[arg(long, value_name = "N", default_value_t = IkOptions::default().restarts)]
    restarts: usize,
    /// One JSON object per target.
    #[arg(long)]
    json: bool,
    /// A seed outside the joint limits is an error instead of a warning.
    #[arg(long)]
    strict: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IkLine {
    #[serde(rename = "T")]
    t: Option<[[f64; 4]; 4]>,
    xyz_mm: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    seed_deg: Option<Vec<f64>>,
}

#[derive(Serialize)]
#[serde(untagged)]
enum IkJson {
    One { ok: bool, q_deg: [f64; 6], position_error_mm: f64, orientation_error_deg: f64, iterations: usize },
    All { ok: bool, solutions_deg: Vec<[f64; 6]>, configurations: Vec<String> },
}

pub fn run(args: IkArgs, out: &mut Out) -> CliResult<Outcome> {
    let robot = args.robot.load()?;
    if args.all && args.method == Method::Numeric {
        return Err(CliError::usage("--all needs the closed form: use --method analytic or auto"));
    }
    let options = IkOptions {
        position_tolerance_mm: args.position_tolerance_mm,
        orientation_tolerance_deg: args.orientation_tolerance_deg,
        max_iterations: args.max_iterations,
        inverse: args.damping_mm.map_or(Inverse::Greville, |lambda| Inverse::Damped { lambda }),
        max_step_deg: args.max_step_deg.is_finite().then_some(args.max_step_deg),
        restarts: args.restarts,
        ..IkOptions::default()
    };
    options.validate().map_err(|e| CliError::usage(e.to_string()))?;
    let default_seed = match &args.seed {
        Some(s) => input::joints(&robot, s, args.strict, "--seed").map_err(CliError::usage)?,
        None => robot.home(),
    };
    let solve = |target: &Pose, seed: &JointVector| {
        solve_ik(&robot, target, seed, args.method.into(), args.all, &options).map_err(|e| e.to_string())
    };
    if let Some(p) = &args.pose {
        let target = input::pose(p).map_err(|e| CliError::usage(format!("--pose: {e}")))?;
        let answer = solve(&target, &default_seed).map_err(CliError::message)?;
        write_answer(&robot, &answer, &args, out)?;
        return Ok(Outcome::Success);
    }
    let batch = input::for_each_stdin_line("targets", out, args.json, |out, line| {
        match parse_line(&robot, line, &default_seed, args.strict).and_then(|(t, seed)| solve(&t, &seed)) {
            Ok(answer) => write_answer(&robot, &answer, &args, out).map(Ok),
            Err(error) => Ok(Err(error)),
        }
    })?;
    batch.outcome()?;
    Ok(Outcome::Success)
}

fn parse_line(
    robot: &Robot,
    line: &str,
    default_seed: &JointVector,
    strict: bool,
) -> Result<(Pose, JointVector), String> {
    if !line.starts_with('{') {
        return Ok((input::pose(&input::numbers(line)?)?, *default_seed));
    }
    let l: IkLine = serde_json::from_str(line).map_err(|e| e.to_string())?;
    let target = match (l.t, l.xyz_mm, l.rpy_deg) {
        (Some(t), None, None) => {
            Pose::try_from_matrix4(&Matrix4::from_fn(|r, c| t[r][c])).map_err(|e| format!("\"T\": {e}"))?
        }
        (None, Some(p), Some(r)) => input::pose(&[p[0], p[1], p[2], r[0], r[1], r[2]])?,
        _ => return Err("give either \"T\" or both \"xyz_mm\" and \"rpy_deg\"".into()),
    };
    let seed = match l.seed_deg {
        Some(s) => input::joints(robot, &s, strict, "seed_deg")?,
        None => *default_seed,
    };
    Ok((target, seed))
}

fn label(s: &AnalyticSolution) -> String {
    let c = s.configuration;
    let shoulder = if c.shoulder == Shoulder::Front { "front" } else { "back" };
    let elbow = if c.elbow == Elbow::Up { "up" } else { "down" };
    let wrist = if c.wrist == Wrist::NoFlip { "noflip" } else { "flip" };
    format!("{shoulder}/{elbow}/{wrist}")
}

fn write_answer(robot: &Robot, answer: &IkAnswer, args: &IkArgs, out: &mut Out) -> CliResult<()> {
    if args.json {
        let json = match answer {
            IkAnswer::One { q, position_error_mm, orientation_error_deg, iterations } => IkJson::One {
                ok: true,
                q_deg: q.map(f64::to_degrees),
                position_error_mm: *position_error_mm,
                orientation_error_deg: *orientation_error_deg,
                iterations: *iterations,
            },
            IkAnswer::All(solutions) => IkJson::All {
                ok: true,
                solutions_deg: solutions.iter().map(|s| s.q.map(f64::to_degrees)).collect(),
                configurations: solutions.iter().map(label).collect(),
            },
        };
        serde_json::to_writer(&mut *out, &json)?;
        writeln!(out)?;
        return Ok(());
    }
    match answer {
        IkAnswer::One { q, position_error_mm, orientation_error_deg, iterations } => {
            writeln!(out, "q    {} °", format::joints_line(&q.map(f64::to_degrees)))?;
            writeln!(out, "TCP  {}", format::pose_line(&robot.tcp_pose(q)))?;
            writeln!(
                out,
                "error {position_error_mm:.4} mm, {orientation_error_deg:.4} °, {}",
                format::count(*iterations, "iteration")
            )?;
        }
        IkAnswer::All(solutions) => {
            writeln!(out, "{} within the joint limits:", format::count(solutions.len(), "solution"))?;
            for s in solutions {
                writeln!(out, "  {:<18} {}", label(s), format::joints_line(&s.q.map(f64::to_degrees)))?;
            }
        }
    }
    Ok(())
}
