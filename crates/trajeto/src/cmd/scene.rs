//! `trajeto scene compile | show | render | collide` (the thesis's Obstáculo).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use miette::{IntoDiagnostic, Result, miette};
use trajeto_kin::{Pose, Robot};
use trajeto_scene::{
    Cell, CellObject, Drawing, EnvironmentData, Object, RenderOptions, Role, View, collide_objects, read_def,
};

use crate::Outcome;
use crate::cmd::plan::write_json;
use crate::input;

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Place every primitive in the world with its envelope and provenance (the thesis's .obs), as JSON.
    Compile(CompileArgs),
    /// Each part's pose relative to its file and to the world ("Dados do meio ambiente").
    Show(ShowArgs),
    /// Draw the plan, face, left and isometric views as SVG.
    Render(RenderArgs),
    /// Whether two objects, each at its own file's pose, collide.
    Collide(CollideArgs),
}

#[derive(Debug, Args)]
pub struct CompileArgs {
    /// A cell (.toml) or a definition file (.def).
    input: PathBuf,
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// A cell (.toml) or a definition file (.def).
    input: PathBuf,
    /// Also the poses in the world.
    #[arg(long)]
    world: bool,
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A cell (.toml) or a definition file (.def).
    input: PathBuf,
    /// Views to draw: plan (looking down −z), face (along +x), left (along −y), iso.
    #[arg(long, value_delimiter = ',', default_value = "plan,face,left,iso")]
    view: Vec<String>,
    /// Draw this robot (a cell's own robot is drawn anyway).
    #[arg(long)]
    robot: Option<String>,
    /// Joints (deg) to draw the robot at; its home by default.
    #[arg(long, num_args = 6, allow_negative_numbers = true)]
    joints: Option<Vec<f64>>,
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(Debug, Args)]
pub struct CollideArgs {
    a: PathBuf,
    b: PathBuf,
    /// Safety margin, mm, added to every test.
    #[arg(long, default_value_t = 0.0)]
    safety: f64,
    #[arg(long, default_value = "thesis")]
    engine: String,
    #[arg(long)]
    json: bool,
}

/// A cell file, or a single definition file as a cell of one obstacle.
fn load_scene(path: &Path) -> Result<Cell> {
    if !is_def(path) {
        return Cell::load(path).into_diagnostic();
    }
    let object = read_def(path).into_diagnostic()?;
    let mut cell = Cell::empty("manutec-r3");
    cell.objects.push(CellObject { role: Role::Obstacle, object, mount: Pose::IDENTITY });
    Ok(cell)
}

fn is_def(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("def"))
}

#[allow(clippy::print_stdout)]
pub fn run(command: SceneCommand) -> Result<Outcome> {
    match command {
        SceneCommand::Compile(args) => {
            let cell = load_scene(&args.input)?;
            let compiled = cell.compile();
            write_json(&args.output, &compiled)?;
            println!("{} primitives: {}", compiled.parts.len(), args.output.display());
        }
        SceneCommand::Show(args) => {
            let data = if is_def(&args.input) {
                EnvironmentData::of_object(&read_def(&args.input).into_diagnostic()?, &Pose::IDENTITY)
            } else {
                let cell = Cell::load(&args.input).into_diagnostic()?;
                let robot = cell.robot().into_diagnostic()?;
                EnvironmentData::of_cell(&cell, &robot.flange_pose(&robot.home))
            };
            if args.json {
                println!("{}", serde_json::to_string(&data).into_diagnostic()?);
                return Ok(Outcome::Success);
            }
            let pose = |p: &trajeto_scene::PoseData| {
                let v: Vec<String> = p.xyz_mm.iter().chain(&p.rpy_deg).map(|n| format!("{:9.2}", n.0)).collect();
                v.join(" ")
            };
            let header = "      x mm      y mm      z mm       ψ °       θ °       φ °";
            println!("{:<24} {:<9} {:<14} {header}", "part", "kind", "file");
            for p in &data.parts {
                println!(
                    "{:<24} {:<9} {:<14} {}",
                    p.name,
                    format!("{:?}", p.kind).to_lowercase(),
                    p.file,
                    pose(&p.local)
                );
                if args.world {
                    println!("{:<24} {:<9} {:<14} {}", "", "", "  in the world", pose(&p.world));
                }
            }
        }
        SceneCommand::Render(args) => {
            let views: Vec<View> = args
                .view
                .iter()
                .map(|v| {
                    if v.eq_ignore_ascii_case("iso") {
                        Ok(View::Isometric)
                    } else {
                        v.parse::<View>().into_diagnostic()
                    }
                })
                .collect::<Result<_>>()?;
            let cell = load_scene(&args.input)?;
            let robot = match (&args.robot, is_def(&args.input)) {
                (Some(name), _) => {
                    let mut r = Robot::load(name).into_diagnostic()?;
                    if !is_def(&args.input) {
                        cell.apply_to(&mut r);
                    }
                    Some(r)
                }
                (None, false) => Some(cell.robot().into_diagnostic()?),
                (None, true) => None,
            };
            let drawing = match &robot {
                Some(r) => {
                    let q = match &args.joints {
                        Some(q) => input::joints(r, q, false, "--joints")?,
                        None => r.home,
                    };
                    Drawing::of_cell(&cell, Some((r, &q)))
                }
                None if args.joints.is_some() => return Err(miette!("--joints needs --robot")),
                None => Drawing::of_cell(&cell, None),
            };
            let svg = drawing.to_svg(&views, &RenderOptions::default());
            trajeto_plan::trajectory::write_atomically(&args.output, |w| w.write_all(svg.as_bytes()))
                .map_err(|e| miette!("{}: {e}", args.output.display()))?;
            println!("{}", args.output.display());
        }
        SceneCommand::Collide(args) => {
            let engine = args.engine.parse().into_diagnostic()?;
            if !(args.safety.is_finite() && args.safety >= 0.0) {
                return Err(miette!("--safety must be a non-negative number of mm"));
            }
            let (a, b): (Object, Object) = (read_def(&args.a).into_diagnostic()?, read_def(&args.b).into_diagnostic()?);
            let result = collide_objects(&a, &b, args.safety, engine);
            if args.json {
                println!("{}", serde_json::to_string(&result).into_diagnostic()?);
            } else {
                if result.collide {
                    println!("collide: {} part pairs", result.pairs.len());
                    for [p, q] in &result.pairs {
                        println!("  {p}  ×  {q}");
                    }
                } else {
                    println!("free");
                }
                if let Some(d) = result.distance_mm {
                    println!("minimum distance {d:.3} mm");
                }
            }
            return Ok(if result.collide { Outcome::Collision } else { Outcome::Success });
        }
    }
    Ok(Outcome::Success)
}
