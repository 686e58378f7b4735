//! A simulation session: a trajectory in its cell, the joints the arm is at, and what the
//! operator does to them.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use trajeto_app::{Given, PlanSettings, Project, plan_task};
use trajeto_io::{Source, TRAJECTORY_FILE_LIMIT, write_atomically};
use trajeto_kin::jog::moved;
use trajeto_kin::{DOF, IkOptions, JointVector, LimitPolicy, Pose};
use trajeto_plan::trajectory::{Header, RefStyle, SpatialTrace, Trajectory};
use trajeto_plan::{CheckOptions, DEFAULT_SAFETY_MM, Job, Task, TrajectoryCheck};
use trajeto_scene::{Contact, Engine};

use crate::SimError;
use crate::demo::{demo_source, demo_task};
use crate::history::{Edit, History};
use crate::jog::{JogState, Space, with_coordinate};
use crate::snapshot::{SceneModel, Snapshot, column_major};

/// One operator's session (one browser tab).
#[derive(Debug, Clone)]
pub struct Session {
    project: Project,
    trajectory: Trajectory,
    /// Where the trajectory was read from or last saved to.
    path: Option<PathBuf>,
    /// A hash of that file's bytes then, to catch a change on disk before saving over it.
    file_hash: Option<u64>,
    /// 0-based point of the trajectory (0 for an empty one).
    cursor: usize,
    /// Where the arm is: the cursor's point, or where a jog moved it since.
    q: JointVector,
    jog: JogState,
    check: CheckOptions,
    history: History,
    dirty: bool,
    last_check: Option<TrajectoryCheck>,
    /// Changes with every edit of what a whole-trajectory check reads (the points, the cell,
    /// the tests), and is new for every session made: a check copied out
    /// ([`Session::check_input`]) belongs to the session while the revision is the same.
    revision: u64,
}

/// Revisions are numbered across the process, not per session: a session replaced by another
/// (a tab that opens a file) never takes up a number a check copied out of the old one holds.
static REVISIONS: AtomicU64 = AtomicU64::new(0);

fn next_revision() -> u64 {
    REVISIONS.fetch_add(1, Ordering::Relaxed) + 1
}

/// What a whole-trajectory check reads, copied out of a session so the check can run without
/// it (the console checks outside the tab's lock); [`Session::install_check`] puts the
/// result back if the session has not changed meanwhile.
#[derive(Debug, Clone)]
pub struct CheckInput {
    project: Project,
    trajectory: Trajectory,
    options: CheckOptions,
    revision: u64,
}

impl CheckInput {
    /// Checks every point, as [`Session::check_all`] does.
    pub fn run(&self, job: &mut Job) -> Result<TrajectoryCheck, SimError> {
        Ok(trajeto_app::check(&self.project, &self.trajectory, &self.options, job)?)
    }

    /// How many points the check reads.
    pub fn points(&self) -> usize {
        self.trajectory.len()
    }
}

fn hash(bytes: &[u8]) -> u64 {
    let mut h = DefaultHasher::new();
    bytes.hash(&mut h);
    h.finish()
}

impl Session {
    /// `trajectory` in `project`, read from `path` if it came from a file; the collision
    /// tests are the ones a plan runs (robot/robot and every test against the cell).
    pub fn new(project: Project, trajectory: Trajectory, path: Option<PathBuf>) -> Self {
        let check =
            CheckOptions { tests: project.automatic_tests(), safety_mm: DEFAULT_SAFETY_MM, engine: Engine::Thesis };
        let q = trajectory.points_rad().next().unwrap_or_else(|| project.robot().home());
        Self {
            project,
            trajectory,
            path,
            file_hash: None,
            cursor: 0,
            q,
            jog: JogState::default(),
            check,
            history: History::default(),
            dirty: false,
            last_check: None,
            revision: next_revision(),
        }
    }

