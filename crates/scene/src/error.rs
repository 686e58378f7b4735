//! The errors of the scene crate.

use trajeto_io::{ErrorCode, ErrorKind, FileError, Short};
use trajeto_kin::KinError;

/// What can go wrong when reading objects and cells or naming collision tests.
///
/// Parser errors carry the file and the 1-based line (and column for TOML) they point at.
/// Tokens from the input are quoted short (see [`trajeto_io::excerpt`]), and never a whole
/// line of a file that may not be a definition file at all.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    #[error(transparent)]
    File(#[from] FileError),

    /// A definition file ends before a value it must have.
    #[error("{file}:{line}: missing {expected}")]
    MissingValue { file: String, line: usize, expected: &'static str },

    /// A value that must be a number is not one.
    #[error("{file}:{line}: expected {expected} (a number), found `{found}`")]
    NotANumber { file: String, line: usize, expected: &'static str, found: String },

    /// A number outside the range its field allows.
    #[error("{file}:{line}: {field} = {} is out of range: {range}", Short(*.value))]
    OutOfRange { file: String, line: usize, field: &'static str, value: f64, range: &'static str },

    /// The first value line is not a primitive's keyword. `found` is quoted only when it
    /// looks like a misspelt keyword.
    #[error("{file}:{line}: {} (expected PAVE, CYLINDRE, SPHERE or COMPOSE): is this a definition file?", found.as_ref().map_or("no keyword".to_string(), |f| format!("unknown keyword `{f}`")))]
    UnknownKeyword { file: String, line: usize, found: Option<String> },

    /// A COMPOSE names a file that does not exist (looked up without regard to case).
    #[error("{file}:{line}: child file `{child}` not found")]
    MissingChild { file: String, line: usize, child: String },

    /// A COMPOSE lists more than its five slots.
    #[error("{file}:{line}: a COMPOSE has exactly five child slots; this is a sixth")]
    TooManyChildren { file: String, line: usize },

    /// COMPOSE files include each other in a loop.
    #[error("{file}:{line}: `{child}` includes itself (cycle {})", chain.join(" → "))]
    CompositeCycle { file: String, line: usize, child: String, chain: Vec<String> },

    /// An object tree or a cell expands to more primitives than a scene may hold.
    #[error("{file}:{line}: more than {limit} primitives")]
    TooManyParts { file: String, line: usize, limit: usize },

    /// A definition file has a value line where its format has none.
    #[error("{file}:{line}: unexpected `{found}` after the end of the object")]
    UnexpectedLine { file: String, line: usize, found: String },

    /// A cell file is not valid TOML or does not fit the format.
    #[error("{file}:{line}:{column}: {message}")]
    CellSyntax { file: String, line: usize, column: usize, message: String },

    /// A cell file that is well formed but describes an impossible cell.
    #[error("{file}:{line}:{column}: {problem}")]
    Cell { file: String, line: usize, column: usize, problem: CellProblem },

    /// A file a cell entry names could not be read.
    #[error("{file}:{line}: the {role} entry's file `{name}`")]
    Entry { file: String, line: usize, role: &'static str, name: String, source: Box<SceneError> },

    /// A file a trajectory's header names (Annex XI.6) is not there.
    #[error(
        "the trajectory's header names {slot} `{name}`, which is not in {dir} (names are matched without regard to case, .def optional)"
    )]
    MissingHeaderFile { slot: &'static str, name: String, dir: String },

    /// A cell without a robot was asked for its robot (a lone `.def` file, say).
    #[error("the scene names no robot")]
    NoRobot,

    /// A collision test name is not one of Annex VIII.2.4's.
    #[error("unknown collision test `{name}` (valid tests: {valid})")]
    UnknownTest { name: String, valid: String },

    /// A view name is not one of the drawing's.
    #[error("unknown view `{name}` (valid views: {valid})")]
    UnknownView { name: String, valid: String },

    /// A collision engine name is not `thesis` or `exact`.
    #[error("unknown collision engine `{name}` (valid engines: thesis, exact)")]
    UnknownEngine { name: String },

    /// A drawing option outside its range.
    #[error("{option}: {range}")]
    BadRenderOption { option: &'static str, range: &'static str },

    #[error(transparent)]
    Robot(#[from] KinError),
}

impl SceneError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            SceneError::File(e) => e.kind(),
            SceneError::Robot(e) => e.kind(),
            SceneError::Entry { source, .. } => source.kind(),
            SceneError::MissingChild { .. } | SceneError::MissingHeaderFile { .. } => ErrorKind::NotFound,
            _ => ErrorKind::BadInput,
        }
    }

    /// Its id and params: a file that does not read as a definition or a cell is `bad_file`.
    pub fn code(&self) -> ErrorCode {
        let whole = self.to_string();
        match self {
            SceneError::File(e) => e.code(),
            SceneError::Robot(e) => e.code(),
            SceneError::Entry { source, .. } => source.code(),
            SceneError::MissingChild { file, child, .. } => {
                ErrorCode::new("no_file").text("path", child).text("named_by", file)
            }
            SceneError::MissingHeaderFile { name, dir, .. } => {
                ErrorCode::new("no_file").text("path", name).text("named_by", dir)
            }
            SceneError::MissingValue { file, line, .. }
            | SceneError::NotANumber { file, line, .. }
            | SceneError::OutOfRange { file, line, .. }
            | SceneError::UnknownKeyword { file, line, .. }
            | SceneError::TooManyChildren { file, line }
            | SceneError::CompositeCycle { file, line, .. }
            | SceneError::TooManyParts { file, line, .. }
            | SceneError::UnexpectedLine { file, line, .. }
            | SceneError::CellSyntax { file, line, .. }
            | SceneError::Cell { file, line, .. } => ErrorCode::bad_file(file, Some(*line), &whole),
            SceneError::NoRobot => ErrorCode::new("no_robot"),
            SceneError::UnknownTest { name, .. }
            | SceneError::UnknownView { name, .. }
            | SceneError::UnknownEngine { name } => {
                ErrorCode::new("unknown_name").text("name", name).text("problem", whole)
            }
            SceneError::BadRenderOption { option, range } => {
                ErrorCode::new("bad_option").text("option", option).text("range", range)
            }
        }
    }
}

/// Why a well-formed cell file describes an impossible cell.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CellProblem {
    #[error("give one of `file`, `shape` or `part`, not several")]
    SeveralKinds,
    #[error("an object needs `file`, `shape` or `part`")]
    NoKind,
    #[error("`file` is only allowed in a top-level entry")]
    NestedFile,
    #[error("definition file `{name}` not found")]
    MissingFile { name: String },
    #[error("`{field}` = {} is out of range: {range}", Short(*.value))]
    OutOfRange { field: &'static str, value: f64, range: &'static str },
    #[error("more than {limit} entries (a cell may have at most {limit})")]
    TooManyEntries { limit: usize },
}
