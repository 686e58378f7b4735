//! `trajeto check TRAJ.ref [--cell CELL.toml] [--tests LIST|all] [--safety S] [--engine …]`:
//! every point of a trajectory through the collision tests. Exit code 4 when anything
//! collides.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use serde::Serialize;
use trajeto_app::{Given, Project, check, save_trajectory};
use trajeto_io::Disk;
use trajeto_plan::report::CollisionInterval;
use trajeto_plan::trajectory::{RefStyle, Trajectory};
use trajeto_plan::{CheckOptions, Job};
use trajeto_scene::CollisionTest;

use crate::Outcome;
use crate::args::{RobotChoice, Tests, TrajectoryInput};
use crate::error::{CliError, CliResult};
use crate::format::{count, verdict};
use crate::output::Out;

#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    input: TrajectoryInput,
    /// The cell (.toml); without it, the cell the trajectory's header names.
    #[arg(long, value_name = "CELL.toml")]
    cell: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotChoice,
    #[command(flatten)]
    tests: Tests,
    /// Also write the trajectory with its colliding points marked ` *` (for `plot`).
    #[arg(long, value_name = "OUT.ref")]
    mark: Option<PathBuf>,
    /// `{"checked_points": n, "collisions": [intervals]}` instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct CheckJson<'a> {
    checked_points: usize,
    collisions: &'a [CollisionInterval],
}

pub fn run(args: CheckArgs, out: &mut Out) -> CliResult<Outcome> {
    let path = &args.input.trajectory;
    let source = Arc::new(Disk::unbounded());
    let trajectory = Trajectory::read_ref_from(source.as_ref(), path)?;
    let only_limits = args.tests.tests.iter().all(|t| *t == CollisionTest::Limits);
    let given = Given {
        robot: args.robot.robot.as_deref(),
        tip: args.robot.tip.as_deref(),
        cell: args.cell.as_deref(),
        needs_cell: !only_limits,
    };
    let project = Project::for_trajectory(source, &trajectory, path, given)?;
    let options = CheckOptions {
        tests: args.tests.tests.clone(),
        safety_mm: args.tests.margin.safety,
        engine: args.tests.margin.engine,
    };
    options.validate().map_err(|e| CliError::usage(e.to_string()))?;
    let result = check(&project, &trajectory, &options, &mut Job::unattended())?;
    if let Some(mark) = &args.mark {
        let mut marked = trajectory.clone();
        let _ = marked.set_colliding(result.colliding.clone());
        save_trajectory(&project, &marked, mark, RefStyle::Marked, &[("trajectory", path)])?;
    }
    if args.json {
        let json = CheckJson { checked_points: result.checked_points, collisions: &result.intervals };
        writeln!(out, "{}", serde_json::to_string(&json)?)?;
    } else {
        writeln!(
            out,
            "{} checked ({} engine, safety {} mm)",
            count(result.checked_points, "point"),
            options.engine.name(),
            options.safety_mm
        )?;
        if result.intervals.is_empty() {
            writeln!(out, "{}", if only_limits { "every point within the joint limits" } else { "no collision" })?;
        }
        for i in &result.intervals {
            writeln!(
                out,
                "{:<18} points {:>6} – {:<6} {}{}",
                i.test.name(),
                i.first,
                i.last,
                i.parts.join(" × "),
                verdict(i)
            )?;
        }
    }
    Ok(if result.intervals.is_empty() { Outcome::Success } else { Outcome::Collision })
}