    /// The trajectory at `path` and the cell its header names (see [`Project::for_trajectory`]).
    pub fn open(source: Arc<dyn Source>, path: &Path, given: Given) -> Result<Self, SimError> {
        let bytes = source.read(path, TRAJECTORY_FILE_LIMIT)?;
        let text = trajeto_io::decode_utf8(bytes.clone(), path)?;
        let trajectory = Trajectory::parse_ref(&text, path)?;
        let project = Project::for_trajectory(source, &trajectory, path, Given { needs_cell: true, ..given })?;
        let mut session = Self::new(project, trajectory, Some(path.to_path_buf()));
        session.file_hash = Some(hash(&bytes));
        Ok(session)
    }

    /// The built-in demo: the Manutec R3 in the Simulation 3 cell with its pin-insertion
    /// trajectory, planned now. Its files are laid over `below` under `root` (see
    /// [`crate::demo`]); the trajectory has no file until it is saved.
    pub fn demo(below: Arc<dyn Source>, root: &Path) -> Result<Self, SimError> {
        let source: Arc<dyn Source> = Arc::new(demo_source(below, root));
        let task_path = demo_task(root);
        let task = Task::load_from(source.as_ref(), &task_path)?;
        let project = Project::for_task(source, &task, &task_path.display().to_string())?;
        let planned = plan_task(&project, &task, &PlanSettings::default(), "pin", &mut Job::unattended())?;
        let mut session = Self::new(project, planned.trajectory, None);
        session.last_check = Some(planned.check);
        Ok(session)
    }

    pub fn project(&self) -> &Project {
        &self.project
    }

    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Where the arm is, rad.
    pub fn joints(&self) -> JointVector {
        self.q
    }

    /// The tool centre point where the arm is.
    pub fn tcp(&self) -> Pose {
        self.project.robot().tcp_pose(&self.q)
    }

    pub fn jog_state(&self) -> &JogState {
        &self.jog
    }

    pub fn check_options(&self) -> &CheckOptions {
        &self.check
    }

    /// The last whole-trajectory check, if one was made since the last edit.
    pub fn last_check(&self) -> Option<&TrajectoryCheck> {
        self.last_check.as_ref()
    }

    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// The cursor, 1-based as `check` numbers points; `None` for an empty trajectory.
    pub fn point_number(&self) -> Option<usize> {
        (!self.trajectory.is_empty()).then_some(self.cursor + 1)
    }

    /// Moves the cursor to point `number` (1-based) and the arm to it.
    pub fn goto(&mut self, number: usize) -> Result<(), SimError> {
        let len = self.trajectory.len();
        if number == 0 || number > len {
            return Err(SimError::NoSuchPoint { number, len });
        }
        self.cursor = number - 1;
        self.q = self.trajectory.points_deg()[self.cursor].map(f64::to_radians);
        Ok(())
    }

    /// The next point (Simula's X, and a step of the playback); false at the last point.
    pub fn next_point(&mut self) -> bool {
        let number = self.cursor + 2;
        number <= self.trajectory.len() && self.goto(number).is_ok()
    }

    /// The previous point (Simula's Z); false at the first.
    pub fn previous_point(&mut self) -> bool {
        self.cursor > 0 && self.goto(self.cursor).is_ok()
    }

    /// Replaces the jog settings.
    pub fn set_jog(&mut self, jog: JogState) -> Result<(), SimError> {
        jog.validate()?;
        self.jog = jog;
        Ok(())
    }

    /// Replaces the collision tests, margin and engine.
    pub fn set_checks(&mut self, check: CheckOptions) -> Result<(), SimError> {
        check.validate()?;
        self.check = check;
        self.changed();
        Ok(())
    }

    /// One step of the selected axis in `direction` (+1 or −1): a joint by its step, or the
    /// tool centre point along or about a Cartesian axis through the inverse kinematics. A
    /// move beyond a joint's limit or out of reach is refused and the arm stays.
    pub fn jog(&mut self, direction: f64) -> Result<(), SimError> {
        let amount = self.jog.step() * direction.signum();
        match self.jog.space {
            Space::Joint => {
                let mut q_deg = self.q.map(f64::to_degrees);
                q_deg[self.jog.axis] += amount;
                self.set_joints_deg(q_deg)
            }
            Space::Cartesian => self.reach(moved(&self.tcp(), self.jog.axis, amount, self.jog.frame)),
        }
    }

