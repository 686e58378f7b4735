//! `trajeto plan TASK.toml -o OUT.ref [--report R.json] [--esp OUT.esp] [--csv OUT.csv]`.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use trajeto_app::{PlanOutputs, PlanSettings, Project, plan_task};
use trajeto_io::Disk;
use trajeto_plan::trajectory::RefStyle;
use trajeto_plan::{CancelToken, Job, Limits, PlanOptions, Progress, Task};

use crate::Outcome;
use crate::args::Margin;
use crate::error::{CliError, CliResult};
use crate::format::report_table;
use crate::output::Out;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Task program (TOML; see `crates/plan/src/task.rs` for its format).
    #[arg(value_name = "TASK.toml")]
    task: PathBuf,
    /// Joint trajectory to write (.ref, the thesis's layout).
    #[arg(short, long, value_name = "OUT.ref")]
    output: PathBuf,
    /// Also write the report as JSON.
    #[arg(long, value_name = "REPORT.json")]
    report: Option<PathBuf>,
    /// Also write the TCP's spatial trace (.esp).
    #[arg(long, value_name = "OUT.esp")]
    esp: Option<PathBuf>,
    /// Also write a time-stamped CSV (synchronised trapezoidal timing from the joints' limits).
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Keep only the converged joints of each intermediate pose, not every iteration.
    #[arg(long)]
    converged_only: bool,
    /// Mark colliding points in the .ref and .esp with a trailing ` *` (an extension: the
    /// thesis's files have exactly six columns, and a reader that scans six numbers a row
    /// stops at a mark). The intervals are in the report either way.
    #[arg(long)]
    mark: bool,
    /// Most points the plan may store before it stops with an error (a guard against a task
    /// that would fill the memory).
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_points)]
    max_points: usize,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    margin: Margin,
}

pub fn run(args: PlanArgs, out: &mut Out) -> CliResult<Outcome> {
    let outputs = PlanOutputs {
        trajectory: args.output.clone(),
        spatial: args.esp.clone(),
        csv: args.csv.clone(),
        report: args.report.clone(),
        style: if args.mark { RefStyle::Marked } else { RefStyle::Legacy },
    };
    let claimed = outputs.claim(&args.task)?;
    let source = Arc::new(Disk::unbounded());
    let task_file = args.task.display().to_string();
    let task = Task::load_from(source.as_ref(), &args.task)?;
    let project = Project::for_task(source, &task, &task_file)?;
    let options = PlanOptions { converged_only: args.converged_only, ..PlanOptions::default() };
    let limits = Limits { max_points: args.max_points, ..Limits::default() };
    limits.validate().map_err(|e| CliError::usage(e.to_string()))?;

    let bar = progress_bar(task.total_divisions() as u64);
    let shown = bar.clone();
    let mut job = Job::new(limits, CancelToken::new(), move |progress| {
        if let Progress::Step { done, .. } = progress {
            shown.set_position(done as u64);
        }
        ControlFlow::Continue(())
    });
    let name = trajectory_name(&args.output);
    let settings = PlanSettings { plan: options, safety_mm: args.margin.safety, engine: args.margin.engine };
    let planned = plan_task(&project, &task, &settings, &name, &mut job)?;
    bar.finish_and_clear();
    if let Some(stop) = planned.plan.stopped {
        return Err(CliError::message(format!(
            "{}: planning stopped after {} points: {stop}; nothing was written (check the task's divisions, \
             max_iterations and unreachable, or raise --max-points)",
            args.task.display(),
            planned.plan.points.len()
        )));
    }
    outputs.save(claimed, &project, &planned)?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&planned.report)?)?;
    } else {
        write!(out, "{}", report_table(&planned.report))?;
    }
    Ok(if planned.report.complete { Outcome::Success } else { Outcome::Incomplete })
}

/// The trajectory's name in its header: the output file's stem.
pub fn trajectory_name(output: &std::path::Path) -> String {
    output.file_stem().map_or_else(|| "trajeto".to_string(), |s| s.to_string_lossy().into_owned())
}

/// A progress bar on a terminal's standard error; hidden when it is not a terminal.
fn progress_bar(total: u64) -> ProgressBar {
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
