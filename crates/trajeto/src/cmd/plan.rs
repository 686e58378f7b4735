//! `trajeto plan TASK.toml -o OUT.ref [--report R.json] [--esp OUT.esp] [--csv OUT.csv]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use trajeto_plan::timing::JointLimits;
use trajeto_plan::trajectory::{Header, SpatialTrace, Trajectory, write_atomically};
use trajeto_plan::{PlanOptions, PlanReport, Task, plan};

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
}

#[allow(clippy::print_stdout)]
pub fn run(args: PlanArgs) -> Result<Outcome> {
    let task = Task::from_file(&args.task).into_diagnostic()?;
    let robot = task.load_robot().into_diagnostic().wrap_err_with(|| format!("{}: robot", args.task.display()))?;
    let options = PlanOptions { converged_only: args.converged_only, ..PlanOptions::default() };

    let total: usize = task.segments.iter().map(|s| s.parameters.divisions).sum();
    let bar = progress_bar(total as u64);
    let planned = plan(&robot, &task, &options, &mut |done, _| bar.set_position(done as u64))
        .into_diagnostic()
        .wrap_err_with(|| format!("{}", args.task.display()))?;
    bar.finish_and_clear();

    let report = PlanReport::new(&planned);
    let mut header = Header::named(trajectory_name(&args.output));
    header.incomplete = !report.complete;
    let trajectory = Trajectory::from_radians(header, &planned.points);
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
