//! Cells: a robot, its base correction and the objects around it by role (§6.2, Annex
//! VIII.2.5), read from TOML or from the file names in a legacy `.ref` header.
//!
//! ```toml
//! robot = "manutec-r3"             # a built-in robot, or a description file (relative path)
//! base = [0, 0, 0, 0, 0, 0]        # Rta/Vta: world from robot base, x y z mm, ψ θ φ deg
//! tcp = [0, 0, 120, 0, 0, 0]       # flange (DH frame 6) to tool centre point
//!
//! [tool]                           # 0..1, carried on the flange; `pose` is its offset there
//! file = "tools/PINO.DEF"
//!
//! [[panel]]                        # any number; a file's objects keep their file's pose
//! file = "thesis/PAINEL31.DEF"
//!
//! [[obstacle]]                     # any number; inline: one of `shape` or `part`
//! name = "Coluna"
//! shape = { cylinder = { radius_mm = 100, height_mm = 1500 } }
//! pose = [1200, -600, 0, 0, 0, 0]
//!
//! [module]                         # 0..1, a group of inline parts
//! name = "Bancada"
//! pose = [-800, -300, 0, 0, 0, 0]
//! [[module.part]]
//! shape = { box = { x_mm = 400, y_mm = 600, z_mm = 700 } }
//!
//! # [mobile_base] likewise, 0..1
//! ```
//!
//! Every entry is either `file` (a `.def`, relative to the cell file, found without regard
//! to case) or inline `shape = { sphere | cylinder | box = {…} }` or a group of `[[….part]]`
//! entries; `name` and `pose` (`[x, y, z, ψ, θ, φ]`) are optional. For a file, `pose` places
//! the file's frame (and `name` renames its top object).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;
use trajeto_kin::{Pose, Robot};

use trajeto_kin::source::{line_column, toml_error_position};

use crate::def_file::{read_def, resolve_file};
use crate::{Object, Placement, SceneError, Shape};

/// What an object is for in the cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The work module ("módulo de atuação").
    Module,
    /// An actuation panel.
    Panel,
    /// Static obstacles.
    Obstacle,
    /// The tool, carried on the flange.
    Tool,
    /// The mobile base the robot stands on.
    MobileBase,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Module => "module",
            Role::Panel => "panel",
            Role::Obstacle => "obstacle",
            Role::Tool => "tool",
            Role::MobileBase => "mobile_base",
        }
    }
}

/// One object of a cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellObject {
    pub role: Role,
    pub object: Object,
    /// Where the object's frame sits: in the world, or for the tool in the flange frame.
    /// Identity unless a cell entry gives a `pose` for a file.
    pub mount: Pose,
}

/// A robot's work cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The file the cell was read from, if any.
    pub file: Option<PathBuf>,
    /// A built-in robot name, or the path of a description file.
    pub robot: String,
    /// World from robot base: the thesis's base correction (`Rta`, `Vta`).
    pub base: Pose,
    /// Flange to tool centre point; the tool object defines it.
    pub tcp: Pose,
    /// At most one module, tool and mobile base; any number of panels and obstacles.
    pub objects: Vec<CellObject>,
}

/// The cell files a legacy `.ref` header names (Annex XI.6); `NULO____` means none.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LegacyCellNames {
    /// "modulo de atuacao".
    pub module: String,
    /// "painel".
    pub panel: String,
    /// "arquivo obstaculos".
    pub obstacles: String,
    /// "nome da ferramenta".
    pub tool: String,
    /// "base movel".
    pub mobile_base: String,
}

/// True for the legacy word for "none": `NULO` followed by any underscores, or a blank.
pub fn is_legacy_none(name: &str) -> bool {
    let name = name.trim();
    name.is_empty()
        || name.get(..4).is_some_and(|w| w.eq_ignore_ascii_case("NULO")) && name[4..].chars().all(|c| c == '_')
}

impl Cell {
    /// A cell with a robot and nothing around it.
    pub fn empty(robot: impl Into<String>) -> Self {
        Self { file: None, robot: robot.into(), base: Pose::IDENTITY, tcp: Pose::IDENTITY, objects: Vec::new() }
    }

