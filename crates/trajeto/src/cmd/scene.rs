//! `trajeto scene compile | show | render | collide` (the thesis's Obstáculo).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use serde::Serialize;
use trajeto_app::{Project, is_def, stage_json};
use trajeto_io::{Disk, Outputs};
use trajeto_kin::{PoseData, Robot};
use trajeto_scene::{
    Drawing, Engine, EnvironmentData, ObjectCollision, RenderOptions, View, collide_objects, read_def,
};

use crate::Outcome;
use crate::args::{Margin, view};
use crate::error::{CliError, CliResult};
use crate::format::{count, exact_verdict};
use crate::input;
use crate::output::Out;

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Place every primitive in the world with its envelope and provenance (the thesis's .obs), as JSON.
    Compile(CompileArgs),
    /// Each part's pose relative to its file and to the world ("Dados do meio ambiente").
    Show(ShowArgs),
    /// Draw the plan, face, left and isometric views as SVG.
    Render(RenderArgs),
    /// Whether two objects, each at its own file's pose, collide (exit code 4 when they do).
    Collide(CollideArgs),
}

#[derive(Debug, Args)]
pub struct CompileArgs {
    /// A cell (.toml) or a definition file (.def).
    #[arg(value_name = "CELL.toml|FILE.def")]
    input: PathBuf,
    /// The compiled cell (.json).
    #[arg(short, long, value_name = "OUT.json")]
    output: PathBuf,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// A cell (.toml) or a definition file (.def).
    #[arg(value_name = "CELL.toml|FILE.def")]
    input: PathBuf,
    /// Also the poses in the world.
    #[arg(long)]
    world: bool,
    /// Every part as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A cell (.toml) or a definition file (.def).
    #[arg(value_name = "CELL.toml|FILE.def")]
    input: PathBuf,
    /// Views to draw: plan (looking down −z), face (along +x), left (along −y), iso (or
    /// isometric).
    #[arg(long, value_delimiter = ',', default_value = "plan,face,left,iso", value_parser = view())]
    view: Vec<View>,
    /// Draw this robot (a cell's own robot is drawn anyway): a built-in name or a file.
    #[arg(long, value_name = "NAME|FILE")]
    robot: Option<String>,
    /// A URDF robot's last link, instead of the leaf reached through the most movable joints.
    #[arg(long, value_name = "LINK", requires = "robot")]
    tip: Option<String>,
    /// Joints (deg) to draw the robot at; its home by default.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_name = "Q_DEG")]
    joints: Option<Vec<f64>>,
    /// The drawing (.svg).
    #[arg(short, long, value_name = "OUT.svg")]
    output: PathBuf,
}

#[derive(Debug, Args)]
pub struct CollideArgs {
    /// The first object (.def).
    #[arg(value_name = "A.def")]
    a: PathBuf,
    /// The second object (.def).
    #[arg(value_name = "B.def")]
    b: PathBuf,
    #[command(flatten)]
    margin: Margin,
    /// The verdict, the part pairs and the distance as JSON.
    #[arg(long)]
    json: bool,
}

/// `scene collide --json`: the verdict, and the exact distance where the thesis's engine
/// reports contact.
#[derive(Serialize)]
struct CollideJson<'a> {
    #[serde(flatten)]
    result: &'a ObjectCollision,
    #[serde(skip_serializing_if = "Option::is_none")]
    exact_distance_mm: Option<f64>,
}

/// Outputs checked against the input before any work.
fn claim(input: &Path, what: &str, output: &Path) -> CliResult<Outputs> {
    let mut outputs = Outputs::new();
    outputs.input("input", input);
    outputs.claim(what, output)?;
    Ok(outputs)
}