    /// Sets the selected axis to `value` (deg for a joint or an angle, mm for x, y, z).
    pub fn set_value(&mut self, value: f64) -> Result<(), SimError> {
        if !value.is_finite() {
            return Err(SimError::BadValue { what: "the value", value, range: "a finite number" });
        }
        match self.jog.space {
            Space::Joint => {
                let mut q_deg = self.q.map(f64::to_degrees);
                q_deg[self.jog.axis] = value;
                self.set_joints_deg(q_deg)
            }
            Space::Cartesian => self.reach(with_coordinate(&self.tcp(), self.jog.axis, value)),
        }
    }

    /// Puts the arm at `q_deg`, refusing a joint beyond its limits.
    pub fn set_joints_deg(&mut self, q_deg: [f64; DOF]) -> Result<(), SimError> {
        let robot = self.project.robot();
        let q = robot.joints_from_deg(&q_deg)?;
        for (i, (joint, &v)) in robot.joints().iter().zip(&q).enumerate() {
            if !joint.within_limits(v) {
                return Err(SimError::BeyondLimit {
                    joint: i + 1,
                    value_deg: q_deg[i],
                    min_deg: joint.min_rad.to_degrees(),
                    max_deg: joint.max_rad.to_degrees(),
                });
            }
        }
        self.q = q;
        Ok(())
    }

    /// Every joint to 0 (Simula's key 0), or to the nearest limit where 0 is beyond it.
    pub fn zero(&mut self) {
        let mut q = [0.0; DOF];
        self.project.robot().clamp_to_limits(&mut q);
        self.q = q;
    }

    /// Moves the tool centre point to `target` by the numeric inverse kinematics from where
    /// the arm is, holding joints at their limits (never a whole turn away).
    fn reach(&mut self, target: Pose) -> Result<(), SimError> {
        let options = IkOptions { limits: LimitPolicy::Hold, max_iterations: 200, ..IkOptions::default() };
        let solution = self.project.robot().ik_numeric(&target, &self.q, &options)?;
        let solution = solution.into_result().map_err(|source| SimError::Unreachable { source })?;
        self.q = solution.q;
        Ok(())
    }

    /// Every contact at the arm's joints under the session's tests.
    pub fn contacts(&self) -> Vec<Contact> {
        self.project.checker().check(&self.q, &self.check.tests, self.check.safety_mm, self.check.engine)
    }

    fn colliding_at(&self, q: &JointVector) -> bool {
        self.project.checker().any_contact(q, &self.check.tests, self.check.safety_mm, self.check.engine)
    }

    /// Checks every point (Simula's "check whole trajectory"), flags the colliding ones and
    /// keeps the intervals.
    pub fn check_all(&mut self, job: &mut Job) -> Result<&TrajectoryCheck, SimError> {
        let result = trajeto_app::check(&self.project, &self.trajectory, &self.check, job)?;
        Ok(self.keep_check(result))
    }

    /// A copy of what [`Session::check_all`] reads, to check without holding the session.
    pub fn check_input(&self) -> CheckInput {
        CheckInput {
            project: self.project.clone(),
            trajectory: self.trajectory.clone(),
            options: self.check.clone(),
            revision: self.revision,
        }
    }

    /// True while nothing `input` copied has changed here (nor the session been replaced).
    pub fn is_current(&self, input: &CheckInput) -> bool {
        input.revision == self.revision
    }

    /// Keeps `result`, the check of `input`, as [`Session::check_all`] would have; `None`
    /// (and nothing kept) when the session changed since `input` was copied: the result is
    /// of points, a cell or tests it no longer has.
    pub fn install_check(&mut self, input: &CheckInput, result: TrajectoryCheck) -> Option<&TrajectoryCheck> {
        if !self.is_current(input) {
            return None;
        }
        Some(self.keep_check(result))
    }

