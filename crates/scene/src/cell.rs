//! Cells: a robot, its base correction and the objects around it by role (§6.2, Annex
//! VIII.2.5), read from TOML or from the file names in a legacy `.ref` header.
//!
//! ```toml
//! robot = "manutec-r3"             # a built-in robot, or a description file or URDF (relative path)
//! tip = "tool0"                    # a URDF's last link; default: the leaf reached through the
//!                                  # most movable joints, tool0 on a tie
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
use trajeto_io::{Disk, LineIndex, Source, TEXT_FILE_LIMIT, decode_utf8, find, parent_dir, toml_problem};
use trajeto_kin::{Mounting, Pose, Robot};

use crate::def_file::{MAX_PARTS, read_def_from};
use crate::error::CellProblem;
use crate::{Object, Placement, SceneError, Shape};

/// Most entries (top-level objects) a cell file may have.
pub const MAX_CELL_ENTRIES: usize = 1_000;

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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellObject {
    pub role: Role,
    pub object: Object,
    /// Where the object's frame sits: in the world, or for the tool in the flange frame.
    /// Identity unless a cell entry gives a `pose` for a file.
    pub mount: Pose,
}

/// A robot's work cell. In JSON it is the resolved cell: every object with its parts, as the
/// console draws it (the TOML file's `file` entries read in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The file the cell was read from, if any.
    pub file: Option<PathBuf>,
    /// A built-in robot name, or the path of a description file; `None` for a scene of
    /// objects alone (a `.def` file).
    pub robot: Option<String>,
    /// A URDF robot's last link, when not the default one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    /// The base correction (`Rta`, `Vta`: world from robot base) and the tool centre point
    /// (flange to TCP, the file's `tcp`).
    pub mounting: Mounting,
    /// At most one module, tool and mobile base; any number of panels and obstacles.
    pub objects: Vec<CellObject>,
}

