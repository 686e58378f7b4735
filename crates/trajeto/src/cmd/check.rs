//! `trajeto check TRAJ.ref [--cell CELL.toml] [--tests LIST|all] [--safety S] [--engine …]`:
//! every point of a trajectory through the collision tests. Exit code 4 when anything
//! collides.

use std::path::{Path, PathBuf};

use clap::Args;
use miette::{IntoDiagnostic, Result, WrapErr};
use serde::Serialize;
use trajeto_plan::report::CollisionInterval;
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{CheckOptions, check_trajectory};
use trajeto_scene::{Cell, Checker, CollisionTest, LegacyCellNames};

use crate::Outcome;
use crate::cmd::trajectory::read;

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The trajectory (.ref).
    trajectory: PathBuf,
    /// The cell; without it, the cell the trajectory's header names (files beside the .ref).
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Robot, when the cell comes from the header (a .ref does not name it).
    #[arg(long, default_value = "manutec-r3")]
    robot: String,
    /// Comma-separated tests: limits, robot/robot, robot/tool, robot/panel, robot/module,
    /// robot/environment, tool/panel, tool/module, tool/environment, all.
    #[arg(long, default_value = "all")]
    tests: String,
    /// Safety margin added to every test, mm.
    #[arg(long, default_value_t = 0.05)]
    safety: f64,
    #[arg(long, default_value = "thesis")]
    engine: String,
    /// Also write the trajectory with its colliding points marked (for `plot`).
    #[arg(long)]
    mark: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct CheckJson<'a> {
    checked_points: usize,
    collisions: &'a [CollisionInterval],
}

/// The cell a `.ref` header names, its files looked up beside the trajectory.
pub fn cell_from_header(header: &Header, robot: &str, trajectory: &Path) -> Result<Cell> {
    let name = |v: &Option<String>| v.clone().unwrap_or_default();
    let names = LegacyCellNames {
        module: name(&header.actuation_module),
        panel: name(&header.panel),
        obstacles: name(&header.obstacles),
        tool: name(&header.tool),
        mobile_base: name(&header.mobile_base),
    };
    let dir = trajectory.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Cell::from_legacy_names(robot, &names, dir).into_diagnostic().wrap_err("the cell named in the trajectory's header")
}

#[allow(clippy::print_stdout)]
pub fn run(args: CheckArgs) -> Result<Outcome> {
    let trajectory = read(&args.trajectory)?;
    let cell = match &args.cell {
        Some(path) => Cell::load(path).into_diagnostic()?,
        None => cell_from_header(&trajectory.header, &args.robot, &args.trajectory)?,
    };
    if !(args.safety.is_finite() && args.safety >= 0.0) {
        return Err(miette::miette!("--safety must be a non-negative number of mm"));
    }
    let robot = cell.robot().into_diagnostic()?;
    let options = CheckOptions {
        tests: CollisionTest::parse_list(&args.tests).into_diagnostic()?,
        safety_mm: args.safety,
        engine: args.engine.parse().into_diagnostic()?,
    };
    let checker = Checker::new(&robot, &cell);
    let points: Vec<_> = trajectory.points_rad().collect();
    let result = check_trajectory(&checker, &points, &options);
    if let Some(mark) = &args.mark {
        let marked = Trajectory::with_colliding(
            trajectory.header.clone(),
            trajectory.points_deg().to_vec(),
            result.colliding.clone(),
        )
        .ok_or_else(|| miette::miette!("internal: one flag per point"))?;
        marked.write_ref(mark).into_diagnostic()?;
    }
    if args.json {
        let json = CheckJson { checked_points: result.checked_points, collisions: &result.intervals };
        println!("{}", serde_json::to_string(&json).into_diagnostic()?);
    } else {
        println!(
            "{} points checked ({} engine, safety {} mm)",
            result.checked_points,
            options.engine.name(),
            options.safety_mm
        );
        if result.intervals.is_empty() {
            println!("no collision");
        }
        for i in &result.intervals {
            let distance = i.min_distance_mm.map(|d| format!(", min distance {d:.3} mm")).unwrap_or_default();
            println!("{:<18} points {:>6} – {:<6} {}{distance}", i.test, i.first, i.last, i.parts.join(" × "));
        }
    }
    Ok(if result.intervals.is_empty() { Outcome::Success } else { Outcome::Collision })
}
