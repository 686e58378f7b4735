//! `trajeto ik --robot R --pose x y z ψ θ φ [--seed q…] [--all] [--method …] [--json]`;
//! without `--pose`, one target per line of standard input.

use std::io::Write;

use clap::{Args, ValueEnum};
use miette::{IntoDiagnostic, Result, miette};
use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};
use trajeto_kin::{AnalyticSolution, Elbow, IkOptions, Inverse, JointVector, KinError, Pose, Robot, Shoulder, Wrist};

use crate::Outcome;
use crate::format;
use crate::input;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// Closed form when the robot has one (nearest to the seed), else numeric.
    Auto,
    /// The thesis's recursive method from the seed.
    Numeric,
    /// Closed form (spherical wrist only).
    Analytic,
}

#[derive(Debug, Args)]
pub struct IkArgs {
    /// Built-in robot name or description file.
    #[arg(long)]
    robot: String,
    /// Target TCP pose: x y z (mm) ψ θ φ (deg). Read from standard input when absent.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "PSI", "THETA", "PHI"])]
    pose: Option<Vec<f64>>,
    /// Starting joints (deg); the robot's home by default.
    #[arg(long, num_args = 6, allow_negative_numbers = true)]
    seed: Option<Vec<f64>>,
    /// Every closed-form solution within the joint limits.
    #[arg(long)]
    all: bool,
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    method: Method,
    /// Numeric: position tolerance, mm.
    #[arg(long, default_value_t = 0.5)]
    position_tolerance_mm: f64,
    /// Numeric: orientation tolerance, deg.
    #[arg(long, default_value_t = 0.1)]
    orientation_tolerance_deg: f64,
    /// Numeric: iteration budget.
    #[arg(long, default_value_t = 100)]
    max_iterations: usize,
    /// Numeric: largest joint change per iteration, deg (35 by default; `inf` for the thesis's
    /// unlimited step).
    #[arg(long, default_value_t = 35.0)]
    max_step_deg: f64,
    /// Numeric: damped least squares with this damping (mm) instead of Greville's pseudoinverse.
    #[arg(long)]
    damping_mm: Option<f64>,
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
    Failed { ok: bool, error: String },
}

/// The answer to one target.
enum Answer {
    One { q: JointVector, position_error_mm: f64, orientation_error_deg: f64, iterations: usize },
    All(Vec<AnalyticSolution>),
}