    /// Reads a cell file.
    pub fn load(path: impl AsRef<Path>) -> Result<Cell, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::Io { file: path.display().to_string(), reason: e.to_string() })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses a cell; `path` names it in errors and files are found relative to its directory.
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Cell, SceneError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let raw: format::CellFile = toml::from_str(text).map_err(|e| {
            let (line, column) = toml_error_position(text, &e);
            SceneError::Cell { file: file.clone(), line, column, message: e.message().to_string() }
        })?;
        format::Context { text, path, dir: path.parent().unwrap_or(Path::new(".")) }.cell(raw)
    }

    /// The cell a legacy `.ref` header names, with its files looked up in `dir` (without
    /// regard to case, `.def` optional). The header's "correcao posicionamento" file is not
    /// read: set [`Cell::base`] from it.
    pub fn from_legacy_names(robot: &str, names: &LegacyCellNames, dir: impl AsRef<Path>) -> Result<Cell, SceneError> {
        let dir = dir.as_ref();
        let mut cell = Cell::empty(robot);
        let roles = [
            (Role::Module, &names.module),
            (Role::Panel, &names.panel),
            (Role::Obstacle, &names.obstacles),
            (Role::Tool, &names.tool),
            (Role::MobileBase, &names.mobile_base),
        ];
        for (role, name) in roles {
            if is_legacy_none(name) {
                continue;
            }
            let path = resolve_file(dir, name, Some("DEF")).ok_or_else(|| SceneError::Io {
                file: dir.join(name.trim()).display().to_string(),
                reason: "no such definition file (names are matched without regard to case, .def optional)".into(),
            })?;
            let mut object = read_def(&path)?;
            object.provenance.def_name = Some(name.trim().to_string());
            cell.objects.push(CellObject { role, object, mount: Pose::IDENTITY });
        }
        Ok(cell)
    }

    /// The cell's robot, loaded, with the cell's base correction and tool centre point.
    pub fn robot(&self) -> Result<Robot, SceneError> {
        let mut robot = Robot::load(&self.robot)?;
        self.apply_to(&mut robot);
        Ok(robot)
    }

    /// Sets the robot's base and tool poses from the cell.
    pub fn apply_to(&self, robot: &mut Robot) {
        robot.base = self.base;
        robot.tool = self.tcp;
    }

    /// The objects with this role.
    pub fn with_role(&self, role: Role) -> impl Iterator<Item = &CellObject> {
        self.objects.iter().filter(move |o| o.role == role)
    }

    /// The tool, if the cell has one.
    pub fn tool(&self) -> Option<&CellObject> {
        self.with_role(Role::Tool).next()
    }
}

/// The TOML layout, turned into a [`Cell`] after validation.
mod format {
    use super::*;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct CellFile {
        robot: String,
        #[serde(default)]
        base: [f64; 6],
        #[serde(default)]
        tcp: [f64; 6],
        module: Option<Spanned<Entry>>,
        #[serde(default)]
        panel: Vec<Spanned<Entry>>,
        #[serde(default)]
        obstacle: Vec<Spanned<Entry>>,
        tool: Option<Spanned<Entry>>,
        mobile_base: Option<Spanned<Entry>>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Entry {
        name: Option<String>,
        file: Option<String>,
        shape: Option<Shape>,
        #[serde(default)]
        part: Vec<Spanned<Entry>>,
        pose: Option<[f64; 6]>,
    }

    pub(super) struct Context<'a> {
        pub text: &'a str,
        pub path: &'a Path,
        pub dir: &'a Path,
    }

    impl Context<'_> {
        fn error(&self, offset: usize, message: String) -> SceneError {
            let (line, column) = line_column(self.text, offset);
            SceneError::Cell { file: self.path.display().to_string(), line, column, message }
        }

