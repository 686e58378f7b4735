//! The links between a trajectory and its cell: what a planned trajectory's header names,
//! and the project a trajectory's header names back.
//!
//! The legacy header (Annex XI.6) has one slot per role. Its `arquivo obstaculos` slot was
//! meant for a compiled environment, which holds any number of objects: trajeto writes the
//! cell file there (a `.toml`), so that a trajectory opened alone brings its whole cell back,
//! its robot included. A trajectory of a robot without a cell names the robot in the `modulo
//! de atuacao` slot instead (a built-in name, or a `.toml`/`.urdf` description). Legacy
//! headers, which name one `.def` per role, are read as they are. Paths are relative to the
//! trajectory's directory.

use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use trajeto_io::{Source, find, normalize, parent_dir};
use trajeto_kin::Robot;
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_scene::{Cell, LegacyCellNames, Role};

use crate::{AppError, Project};

/// What the caller gives beside a trajectory to open it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Given<'a> {
    /// The robot, where the trajectory may not name it (checked against it where it does).
    pub robot: Option<&'a str>,
    /// A URDF robot's tip link, for the robot given or named (a cell's own `tip` otherwise).
    pub tip: Option<&'a str>,
    /// A cell file to use instead of the one the header names.
    pub cell: Option<&'a Path>,
    /// False when only the joints are looked at (a `limits` check, the duration): the cell's
    /// objects are then not read.
    pub needs_cell: bool,
}

/// True when a header value names a cell file.
fn is_cell_file(name: &str) -> bool {
    has_extension(name, &["toml"])
}

/// True when a module slot names a robot rather than a work module's `.def`.
fn is_robot(name: &str) -> bool {
    Robot::is_builtin(name) || has_extension(name, &["toml", "urdf"])
}