/// The cell files a legacy `.ref` header names (Annex XI.6); `None` or `NULO____` means none.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LegacyCellNames {
    /// "modulo de atuacao".
    pub module: Option<String>,
    /// "painel".
    pub panel: Option<String>,
    /// "arquivo obstaculos".
    pub obstacles: Option<String>,
    /// "nome da ferramenta".
    pub tool: Option<String>,
    /// "base movel".
    pub mobile_base: Option<String>,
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
        Self { file: None, robot: Some(robot.into()), tip: None, mounting: Mounting::default(), objects: Vec::new() }
    }

    /// A scene of one object (a `.def` file) as an obstacle, with no robot.
    pub fn of_object(object: Object) -> Self {
        let objects = vec![CellObject { role: Role::Obstacle, object, mount: Pose::IDENTITY }];
        Self { file: None, robot: None, tip: None, mounting: Mounting::default(), objects }
    }

    /// Reads a cell file from disk.
    pub fn load(path: impl AsRef<Path>) -> Result<Cell, SceneError> {
        Self::load_from(&Disk::unbounded(), path.as_ref())
    }

    /// Reads a cell file and the files it names through `source`.
    pub fn load_from(source: &dyn Source, path: &Path) -> Result<Cell, SceneError> {
        let text = decode_utf8(source.read(path, TEXT_FILE_LIMIT)?, path)?;
        Self::parse(source, &text, path)
    }

    /// Parses a cell; `path` names it in errors and its files are looked up on disk relative
    /// to its directory.
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Cell, SceneError> {
        Self::parse(&Disk::unbounded(), text, path.as_ref())
    }

    /// Parses a cell whose files are read through `source`.
    pub fn parse(source: &dyn Source, text: &str, path: &Path) -> Result<Cell, SceneError> {
        let file = path.display().to_string();
        let raw: format::CellFile = toml::from_str(text).map_err(|e| {
            let (line, column, message) = toml_problem(text, &e);
            SceneError::CellSyntax { file: file.clone(), line, column, message }
        })?;
        format::Context { source, text, lines: LineIndex::new(text), path, dir: parent_dir(path), parts: 0 }.cell(raw)
    }

    /// The cell a legacy `.ref` header names, its files looked up in `dir` (without regard to
    /// case, `.def` optional). The header's "correcao posicionamento" file is not read: set
    /// [`Cell::mounting`] from it.
    pub fn from_legacy_names(
        source: &dyn Source,
        robot: &str,
        names: &LegacyCellNames,
        dir: &Path,
    ) -> Result<Cell, SceneError> {
        let mut cell = Cell::empty(robot);
        let roles = [
            (Role::Module, "module", &names.module),
            (Role::Panel, "panel", &names.panel),
            (Role::Obstacle, "obstacles", &names.obstacles),
            (Role::Tool, "tool", &names.tool),
            (Role::MobileBase, "mobile base", &names.mobile_base),
        ];
        for (role, slot, name) in roles {
            let Some(name) = name.as_deref().filter(|n| !is_legacy_none(n)) else { continue };
            let path = find(source, dir, name, Some("DEF")).ok_or_else(|| SceneError::MissingHeaderFile {
                slot,
                name: trajeto_io::excerpt(name),
                dir: dir.display().to_string(),
            })?;
            let mut object = read_def_from(source, &path)?;
            object.provenance.def_name = Some(name.trim().to_string());
            cell.objects.push(CellObject { role, object, mount: Pose::IDENTITY });
        }
        Ok(cell)
    }

    /// The cell's robot loaded from disk, with the cell's mounting.
    pub fn robot(&self) -> Result<Robot, SceneError> {
        self.robot_from(&Disk::unbounded())
    }

    /// The cell's robot read through `source`, with the cell's mounting.
    pub fn robot_from(&self, source: &dyn Source) -> Result<Robot, SceneError> {
        let name = self.robot.as_deref().ok_or(SceneError::NoRobot)?;
        Ok(Robot::load_with_tip(source, name, self.tip.as_deref())?.with_mounting(self.mounting))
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
        tip: Option<String>,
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
        pub source: &'a dyn Source,
        pub text: &'a str,
        pub lines: LineIndex,
        pub path: &'a Path,
        pub dir: &'a Path,
        /// Primitives so far, against [`MAX_PARTS`].
        pub parts: usize,
    }

    impl Context<'_> {
        fn error(&self, offset: usize, problem: CellProblem) -> SceneError {
            let (line, column) = self.lines.line_column(self.text, offset);
            SceneError::Cell { file: self.path.display().to_string(), line, column, problem }
        }

        fn count(&mut self, parts: usize, offset: usize) -> Result<(), SceneError> {
            self.parts += parts;
            if self.parts > MAX_PARTS {
                let line = self.lines.line_column(self.text, offset).0;
                return Err(SceneError::TooManyParts { file: self.path.display().to_string(), line, limit: MAX_PARTS });
            }
            Ok(())
        }

        pub(super) fn cell(mut self, raw: CellFile) -> Result<Cell, SceneError> {
            for (field, v) in [("base", raw.base), ("tcp", raw.tcp)] {
                if let Some((_, value, range)) = Placement::from_array(v).invalid_value() {
                    return Err(self.error(0, CellProblem::OutOfRange { field, value, range }));
                }
            }
            let robot = if Robot::names_a_file(&raw.robot) && Path::new(&raw.robot).is_relative() {
                self.dir.join(&raw.robot).display().to_string()
            } else {
                raw.robot
            };
            let singles = [(Role::Module, raw.module), (Role::Tool, raw.tool), (Role::MobileBase, raw.mobile_base)];
            let entries: Vec<(Role, Spanned<Entry>)> = singles
                .into_iter()
                .filter_map(|(role, e)| e.map(|e| (role, e)))
                .chain(raw.panel.into_iter().map(|e| (Role::Panel, e)))
                .chain(raw.obstacle.into_iter().map(|e| (Role::Obstacle, e)))
                .collect();
            if entries.len() > MAX_CELL_ENTRIES {
                let offset = entries[MAX_CELL_ENTRIES].1.span().start;
                return Err(self.error(offset, CellProblem::TooManyEntries { limit: MAX_CELL_ENTRIES }));
            }
            let mut objects = Vec::with_capacity(entries.len());
            for (role, entry) in entries {
                let (object, mount) = self.top_object(role, entry)?;
                objects.push(CellObject { role, object, mount });
            }
            objects.sort_by_key(|o| o.role);
            Ok(Cell {
                file: Some(self.path.to_path_buf()),
                robot: Some(robot),
                tip: raw.tip,
                mounting: Mounting { base: Pose::from_array(raw.base), tool: Pose::from_array(raw.tcp) },
                objects,
            })
        }

        /// A top-level entry: a file keeps its own placement and gets `pose` as its mount.
        fn top_object(&mut self, role: Role, entry: Spanned<Entry>) -> Result<(Object, Pose), SceneError> {
            let start = entry.span().start;
            let pose = self.pose(&entry, start)?;
            let e = entry.into_inner();
            if let Some(file) = &e.file {
                if e.shape.is_some() || !e.part.is_empty() {
                    return Err(self.error(start, CellProblem::SeveralKinds));
                }
                let name = trajeto_io::excerpt(file);
                let path = find(self.source, self.dir, file, Some("DEF"))
                    .ok_or_else(|| self.error(start, CellProblem::MissingFile { name: name.clone() }))?;
                let mut object = read_def_from(self.source, &path).map_err(|source| SceneError::Entry {
                    file: self.path.display().to_string(),
                    line: self.lines.line_column(self.text, start).0,
                    role: role.name(),
                    name,
                    source: Box::new(source),
                })?;
                self.count(object.primitive_count(), start)?;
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
            if let Some((_, value, range)) = placement.invalid_value() {
                return Err(self.error(start, CellProblem::OutOfRange { field: "pose", value, range }));
            }
            Ok(placement)
        }

        fn inline(&mut self, e: Entry, start: usize, placement: Placement) -> Result<Object, SceneError> {
            let object = match (e.shape, e.part.is_empty(), &e.file) {
                (_, _, Some(_)) => return Err(self.error(start, CellProblem::NestedFile)),
                (Some(shape), true, None) => {
                    if let Some((field, value, range)) = shape.invalid_dimension() {
                        return Err(self.error(start, CellProblem::OutOfRange { field, value, range }));
                    }
                    self.count(1, start)?;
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
                (Some(_), false, None) => return Err(self.error(start, CellProblem::SeveralKinds)),
                (None, true, None) => return Err(self.error(start, CellProblem::NoKind)),
            };
            Ok(object.with_provenance(self.path, self.lines.line_column(self.text, start).0))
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
        assert_eq!(cell.robot.as_deref(), Some("manutec-r3"));
        assert_eq!(cell.objects.len(), 2);
        let tool = cell.tool().unwrap();
        assert_eq!((tool.object.name.as_str(), tool.object.provenance.line), ("Pino", 6));
        let mesa = cell.with_role(Role::Obstacle).next().unwrap();
        let ObjectKind::Group(parts) = &mesa.object.kind else { panic!() };
        assert_eq!(parts[0].name, "Tampo");
        assert_eq!(parts[1].provenance.line, 17, "the line of its table header");
        let robot = cell.robot().unwrap();
        assert_eq!(robot.mounting().tool.xyz(), [0.0, 0.0, 120.0]);
        assert_eq!(robot.mounting().base.xyz(), [10.0, 0.0, 0.0]);
    }

    #[test]
    fn unknown_field_has_line_and_column() {
        let text = CELL.replace("name = \"Mesa\"", "nome = \"Mesa\"");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        let SceneError::CellSyntax { line, column, message, .. } = &e else { panic!("{e:?}") };
        assert_eq!((*line, *column), (11, 1), "{message}");
        assert!(message.contains("nome"), "{message}");
    }

    #[test]
    fn an_entry_needs_exactly_one_kind() {
        let text = CELL.replace("name = \"Pino\"\n", "name = \"Pino\"\nfile = \"x.def\"\n");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 6, problem: CellProblem::SeveralKinds, .. }), "{e:?}");
        let text = CELL.replace("shape = { cylinder = { radius_mm = 4, height_mm = 120 } }\n", "");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { line: 6, problem: CellProblem::NoKind, .. }), "{e:?}");
    }

    #[test]
    fn negative_inline_dimension_is_an_error() {
        let text = CELL.replace("radius_mm = 30", "radius_mm = -30");
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(
            matches!(&e, SceneError::Cell { line: 17, problem: CellProblem::OutOfRange { field: "radius", .. }, .. }),
            "{e:?}"
        );
    }

    #[test]
    fn missing_file_names_the_entry() {
        let text = "robot = \"kraft\"\n[[panel]]\nfile = \"NADA.DEF\"\n";
        let e = Cell::from_toml_str(text, "/nonexistent/c.toml").unwrap_err();
        assert!(
            matches!(&e, SceneError::Cell { line: 2, problem: CellProblem::MissingFile { name }, .. } if name == "NADA.DEF"),
            "{e:?}"
        );
    }

    #[test]
    fn legacy_names_resolve_without_case_or_extension() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("PINO.DEF"), "-- Pino\nSPHERE\n0\n0\n0\n0\n0\n0\n5\n").unwrap();
        let names = LegacyCellNames {
            module: Some("NULO____".into()),
            panel: Some("nulo".into()),
            obstacles: None,
            tool: Some("pino".into()),
            mobile_base: None,
        };
        let disk = Disk::unbounded();
        let cell = Cell::from_legacy_names(&disk, "manutec-r3", &names, dir.path()).unwrap();
        assert_eq!(cell.objects.len(), 1);
        assert_eq!(cell.tool().unwrap().object.name, "Pino");
        let names = LegacyCellNames { panel: Some("PAINEL99".into()), ..names };
        let e = Cell::from_legacy_names(&disk, "manutec-r3", &names, dir.path()).unwrap_err();
        assert!(matches!(&e, SceneError::MissingHeaderFile { slot: "panel", .. }), "{e:?}");
    }

    #[test]
    fn a_cell_is_read_from_memory_as_from_disk() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cells");
        let path = Path::new(dir).join("simulation3.toml");
        let from_disk = Cell::load(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = text
            .replace("file = \"thesis/PAINEL31.DEF\"", "file = \"thesis/PAINEL31.DEF\"\npose = [0, 0, 50, 0, 0, 0]");
        let memory = trajeto_io::Memory::over(std::sync::Arc::new(Disk::unbounded())).with_file(&path, edited);
        let from_memory = Cell::load_from(&memory, &path).unwrap();
        assert_eq!(from_memory.objects.len(), from_disk.objects.len());
        let panel = |c: &Cell| c.with_role(Role::Panel).nth(1).unwrap().mount.xyz();
        assert_eq!(panel(&from_disk), [0.0, 0.0, 0.0]);
        assert_eq!(panel(&from_memory), [0.0, 0.0, 50.0]);
    }

    #[test]
    fn entries_are_bounded() {
        let mut text = String::from("robot = \"kraft\"\n");
        for _ in 0..=MAX_CELL_ENTRIES {
            text.push_str("[[obstacle]]\nshape = { sphere = { radius_mm = 1 } }\n");
        }
        let e = Cell::from_toml_str(&text, "c.toml").unwrap_err();
        assert!(matches!(&e, SceneError::Cell { problem: CellProblem::TooManyEntries { .. }, .. }), "{e:?}");
    }

    #[test]
    fn legacy_none_words() {
        assert!(is_legacy_none("NULO____") && is_legacy_none(" nulo ") && is_legacy_none(""));
        assert!(!is_legacy_none("NULOS") && !is_legacy_none("PAINEL31"));
    }
}