        pub(super) fn cell(&self, raw: CellFile) -> Result<Cell, SceneError> {
            for (what, v) in [("base", raw.base), ("tcp", raw.tcp)] {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(self.error(0, format!("`{what}` must be six finite numbers")));
                }
            }
            let robot = if Robot::builtin_names().any(|n| n.eq_ignore_ascii_case(&raw.robot)) {
                raw.robot
            } else {
                self.dir.join(&raw.robot).display().to_string()
            };
            let mut objects = Vec::new();
            let singles = [(Role::Module, raw.module), (Role::Tool, raw.tool), (Role::MobileBase, raw.mobile_base)];
            let entries = singles
                .into_iter()
                .filter_map(|(role, e)| e.map(|e| (role, e)))
                .chain(raw.panel.into_iter().map(|e| (Role::Panel, e)))
                .chain(raw.obstacle.into_iter().map(|e| (Role::Obstacle, e)));
            for (role, entry) in entries {
                let (object, mount) = self.top_object(entry)?;
                objects.push(CellObject { role, object, mount });
            }
            objects.sort_by_key(|o| o.role);
            Ok(Cell {
                file: Some(self.path.to_path_buf()),
                robot,
                base: Pose::from_array(raw.base),
                tcp: Pose::from_array(raw.tcp),
                objects,
            })
        }

        /// A top-level entry: a file keeps its own placement and gets `pose` as its mount.
        fn top_object(&self, entry: Spanned<Entry>) -> Result<(Object, Pose), SceneError> {
            let start = entry.span().start;
            let pose = self.pose(&entry, start)?;
            let e = entry.into_inner();
            if let Some(file) = &e.file {
                if e.shape.is_some() || !e.part.is_empty() {
                    return Err(self.error(start, "give one of `file`, `shape` or `part`, not several".into()));
                }
                let path = resolve_file(self.dir, file, Some("DEF"))
                    .ok_or_else(|| self.error(start, format!("definition file `{file}` not found")))?;
                let mut object = read_def(&path)?;
                object.provenance.def_name = Some(file.clone());
                if let Some(name) = e.name {
                    object.name = name;
                }
                return Ok((object, pose.pose()));
            }
            Ok((self.inline(e, start, pose)?, Pose::IDENTITY))
        }

        fn pose(&self, entry: &Spanned<Entry>, start: usize) -> Result<Placement, SceneError> {
            let placement = Placement::from_array(entry.get_ref().pose.unwrap_or_default());
            if !placement.is_finite() {
                return Err(self.error(start, "`pose` must be six finite numbers".into()));
            }
            Ok(placement)
        }

        fn inline(&self, e: Entry, start: usize, placement: Placement) -> Result<Object, SceneError> {
            let object = match (e.shape, e.part.is_empty(), &e.file) {
                (_, _, Some(_)) => return Err(self.error(start, "`file` is only allowed in a top-level entry".into())),
                (Some(shape), true, None) => {
                    if let Some((field, value)) = shape.invalid_dimension() {
                        return Err(
                            self.error(start, format!("{field} must be a finite, non-negative number, found {value}"))
                        );
                    }
                    Object::primitive(
                        e.name.unwrap_or_else(|| format!("{:?}", shape.kind()).to_lowercase()),
                        shape,
                        placement,
                    )
                }
                (None, false, None) => {
                    let mut children = Vec::with_capacity(e.part.len());
                    for part in e.part {
                        let part_start = part.span().start;
                        let part_placement = self.pose(&part, part_start)?;
                        children.push(self.inline(part.into_inner(), part_start, part_placement)?);
                    }
                    Object::group(e.name.unwrap_or_else(|| "group".into()), placement, children)
                }
                (Some(_), false, None) => {
                    return Err(self.error(start, "give one of `shape` or `part`, not both".into()));
                }
                (None, true, None) => return Err(self.error(start, "an object needs `file`, `shape` or `part`".into())),
            };
            Ok(object.with_provenance(self.path, line_column(self.text, start).0))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ObjectKind;

    const CELL: &str = r#"
robot = "manutec-r3"
base = [10, 0, 0, 0, 0, 90]
tcp = [0, 0, 120, 0, 0, 0]

[tool]
name = "Pino"
shape = { cylinder = { radius_mm = 4, height_mm = 120 } }

[[obstacle]]
name = "Mesa"
pose = [1000, 0, 0, 0, 0, 0]
[[obstacle.part]]
name = "Tampo"
shape = { box = { x_mm = 400, y_mm = 600, z_mm = 20 } }
pose = [0, 0, 700, 0, 0, 0]
[[obstacle.part]]
name = "Pe"
shape = { cylinder = { radius_mm = 30, height_mm = 700 } }
"#;

    #[test]
    fn reads_inline_objects_by_role() {
        let cell = Cell::from_toml_str(CELL, "/tmp/c.toml").unwrap();
        assert_eq!(cell.robot, "manutec-r3");
        assert_eq!(cell.objects.len(), 2);
        let tool = cell.tool().unwrap();
        assert_eq!((tool.object.name.as_str(), tool.object.provenance.line), ("Pino", 6));
        let mesa = cell.with_role(Role::Obstacle).next().unwrap();
        let ObjectKind::Group(parts) = &mesa.object.kind else { panic!() };
        assert_eq!(parts[0].name, "Tampo");
        assert_eq!(parts[1].provenance.line, 17, "the line of its table header");
        let robot = cell.robot().unwrap();
        assert_eq!(robot.tool.xyz(), [0.0, 0.0, 120.0]);
        assert_eq!(robot.base.xyz(), [10.0, 0.0, 0.0]);
    }

    #[test]
    fn unknown_field_has_line_and_column() {
        let text = CELL.replace("name = \"Mesa\"", "nome = \"Mesa\"");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        let SceneError::Cell { line, column, message, .. } = &e else { panic!("{e:?}") };
        assert_eq!((*line, *column), (11, 1), "{message}");
        assert!(message.contains("nome"), "{message}");
    }

    #[test]
    fn an_entry_needs_exactly_one_kind() {
        let text = CELL.replace("name = \"Pino\"\n", "name = \"Pino\"\nfile = \"x.def\"\n");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 6, message, .. } if message.contains("not several")), "{e:?}");
        let text = CELL.replace("shape = { cylinder = { radius_mm = 4, height_mm = 120 } }\n", "");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 6, message, .. } if message.contains("needs")), "{e:?}");
    }

    #[test]
    fn negative_inline_dimension_is_an_error() {
        let text = CELL.replace("radius_mm = 30", "radius_mm = -30");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 17, message, .. } if message.contains("radius")), "{e:?}");
    }

    #[test]
    fn missing_file_names_the_entry() {
        let text = "robot = \"kraft\"\n[[panel]]\nfile = \"NADA.DEF\"\n";
        let e = Cell::from_toml_str(text, "/nonexistent/c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 2, message, .. } if message.contains("NADA.DEF")), "{e:?}");
    }

    #[test]
    fn legacy_names_resolve_without_case_or_extension() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("PINO.DEF"), "-- Pino\nSPHERE\n0\n0\n0\n0\n0\n0\n5\n").unwrap();
        let names = LegacyCellNames {
            module: "NULO____".into(),
            panel: "nulo".into(),
            obstacles: String::new(),
            tool: "pino".into(),
            mobile_base: "NULO____".into(),
        };
        let cell = Cell::from_legacy_names("manutec-r3", &names, dir.path()).unwrap();
        assert_eq!(cell.objects.len(), 1);
        assert_eq!(cell.tool().unwrap().object.name, "Pino");
        let names = LegacyCellNames { panel: "PAINEL99".into(), ..names };
        assert!(matches!(Cell::from_legacy_names("manutec-r3", &names, dir.path()), Err(SceneError::Io { .. })));
    }

    #[test]
    fn legacy_none_words() {
        assert!(is_legacy_none("NULO____") && is_legacy_none(" nulo ") && is_legacy_none(""));
        assert!(!is_legacy_none("NULOS") && !is_legacy_none("PAINEL31"));
    }
}
