//! A project: a robot in its cell, made one. The robot carries the cell's mounting (base
//! correction and tool centre point) and any task's joint limits, and a collision checker is
//! built for the pair once.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use trajeto_io::{Disk, Source};
use trajeto_kin::Robot;
use trajeto_plan::Task;
use trajeto_scene::{Cell, Checker, CollisionTest, read_def_from};

use crate::AppError;

/// A robot in its cell, and where their files come from.
#[derive(Debug, Clone)]
pub struct Project {
    source: Arc<dyn Source>,
    /// How the robot was named: a built-in name or a description file's path.
    robot_name: String,
    robot: Robot,
    cell: Cell,
    checker: Checker,
}

impl Project {
    /// `robot` in `cell`, with the cell's mounting applied to the robot. `robot_name` is how
    /// files name the robot (a built-in name or a description's path).
    pub fn new(source: Arc<dyn Source>, robot_name: impl Into<String>, robot: Robot, cell: Cell) -> Self {
        let robot = robot.with_mounting(cell.mounting);
        let checker = Checker::new(&robot, &cell);
        Self { source, robot_name: robot_name.into(), robot, cell, checker }
    }

    /// A robot alone, by name or description file, read from disk.
    pub fn robot_alone(name: &str) -> Result<Self, AppError> {
        let source: Arc<dyn Source> = Arc::new(Disk::unbounded());
        let robot = Robot::load_from(source.as_ref(), name)?;
        let cell = Cell::empty(name);
        Ok(Self::new(source, name, robot, cell))
    }

    /// The robot and cell a task names: the task's robot with its `[joint_limits]`, in the
    /// task's cell (checked to be for the same robot), or alone. `task_file` names the task in
    /// errors.
    pub fn for_task(source: Arc<dyn Source>, task: &Task, task_file: &str) -> Result<Self, AppError> {
        let mut robot = task.load_robot_from(source.as_ref(), task_file)?;
        let cell = match &task.cell {
            Some(path) => {
                let cell = Cell::load_from(source.as_ref(), path).map_err(|source| AppError::TaskCell {
                    task: task_file.to_string(),
                    cell: path.clone(),
                    source: Box::new(source),
                })?;
                let cell_robot = cell.robot_from(source.as_ref())?;
                if cell_robot.name() != robot.name() {
                    return Err(AppError::RobotMismatch {
                        task: task_file.to_string(),
                        task_robot: robot.name().to_string(),
                        cell: path.clone(),
                        cell_robot: cell_robot.name().to_string(),
                    });
                }
                cell
            }
            None => Cell { tip: task.tip.clone(), ..Cell::empty(task.robot.clone()) },
        };
        robot.set_mounting(cell.mounting);
        Ok(Self::new(source, task.robot.clone(), robot, cell))
    }

    /// A cell file, or a lone definition file as a cell of one obstacle with no robot.
    pub fn open_scene(source: &dyn Source, path: &Path) -> Result<Cell, AppError> {
        if is_def(path) {
            return Ok(Cell::of_object(read_def_from(source, path)?));
        }
        Ok(Cell::load_from(source, path)?)
    }

    /// A cell file's robot in that cell.
    pub fn for_cell(source: Arc<dyn Source>, cell: Cell) -> Result<Self, AppError> {
        let robot = cell.robot_from(source.as_ref())?;
        let name = cell.robot.clone().unwrap_or_else(|| robot.name().to_string());
        Ok(Self::new(source, name, robot, cell))
    }

    pub fn source(&self) -> &Arc<dyn Source> {
        &self.source
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// How files name the robot: a built-in name or a description file's path.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// The cell's file, if it came from one.
    pub fn cell_file(&self) -> Option<&PathBuf> {
        self.cell.file.as_ref()
    }

    /// The collision checker of the robot in its cell.
    pub fn checker(&self) -> &Checker {
        &self.checker
    }

    /// Replaces the cell (an edit in the console, say), keeping the robot's joint limits; the
    /// robot takes the new cell's mounting and the checker is rebuilt.
    pub fn set_cell(&mut self, cell: Cell) {
        self.robot.set_mounting(cell.mounting);
        self.checker = Checker::new(&self.robot, &cell);
        self.cell = cell;
    }

    /// Replaces the robot (a calibration, say), keeping the cell's mounting; the checker is
    /// rebuilt.
    pub fn set_robot(&mut self, robot: Robot) {
        self.robot = robot.with_mounting(self.cell.mounting);
        self.checker = Checker::new(&self.robot, &self.cell);
    }

    /// The collision tests a plan runs by itself, as the thesis's Trajeto (§8.5.1):
    /// robot/robot always, and every test against the cell's objects when it has any. The
    /// joint limits are the planner's own job.
    pub fn automatic_tests(&self) -> Vec<CollisionTest> {
        let mut tests = vec![CollisionTest::RobotRobot];
        if !self.cell.objects.is_empty() {
            tests.extend(CollisionTest::EVERY.into_iter().filter(|t| t.involves_cell()));
        }
        tests
    }
}

/// True for a legacy definition file's name (`.def`, any case).
pub fn is_def(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("def"))
}