    fn keep_check(&mut self, result: TrajectoryCheck) -> &TrajectoryCheck {
        if result.stopped.is_none() {
            let _ = self.trajectory.set_colliding(result.colliding.clone());
        }
        self.last_check.insert(result)
    }

    /// What a check reads changed: the last one no longer holds.
    fn changed(&mut self) {
        self.last_check = None;
        self.revision = next_revision();
    }

    fn record(&mut self, edit: Edit) {
        self.cursor = edit.apply(&mut self.trajectory);
        self.history.record(edit);
        self.dirty = true;
        self.changed();
    }

    /// Inserts the arm's joints after the current point (first, in an empty trajectory); the
    /// cursor moves to the new point.
    pub fn insert_here(&mut self) {
        let index = if self.trajectory.is_empty() { 0 } else { self.cursor + 1 };
        let colliding = self.colliding_at(&self.q);
        self.record(Edit::Insert { index, q_deg: self.q.map(f64::to_degrees), colliding });
    }

    /// Deletes the current point; the arm moves to the point that takes its place.
    pub fn delete_here(&mut self) -> Result<(), SimError> {
        let len = self.trajectory.len();
        if len == 0 {
            return Err(SimError::NoSuchPoint { number: 1, len });
        }
        let index = self.cursor;
        let edit = Edit::Delete {
            index,
            q_deg: self.trajectory.points_deg()[index],
            colliding: self.trajectory.colliding()[index],
        };
        self.record(edit);
        self.follow_cursor();
        Ok(())
    }

    /// Stores the arm's joints as the current point (Simula's "armazena").
    pub fn store_here(&mut self) -> Result<(), SimError> {
        let len = self.trajectory.len();
        if len == 0 {
            return Err(SimError::NoSuchPoint { number: 1, len });
        }
        let index = self.cursor;
        let before = (self.trajectory.points_deg()[index], self.trajectory.colliding()[index]);
        let after = (self.q.map(f64::to_degrees), self.colliding_at(&self.q));
        self.record(Edit::Replace { index, before, after });
        Ok(())
    }

    pub fn undo(&mut self) -> Result<(), SimError> {
        let edit = self.history.undo().ok_or(SimError::NothingToUndo)?;
        self.cursor = edit.apply(&mut self.trajectory);
        self.dirty = true;
        self.changed();
        self.follow_cursor();
        Ok(())
    }

    pub fn redo(&mut self) -> Result<(), SimError> {
        let edit = self.history.redo().ok_or(SimError::NothingToRedo)?;
        self.cursor = edit.apply(&mut self.trajectory);
        self.dirty = true;
        self.changed();
        self.follow_cursor();
        Ok(())
    }

    /// The arm to the cursor's point, if there is one.
    fn follow_cursor(&mut self) {
        if let Some(q) = self.trajectory.points_deg().get(self.cursor) {
            self.q = q.map(f64::to_radians);
        }
    }

    /// Changes the tool centre point in the flange (Simula's "Modelo Ferramenta",
    /// §VIII.2.4): the tool frame moves for good, the joints stay.
    pub fn set_tool_offset(&mut self, flange_to_tcp: Pose) {
        let mut cell = self.project.cell().clone();
        cell.mounting.tool = flange_to_tcp;
        self.project.set_cell(cell);
        self.changed();
    }

    /// The `.ref` text as it would be saved at `path` (for a download).
    pub fn ref_bytes(&self, path: &Path) -> Result<Vec<u8>, SimError> {
        let mut linked = self.trajectory.clone();
        self.project.link_header(&mut linked.header, path)?;
        let mut bytes = Vec::new();
        linked
            .ref_file(path, RefStyle::Legacy)?
            .write(&mut bytes)
            .map_err(|e| trajeto_io::FileError::write(path, e))?;
        Ok(bytes)
    }

