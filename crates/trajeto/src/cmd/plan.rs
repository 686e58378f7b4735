//! `trajeto plan TASK.toml -o OUT.ref [--report R.json] [--esp OUT.esp] [--csv OUT.csv]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use trajeto_plan::timing::JointLimits;
use trajeto_plan::trajectory::{Header, SpatialTrace, Trajectory, write_atomically};
use trajeto_plan::{CheckOptions, PlanOptions, PlanReport, Task, check_trajectory, plan};
use trajeto_scene::{Cell, Checker, CollisionTest, Engine, Role};

use crate::Outcome;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Task program (TOML).
    task: PathBuf,
    /// Joint trajectory to write (.ref).
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the report as JSON.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Also write the TCP's spatial trace (.esp).
    #[arg(long)]
    esp: Option<PathBuf>,
    /// Also write a time-stamped CSV (synchronised trapezoidal timing from the joints' limits).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Keep only the converged joints of each intermediate pose, not every iteration.
    #[arg(long)]
    converged_only: bool,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Safety margin of the automatic collision tests, mm (the thesis's Trajeto used 0.05).
    #[arg(long, default_value_t = 0.05)]
    safety: f64,
    /// Collision engine of the automatic tests: thesis or exact.
    #[arg(long, default_value = "thesis")]
    engine: String,
}

#[allow(clippy::print_stdout)]
pub fn run(args: PlanArgs) -> Result<Outcome> {
    let task = Task::from_file(&args.task).into_diagnostic()?;
    let mut robot = task.load_robot().into_diagnostic().wrap_err_with(|| format!("{}: robot", args.task.display()))?;
    let engine: Engine = args.engine.parse().into_diagnostic()?;
    if !(args.safety.is_finite() && args.safety >= 0.0) {
        return Err(miette!("--safety must be a non-negative number of mm"));
    }
    let cell = match &task.cell {
        Some(path) => {
            let cell = Cell::load(path).into_diagnostic()?;
            let cell_robot = cell.robot().into_diagnostic()?;
            if cell_robot.name != robot.name {
                return Err(miette!(
                    "{}: the task's robot is `{}` but its cell {} is for `{}`",
                    args.task.display(),
                    robot.name,
                    path.display(),
                    cell_robot.name
                ));
            }
            cell.apply_to(&mut robot);
            cell
        }
        None => Cell::empty(robot.name.clone()),
    };
    let options = PlanOptions { converged_only: args.converged_only, ..PlanOptions::default() };

    let total: usize = task.segments.iter().map(|s| s.parameters.divisions).sum();
    let bar = progress_bar(total as u64);
    let planned = plan(&robot, &task, &options, &mut |done, _| bar.set_position(done as u64))
        .into_diagnostic()
        .wrap_err_with(|| format!("{}", args.task.display()))?;
    bar.finish_and_clear();

    // robot/robot always, as the thesis's Trajeto (§8.5.1); with a cell, every test against
    // its objects. Joint limits are the planner's own job.
    let mut tests = vec![CollisionTest::RobotRobot];
    if task.cell.is_some() {
        tests.extend(CollisionTest::EVERY.into_iter().filter(|t| t.involves_cell()));
    }
    let checker = Checker::new(&robot, &cell);
    let check = check_trajectory(&checker, &planned.points, &CheckOptions { tests, safety_mm: args.safety, engine });

    let mut report = PlanReport::new(&planned);
    report.add_collisions(&check.intervals);
    let mut header = header_for(&cell, trajectory_name(&args.output), &args.output);
    header.incomplete = !report.complete;
    let trajectory = Trajectory::from_radians(header, &planned.points);
    let trajectory =
        Trajectory::with_colliding(trajectory.header.clone(), trajectory.points_deg().to_vec(), check.colliding)
            .ok_or_else(|| miette!("internal: one collision flag per point"))?;
    trajectory.write_ref(&args.output).into_diagnostic()?;
    if let Some(esp) = &args.esp {
        SpatialTrace::of(&trajectory, &robot).write_esp(esp).into_diagnostic()?;
    }
    if let Some(csv) = &args.csv {
        let limits = JointLimits::of(&robot).into_diagnostic()?;
        trajectory.write_csv(&limits, csv).into_diagnostic()?;
    }
    if let Some(path) = &args.report {
        write_json(path, &report)?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&report).into_diagnostic()?);
    } else {
        print!("{}", report.table());
    }
    Ok(if report.complete { Outcome::Success } else { Outcome::Incomplete })
}

/// The legacy header: the trajectory's name and the definition files of the cell's roles,
/// relative to the trajectory's directory, so that `check` and the simulator find the cell
/// from the trajectory alone. The legacy layout has one slot per role: the first object of
/// each role read from a `.def` file is named (inline objects have no file to name).
fn header_for(cell: &Cell, name: String, output: &Path) -> Header {
    let dir = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let file = |role: Role| {
        cell.with_role(role)
            .find(|o| o.object.provenance.def_name.is_some())
            .map(|o| relative_path(dir, &o.object.provenance.file).display().to_string())
    };
    Header {
        name: Some(name),
        actuation_module: file(Role::Module),
        panel: file(Role::Panel),
        obstacles: file(Role::Obstacle),
        tool: file(Role::Tool),
        mobile_base: file(Role::MobileBase),
        ..Header::default()
    }
}

/// `target` as seen from `dir` (`../cells/x.def`), or absolute when either cannot be resolved.
fn relative_path(dir: &Path, target: &Path) -> PathBuf {
    let (Ok(from), Ok(to)) = (dir.canonicalize(), target.canonicalize()) else {
        return target.to_path_buf();
    };
    let common = from.components().zip(to.components()).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in from.components().skip(common) {
        out.push("..");
    }
    out.extend(to.components().skip(common));
    out
}

/// The trajectory's name in its header: the output file's stem.
fn trajectory_name(output: &Path) -> String {
    output.file_stem().map_or_else(|| "trajeto".to_string(), |s| s.to_string_lossy().into_owned())
}

/// A progress bar on a terminal's standard error; hidden when it is not a terminal.
pub fn progress_bar(total: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    if let Ok(style) = ProgressStyle::with_template("{msg:>8} [{bar:40}] {pos}/{len} poses ({eta})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("planning");
    bar
}

/// Writes `value` as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_atomically(path, |out| {
        serde_json::to_writer_pretty(&mut *out, value).map_err(std::io::Error::other)?;
        out.write_all(b"\n")
    })
    .map_err(|e| miette!("{}: {e}", path.display()))
}
