//! Plan, then check, then mark: what `trajeto plan`, the console's Trajeto page and the
//! controller's moves all do with a task.

use std::path::{Path, PathBuf};

use serde::Serialize;
use trajeto_io::Outputs;
use trajeto_plan::timing::JointLimits;
use trajeto_plan::trajectory::{Header, RefStyle, SpatialTrace, Trajectory};
use trajeto_plan::{
    CheckOptions, DEFAULT_SAFETY_MM, Job, Plan, PlanOptions, PlanReport, Task, TrajectoryCheck, check_trajectory, plan,
};
use trajeto_scene::Engine;

use crate::{AppError, Project};

/// A task planned in its project: the plan, its collision check, the report with the
/// collisions filed under their segments, and the trajectory with its colliding points
/// flagged.
#[derive(Debug, Clone)]
pub struct Planned {
    pub plan: Plan,
    pub check: TrajectoryCheck,
    pub report: PlanReport,
    /// Named `name`; its header's links are set when it is saved.
    pub trajectory: Trajectory,
}

/// How a task is planned and checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSettings {
    pub plan: PlanOptions,
    /// The automatic collision tests' margin, mm. Default [`DEFAULT_SAFETY_MM`].
    pub safety_mm: f64,
    /// Default the thesis's.
    pub engine: Engine,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self { plan: PlanOptions::default(), safety_mm: DEFAULT_SAFETY_MM, engine: Engine::Thesis }
    }
}

/// Plans `task` for `project`'s robot, then checks every point with the project's automatic
/// tests (see [`Project::automatic_tests`]); the trajectory is named `name`. The job's
/// progress and limits cover the planning; a stopped plan is returned as far as it went (see
/// [`Plan::stopped`]), checked as far as it went.
pub fn plan_task(
    project: &Project,
    task: &Task,
    settings: &PlanSettings,
    name: &str,
    job: &mut Job,
) -> Result<Planned, AppError> {
    let check_options =
        CheckOptions { tests: project.automatic_tests(), safety_mm: settings.safety_mm, engine: settings.engine };
    check_options.validate()?;
    let planned = plan(project.robot(), task, &settings.plan, job)?;
    let check = check_trajectory(project.checker(), &planned.points, &check_options, &mut Job::unattended())?;
    let mut report = PlanReport::new(&planned);
    report.add_collisions(&check.intervals);
    let mut header = Header::named(name);
    header.incomplete = !report.complete;
    let mut trajectory = Trajectory::from_radians(header, &planned.points);
    // The check covers every point (it runs unattended), so there is one flag per point.
    let _ = trajectory.set_colliding(check.colliding.clone());
    Ok(Planned { plan: planned, check, report, trajectory })
}

/// Checks every point of `trajectory` in `project` (`trajeto check`, Simula's "check whole
/// trajectory").
pub fn check(
    project: &Project,
    trajectory: &Trajectory,
    options: &CheckOptions,
    job: &mut Job,
) -> Result<TrajectoryCheck, AppError> {
    let points: Vec<_> = trajectory.points_rad().collect();
    Ok(check_trajectory(project.checker(), &points, options, job)?)
}

/// Where a plan's results go: the trajectory, and optionally its spatial trace, a timed CSV
/// and the JSON report. Every path is checked against the task and the others before the
/// planning starts ([`PlanOutputs::claim`]), and all are put in place together at the end.
#[derive(Debug, Clone, Default)]
pub struct PlanOutputs {
    pub trajectory: PathBuf,
    pub spatial: Option<PathBuf>,
    pub csv: Option<PathBuf>,
    pub report: Option<PathBuf>,
    /// Default the thesis's six columns; [`RefStyle::Marked`] appends ` *` to colliding rows.
    pub style: RefStyle,
}

impl PlanOutputs {
    /// Refuses an output that is the task or another output, or whose directory does not
    /// exist, before any work.
    pub fn claim(&self, task: &Path) -> Result<Outputs, AppError> {
        let mut outputs = Outputs::new();
        outputs.input("task", task);
        outputs.claim("trajectory", &self.trajectory)?;
        for (what, path) in [("spatial trace", &self.spatial), ("CSV", &self.csv), ("report", &self.report)] {
            if let Some(path) = path {
                outputs.claim(what, path)?;
            }
        }
        Ok(outputs)
    }

    /// Writes everything asked for, all or none, with the trajectory's header linked to the
    /// project's cell and robot relative to where it is saved.
    pub fn save(&self, mut outputs: Outputs, project: &Project, planned: &Planned) -> Result<(), AppError> {
        let mut trajectory = planned.trajectory.clone();
        project.link_header(&mut trajectory.header, &self.trajectory)?;
        let file = trajectory.ref_file(&self.trajectory, self.style)?;
        outputs.stage(&self.trajectory, |w| file.write(w))?;
        if let Some(path) = &self.spatial {
            let trace = SpatialTrace::of(&trajectory, project.robot());
            let file = trace.esp_file(path, self.style)?;
            outputs.stage(path, |w| file.write(w))?;
        }
        if let Some(path) = &self.csv {
            let file = trajectory.csv_file(&JointLimits::of(project.robot()))?;
            outputs.stage(path, |w| file.write(w))?;
        }
        if let Some(path) = &self.report {
            stage_json(&mut outputs, path, &planned.report)?;
        }
        Ok(outputs.commit()?)
    }
}

/// Stages `value` as pretty JSON.
pub fn stage_json(outputs: &mut Outputs, path: &Path, value: &impl Serialize) -> Result<(), AppError> {
    let text =
        serde_json::to_vec_pretty(value).map_err(|source| AppError::Json { path: path.to_path_buf(), source })?;
    outputs.stage(path, |w| {
        w.write_all(&text)?;
        w.write_all(b"\n")
    })?;
    Ok(())
}

/// Writes `value` as pretty JSON, atomically.
pub fn save_json(path: &Path, value: &impl Serialize) -> Result<(), AppError> {
    let mut outputs = Outputs::new();
    outputs.claim("JSON", path)?;
    stage_json(&mut outputs, path, value)?;
    Ok(outputs.commit()?)
}

/// Saves a trajectory at `path` with its header linked to `project`, checked against
/// `inputs` (what it was read from may be overwritten only if it is not among them).
pub fn save_trajectory(
    project: &Project,
    trajectory: &Trajectory,
    path: &Path,
    style: RefStyle,
    inputs: &[(&str, &Path)],
) -> Result<(), AppError> {
    let mut outputs = Outputs::new();
    for (what, input) in inputs {
        outputs.input(what, input);
    }
    outputs.claim("trajectory", path)?;
    let mut linked = trajectory.clone();
    project.link_header(&mut linked.header, path)?;
    let file = linked.ref_file(path, style)?;
    outputs.stage(path, |w| file.write(w))?;
    Ok(outputs.commit()?)
}