    /// Saves the trajectory at `path` (or where it came from), atomically, its header naming
    /// the cell. Saving over the file it was read from, when that file changed on disk since,
    /// is refused unless `overwrite_changed`. The caller bounds `path` (see
    /// [`trajeto_io::Disk::confine`]).
    pub fn save(&mut self, path: Option<&Path>, overwrite_changed: bool) -> Result<PathBuf, SimError> {
        let target = path.map(Path::to_path_buf).or_else(|| self.path.clone()).ok_or(SimError::NoPath)?;
        if Some(&target) == self.path.as_ref()
            && let Some(expected) = self.file_hash
            && !overwrite_changed
        {
            let now = self.project.source().read(&target, TRAJECTORY_FILE_LIMIT).ok().map(|b| hash(&b));
            if now.is_some_and(|h| h != expected) {
                return Err(SimError::ChangedOnDisk { path: target });
            }
        }
        // The file names the trajectory after itself, as `trajeto plan` names its output.
        let name = target.file_stem().map(|s| s.to_string_lossy().into_owned());
        let before = std::mem::replace(&mut self.trajectory.header.name, name);
        let written = self
            .ref_bytes(&target)
            .and_then(|bytes| Ok(write_atomically(&target, |w| std::io::Write::write_all(w, &bytes)).map(|()| bytes)?));
        let bytes = written.inspect_err(|_| self.trajectory.header.name = before)?;
        self.file_hash = Some(hash(&bytes));
        self.path = Some(target.clone());
        self.dirty = false;
        Ok(target)
    }

    /// The tool centre point's trace, mm, one per point.
    pub fn trace(&self) -> SpatialTrace {
        SpatialTrace::of(&self.trajectory, self.project.robot())
    }

    /// An empty trajectory in the same project (Simula's "new").
    pub fn clear(&mut self) {
        self.trajectory = Trajectory::new(Header::named("nova"), Vec::new());
        self.history.clear();
        self.cursor = 0;
        self.dirty = true;
        self.changed();
    }

    /// What the page draws once: the parts and the robot's limits.
    pub fn scene_model(&self) -> SceneModel {
        SceneModel::of(&self.project, &self.check)
    }

    /// What the page shows now.
    pub fn snapshot(&self) -> Snapshot {
        let robot = self.project.robot();
        let checker = self.project.checker();
        let contacts = self.contacts();
        let names = |c: &Contact| c.parts.clone();
        let touching: Vec<String> = contacts.iter().flat_map(names).collect();
        let colliding_moving = checker
            .moving_parts()
            .enumerate()
            .filter(|(_, p)| touching.iter().any(|n| n == p.name))
            .map(|(i, _)| i)
            .collect();
        let colliding_static = checker
            .static_parts()
            .enumerate()
            .filter(|(_, (p, _))| touching.iter().any(|n| n == p.name))
            .map(|(i, _)| i)
            .collect();
        let on_point = self
            .trajectory
            .points_deg()
            .get(self.cursor)
            .is_some_and(|p| p.iter().zip(&self.q).all(|(a, b)| (a.to_radians() - b).abs() < 1e-9));
        let at_limit = std::array::from_fn(|i| {
            let j = &robot.joints()[i];
            (self.q[i] - j.min_rad).abs() < 1e-9 || (self.q[i] - j.max_rad).abs() < 1e-9
        });
        let tcp = self.tcp();
        Snapshot {
            point_index: self.point_number(),
            point_count: self.trajectory.len(),
            on_point,
            joints_deg: self.q.map(f64::to_degrees),
            tcp: tcp.to_array(),
            tcp_pose: column_major(&tcp),
            at_limit,
            collision: !contacts.is_empty(),
            contacts,
            moving_poses: checker.moving_poses(&self.q).iter().map(column_major).collect(),
            colliding_moving,
            colliding_static,
            jog: self.jog,
            dirty: self.dirty,
            can_undo: self.history.can_undo(),
            can_redo: self.history.can_redo(),
            name: self.trajectory.header.name.clone(),
            path: self.path.clone(),
        }
    }
}
