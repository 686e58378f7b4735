//! The errors of the scene crate.

use trajeto_kin::KinError;

/// What can go wrong when reading objects and cells or naming collision tests.
///
/// Parser errors carry the file and the 1-based line (and column for TOML) they point at.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A file could not be read or written.
    #[error("{file}: {reason}")]
    Io { file: String, reason: String },

    /// A definition file ends before a value it must have.
    #[error("{file}:{line}: missing {expected}")]
    MissingValue { file: String, line: usize, expected: &'static str },

    /// A value that must be a (finite) number is not one.
    #[error("{file}:{line}: expected {expected} (a number), found `{found}`")]
    NotANumber { file: String, line: usize, expected: &'static str, found: String },

    /// A dimension is negative.
    #[error("{file}:{line}: {field} must not be negative, found {value}")]
    NegativeDimension { file: String, line: usize, field: &'static str, value: f64 },

    /// The primitive keyword is none of PAVE, CYLINDRE, SPHERE, COMPOSE.
    #[error("{file}:{line}: unknown keyword `{found}` (expected PAVE, CYLINDRE, SPHERE or COMPOSE)")]
    UnknownKeyword { file: String, line: usize, found: String },

    /// A COMPOSE names a file that does not exist (looked up without regard to case).
    #[error("{file}:{line}: child file `{child}` not found")]
    MissingChild { file: String, line: usize, child: String },

    /// A COMPOSE lists more than its five slots.
    #[error("{file}:{line}: a COMPOSE has exactly five child slots; this is a sixth")]
    TooManyChildren { file: String, line: usize },

    /// COMPOSE files include each other in a loop.
    #[error("{file}:{line}: `{child}` includes itself (cycle {})", chain.join(" → "))]
    CompositeCycle { file: String, line: usize, child: String, chain: Vec<String> },

    /// A COMPOSE tree expands to more objects than a scene may hold.
    #[error("{file}:{line}: the object expands to more than {limit} parts")]
    TooManyObjects { file: String, line: usize, limit: usize },

    /// A definition file has a line where its format has none.
    #[error("{file}:{line}: unexpected `{found}` after the end of the object")]
    UnexpectedLine { file: String, line: usize, found: String },

    /// A cell file is not valid TOML, does not fit the format or describes an impossible cell.
    #[error("{file}:{line}:{column}: {message}")]
    Cell { file: String, line: usize, column: usize, message: String },

    /// A collision test name is not one of Annex VIII.2.4's.
    #[error("unknown collision test `{name}` (valid tests: {valid})")]
    UnknownTest { name: String, valid: String },

    /// A view name is not one of the drawing's.
    #[error("unknown view `{name}` (valid views: {valid})")]
    UnknownView { name: String, valid: String },

    /// A collision engine name is not `thesis` or `exact`.
    #[error("unknown collision engine `{name}` (valid engines: thesis, exact)")]
    UnknownEngine { name: String },

    /// The cell's robot could not be loaded.
    #[error(transparent)]
    Robot(#[from] KinError),
}