pub fn run(command: SceneCommand, out: &mut Out) -> CliResult<Outcome> {
    let disk = Disk::unbounded();
    match command {
        SceneCommand::Compile(args) => {
            let mut outputs = claim(&args.input, "compiled cell", &args.output)?;
            let compiled = Project::open_scene(&disk, &args.input)?.compile();
            stage_json(&mut outputs, &args.output, &compiled)?;
            outputs.commit()?;
            writeln!(out, "{}: {}", count(compiled.parts.len(), "primitive"), args.output.display())?;
        }
        SceneCommand::Show(args) => {
            let data = if is_def(&args.input) {
                EnvironmentData::of_object(&read_def(&args.input)?, &trajeto_kin::Pose::IDENTITY)
            } else {
                let cell = Project::open_scene(&disk, &args.input)?;
                let robot = cell.robot()?;
                EnvironmentData::of_cell(&cell, &robot.flange_pose(&robot.home()))
            };
            if args.json {
                writeln!(out, "{}", serde_json::to_string(&data)?)?;
                return Ok(Outcome::Success);
            }
            let pose = |p: &PoseData| {
                let v: Vec<String> = p.xyz_mm.iter().chain(&p.rpy_deg).map(|n| format!("{:9.2}", n.0)).collect();
                v.join(" ")
            };
            let header = "      x mm      y mm      z mm       ψ °       θ °       φ °";
            writeln!(out, "{:<40} {:<9} {:<14} {header}", "part", "kind", "file")?;
            for p in &data.parts {
                let kind = format!("{:?}", p.kind).to_lowercase();
                writeln!(out, "{:<40} {:<9} {:<14} {}", p.path, kind, p.file, pose(&p.local))?;
                if args.world {
                    writeln!(out, "{:<40} {:<9} {:<14} {}", "", "", "  in the world", pose(&p.world))?;
                }
            }
        }
        SceneCommand::Render(args) => {
            if !args.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
                return Err(CliError::usage(format!("{}: the drawing is SVG: name it .svg", args.output.display())));
            }
            let outputs = claim(&args.input, "drawing", &args.output)?;
            let cell = Project::open_scene(&disk, &args.input)?;
            let robot = match (&args.robot, cell.robot.is_some()) {
                (Some(name), _) => {
                    Some(Robot::load_with_tip(&disk, name, args.tip.as_deref())?.with_mounting(cell.mounting))
                }
                (None, true) => Some(cell.robot()?),
                (None, false) => None,
            };
            let drawing = match &robot {
                Some(r) => {
                    let q = match &args.joints {
                        Some(q) => input::joints(r, q, false, "--joints").map_err(CliError::usage)?,
                        None => r.home(),
                    };
                    Drawing::of_cell(&cell, Some((r, &q)))
                }
                None if args.joints.is_some() => return Err(CliError::usage("--joints needs --robot")),
                None => Drawing::of_cell(&cell, None),
            };
            let svg = drawing.to_svg(&args.view, &RenderOptions::default())?;
            let mut outputs = outputs;
            outputs.stage(&args.output, |w| w.write_all(svg.as_bytes()))?;
            outputs.commit()?;
            writeln!(out, "{}", args.output.display())?;
        }
        SceneCommand::Collide(args) => {
            let (a, b) = (read_def(&args.a)?, read_def(&args.b)?);
            let Margin { safety, engine } = args.margin;
            let result = collide_objects(&a, &b, safety, engine);
            // Where the conservative envelopes report contact, the exact geometry tells a real
            // contact from their margin.
            let exact_distance_mm = (result.collide && engine == Engine::Thesis)
                .then(|| collide_objects(&a, &b, safety, Engine::Exact).distance_mm)
                .flatten();
            if args.json {
                writeln!(out, "{}", serde_json::to_string(&CollideJson { result: &result, exact_distance_mm })?)?;
            } else {
                if result.collide {
                    writeln!(out, "collide: {}", count(result.pairs.len(), "part pair"))?;
                    for [p, q] in &result.pairs {
                        writeln!(out, "  {p}  ×  {q}")?;
                    }
                } else {
                    writeln!(out, "free")?;
                }
                if let Some(d) = exact_distance_mm {
                    writeln!(out, "{}", exact_verdict(d, d <= safety))?;
                }
                if let Some(d) = result.distance_mm {
                    writeln!(out, "minimum distance {d:.3} mm")?;
                }
            }
            return Ok(if result.collide { Outcome::Collision } else { Outcome::Success });
        }
    }
    Ok(Outcome::Success)
}