fn has_extension(name: &str, extensions: &[&str]) -> bool {
    Path::new(name).extension().is_some_and(|e| extensions.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

impl Project {
    /// The project a trajectory at `path` names: the cell its header names (or `given.cell`),
    /// and the robot that cell or its module slot names (or `given.robot`, which must then
    /// agree).
    pub fn for_trajectory(
        source: Arc<dyn Source>,
        trajectory: &Trajectory,
        path: &Path,
        given: Given,
    ) -> Result<Project, AppError> {
        let header = &trajectory.header;
        let dir = parent_dir(path);
        let at = |p: &str| dir.join(p.trim());
        let header_cell = |source: &dyn Source, name: &str| {
            let found = find(source, dir, name, None).unwrap_or_else(|| at(name));
            Cell::load_from(source, &found)
                .map_err(|e| AppError::HeaderCell { trajectory: path.to_path_buf(), source: Box::new(e) })
        };
        let module_robot = header.actuation_module.as_deref().filter(|m| is_robot(m));
        let cell_slot = header.obstacles.as_deref().filter(|o| is_cell_file(o));
        let (cell, named): (Cell, Option<String>) = match (given.cell, cell_slot) {
            (Some(file), _) => {
                let cell = Cell::load_from(source.as_ref(), file)?;
                let named = cell.robot.clone();
                (cell, named)
            }
            (None, Some(_)) if !given.needs_cell && given.robot.is_some() => (Cell::empty(""), None),
            (None, Some(name)) => {
                let cell = header_cell(source.as_ref(), name)?;
                let named = cell.robot.clone();
                (cell, named)
            }
            (None, None) => {
                if let Some(name) = &header.positioning_correction
                    && given.needs_cell
                {
                    return Err(AppError::BaseCorrection { trajectory: path.to_path_buf(), name: name.clone() });
                }
                let named = module_robot
                    .map(|m| if Robot::names_a_file(m) { at(m).display().to_string() } else { m.to_string() });
                (Cell::empty(""), named)
            }
        };
        let robot_name = match (given.robot, named) {
            (Some(given_name), Some(named)) => {
                let load = |name: &str| Robot::load_with_tip(source.as_ref(), name, given.tip.or(cell.tip.as_deref()));
                let (g, n) = (load(given_name)?, load(&named)?);
                if g.name() != n.name() {
                    return Err(AppError::OtherRobot {
                        trajectory: path.to_path_buf(),
                        named: n.name().to_string(),
                        given: g.name().to_string(),
                    });
                }
                named
            }
            (Some(given_name), None) => given_name.to_string(),
            (None, Some(named)) => named,
            (None, None) => return Err(AppError::NoRobot { trajectory: path.to_path_buf() }),
        };
        let mut cell = cell;
        if cell.file.is_none() {
            cell = if given.needs_cell {
                let names = LegacyCellNames {
                    module: header.actuation_module.clone().filter(|m| !is_robot(m)),
                    panel: header.panel.clone(),
                    obstacles: header.obstacles.clone(),
                    tool: header.tool.clone(),
                    mobile_base: header.mobile_base.clone(),
                };
                Cell::from_legacy_names(source.as_ref(), &robot_name, &names, dir)
                    .map_err(|e| AppError::HeaderCell { trajectory: path.to_path_buf(), source: Box::new(e) })?
            } else {
                Cell::empty(robot_name.clone())
            };
        }
        let robot = Robot::load_with_tip(source.as_ref(), &robot_name, given.tip.or(cell.tip.as_deref()))?;
        Ok(Project::new(source, robot_name, robot, cell))
    }

    /// Sets `header`'s links so that the trajectory, saved at `output`, names this project:
    /// its cell file in the obstacles slot; or, for a cell read from a legacy header, one
    /// `.def` per role and the robot in the module slot.
    pub fn link_header(&self, header: &mut Header, output: &Path) -> Result<(), AppError> {
        let dir = parent_dir(output);
        header.actuation_module = None;
        header.panel = None;
        header.obstacles = None;
        header.tool = None;
        header.mobile_base = None;
        if let Some(file) = &self.cell().file {
            header.obstacles = Some(relative_path(dir, file).display().to_string());
            return Ok(());
        }
        for (role, slot) in [
            (Role::Module, &mut header.actuation_module),
            (Role::Panel, &mut header.panel),
            (Role::Obstacle, &mut header.obstacles),
            (Role::Tool, &mut header.tool),
            (Role::MobileBase, &mut header.mobile_base),
        ] {
            let objects: Vec<_> = self.cell().with_role(role).collect();
            match objects.as_slice() {
                [] => {}
                [one] if one.object.provenance.def_name.is_some() => {
                    *slot = Some(relative_path(dir, &one.object.provenance.file).display().to_string());
                }
                [one] => {
                    return Err(AppError::HeaderCannotName {
                        what: format!("the inline {} `{}`", role.name(), one.object.name),
                    });
                }
                many => {
                    return Err(AppError::HeaderCannotName {
                        what: format!("{} objects of role {}", many.len(), role.name()),
                    });
                }
            }
        }
        if header.actuation_module.is_some() {
            return Err(AppError::HeaderCannotName { what: "both a work module and the robot".into() });
        }
        let name = self.robot_name();
        header.actuation_module = Some(if Robot::names_a_file(name) {
            relative_path(dir, Path::new(name)).display().to_string()
        } else {
            name.to_string()
        });
        Ok(())
    }
}

/// Moves `header`'s links from a trajectory at `from` to one at `to`, so that a copy saved
/// elsewhere still names the same files (built-in robot names and `NULO____` stay as they
/// are).
pub fn rebase_links(header: &mut Header, from: &Path, to: &Path) {
    let (old, new) = (parent_dir(from), parent_dir(to));
    for slot in [
        &mut header.previous,
        &mut header.positioning_correction,
        &mut header.actuation_module,
        &mut header.panel,
        &mut header.obstacles,
        &mut header.tool,
        &mut header.mobile_base,
    ] {
        if let Some(value) = slot.as_mut()
            && !Robot::is_builtin(value)
        {
            *value = relative_path(new, &old.join(value.as_str())).display().to_string();
        }
    }
}

/// `target` as seen from `dir` (`../cells/x.toml`), with `/` between directories. Both are
/// made absolute first (resolving links where they exist); where they share nothing the
/// absolute path is kept.
pub fn relative_path(dir: &Path, target: &Path) -> PathBuf {
    let absolute = |p: &Path| {
        p.canonicalize().unwrap_or_else(|_| {
            normalize(&std::env::current_dir().map(|d| d.join(p)).unwrap_or_else(|_| p.to_path_buf()))
        })
    };
    let (from, to) = (absolute(dir), absolute(target));
    let common = from.components().zip(to.components()).take_while(|(a, b)| a == b).count();
    if common <= 1 {
        return to;
    }
    let mut out = PathBuf::new();
    for _ in from.components().skip(common) {
        out.push(Component::ParentDir);
    }
    out.extend(to.components().skip(common));
    if out.as_os_str().is_empty() { PathBuf::from(".") } else { out }
}