pub fn run(args: IkArgs) -> Result<Outcome> {
    let robot = Robot::load(&args.robot).into_diagnostic()?;
    if args.all && args.method == Method::Numeric {
        return Err(miette!("--all needs the closed form: use --method analytic or auto"));
    }
    let default_seed = match &args.seed {
        Some(s) => input::joints(&robot, s, args.strict, "--seed")?,
        None => robot.home,
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if let Some(p) = &args.pose {
        let target = pose_from_numbers(p).map_err(|e| miette!("--pose: {e}"))?;
        let answer = solve(&robot, &target, &default_seed, &args).into_diagnostic()?;
        write_answer(&robot, &answer, &args, &mut out)?;
        out.flush().into_diagnostic()?;
        return Ok(Outcome::Success);
    }
    let mut failures = 0usize;
    input::for_each_stdin_line(|n, line| {
        let parsed = parse_line(&robot, line, &default_seed, args.strict).map_err(|e| format!("line {n}: {e}"));
        let result = parsed
            .and_then(|(target, seed)| solve(&robot, &target, &seed, &args).map_err(|e| format!("line {n}: {e}")));
        match result {
            Ok(answer) => write_answer(&robot, &answer, &args, &mut out),
            Err(error) if args.json => {
                failures += 1;
                serde_json::to_writer(&mut out, &IkJson::Failed { ok: false, error }).into_diagnostic()?;
                writeln!(out).into_diagnostic()
            }
            Err(error) => {
                failures += 1;
                writeln!(out, "error: {error}").into_diagnostic()
            }
        }
    })?;
    out.flush().into_diagnostic()?;
    if failures > 0 {
        return Err(miette!("{failures} target(s) failed"));
    }
    Ok(Outcome::Success)
}

fn pose_from_numbers(v: &[f64]) -> Result<Pose, String> {
    let a: [f64; 6] = v.try_into().map_err(|_| format!("expected 6 numbers, got {}", v.len()))?;
    if let Some(bad) = a.iter().find(|x| !x.is_finite()) {
        return Err(format!("{bad} is not a finite number"));
    }
    Ok(Pose::from_array(a))
}

fn parse_line(
    robot: &Robot,
    line: &str,
    default_seed: &JointVector,
    strict: bool,
) -> Result<(Pose, JointVector), String> {
    if !line.starts_with('{') {
        let v = input::numbers(line)?;
        return Ok((pose_from_numbers(&v)?, *default_seed));
    }
    let l: IkLine = serde_json::from_str(line).map_err(|e| e.to_string())?;
    let target = match (l.t, l.xyz_mm, l.rpy_deg) {
        (Some(t), None, None) => {
            let m = Matrix4::from_fn(|r, c| t[r][c]);
            if m.iter().any(|v| !v.is_finite()) {
                return Err("\"T\" has a value that is not finite".into());
            }
            Pose::from_matrix4(&m)
        }
        (None, Some(p), Some(r)) => pose_from_numbers(&[p[0], p[1], p[2], r[0], r[1], r[2]])?,
        _ => return Err("give either \"T\" or both \"xyz_mm\" and \"rpy_deg\"".into()),
    };
    let seed = match l.seed_deg {
        Some(s) => {
            let q = robot.joints_from_deg(&s).map_err(|e| format!("seed_deg: {e}"))?;
            if strict {
                robot.check_limits(&q).map_err(|e| format!("seed_deg: {e}"))?;
            }
            q
        }
        None => *default_seed,
    };
    Ok((target, seed))
}

fn solve(robot: &Robot, target: &Pose, seed: &JointVector, args: &IkArgs) -> Result<Answer, KinError> {
    let analytic = match args.method {
        Method::Numeric => None,
        Method::Analytic => Some(true),
        Method::Auto => Some(false),
    };
    if let Some(required) = analytic {
        let hint = seed[3] + robot.joints[3].dh.theta_offset_rad();
        match robot.ik_analytic(target, hint) {
            Ok(solutions) if args.all => return Ok(Answer::All(solutions)),
            Ok(_) => {
                let s = robot.ik_analytic_nearest(target, seed)?;
                let (e_pos, e_rot) = trajeto_kin::pose_error(&robot.tcp_pose(&s.q), target);
                return Ok(Answer::One {
                    q: s.q,
                    position_error_mm: e_pos,
                    orientation_error_deg: e_rot.to_degrees(),
                    iterations: 0,
                });
            }
            Err(KinError::NoAnalyticSolution { .. }) if !required && !args.all => {}
            Err(e) => return Err(e),
        }
    }
    let options = IkOptions {
        position_tolerance_mm: args.position_tolerance_mm,
        orientation_tolerance_deg: args.orientation_tolerance_deg,
        max_iterations: args.max_iterations,
        inverse: args.damping_mm.map_or(Inverse::Greville, |lambda| Inverse::Damped { lambda }),
        max_step_deg: args.max_step_deg.is_finite().then_some(args.max_step_deg),
        ..IkOptions::default()
    };
    let s = robot.ik_numeric(target, seed, &options)?.into_result()?;
    Ok(Answer::One {
        q: s.q,
        position_error_mm: s.position_error_mm,
        orientation_error_deg: s.orientation_error_deg,
        iterations: s.iterations,
    })
}

fn label(s: &AnalyticSolution) -> String {
    let c = s.configuration;
    let shoulder = if c.shoulder == Shoulder::Front { "front" } else { "back" };
    let elbow = if c.elbow == Elbow::Up { "up" } else { "down" };
    let wrist = if c.wrist == Wrist::NoFlip { "noflip" } else { "flip" };
    format!("{shoulder}/{elbow}/{wrist}")
}

fn write_answer(robot: &Robot, answer: &Answer, args: &IkArgs, out: &mut impl Write) -> Result<()> {
    let json = match answer {
        Answer::One { q, position_error_mm, orientation_error_deg, iterations } => IkJson::One {
            ok: true,
            q_deg: q.map(f64::to_degrees),
            position_error_mm: *position_error_mm,
            orientation_error_deg: *orientation_error_deg,
            iterations: *iterations,
        },
        Answer::All(solutions) => IkJson::All {
            ok: true,
            solutions_deg: solutions.iter().map(|s| s.q.map(f64::to_degrees)).collect(),
            configurations: solutions.iter().map(label).collect(),
        },
    };
    if args.json {
        serde_json::to_writer(&mut *out, &json).into_diagnostic()?;
        return writeln!(out).into_diagnostic();
    }
    match answer {
        Answer::One { q, position_error_mm, orientation_error_deg, iterations } => {
            writeln!(out, "q    {} °", format::joints_line(&q.map(f64::to_degrees))).into_diagnostic()?;
            writeln!(out, "TCP  {}", format::pose_line(&robot.tcp_pose(q))).into_diagnostic()?;
            writeln!(out, "error {position_error_mm:.4} mm, {orientation_error_deg:.4} °, {iterations} iterations")
                .into_diagnostic()
        }
        Answer::All(solutions) => {
            writeln!(out, "{} solutions within the joint limits:", solutions.len()).into_diagnostic()?;
            for s in solutions {
                writeln!(out, "  {:<18} {}", label(s), format::joints_line(&s.q.map(f64::to_degrees)))
                    .into_diagnostic()?;
            }
            Ok(())
        }
    }
}
