//! What can go wrong with trajectory files and edits.

use std::path::PathBuf;

use trajeto_io::excerpt;

/// A `.ref` or `.esp` file that does not fit the layout, or a trajectory that cannot be
/// written as one. Lines and columns are 1-based; `column` is the table's column (1 = `R1` or
/// `X`). Tokens from the file are quoted short.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryFileError {
    /// The first line is not a trajectory file's title: the file is not one (its content is
    /// not quoted).
    #[error("{}: not a trajectory file (its first line is not `---   TRAJETORIA   ---`)", file.display())]
    NotATrajectory { file: PathBuf },

    /// A header or column-name line is not the one the layout has at that place.
    #[error("{}:{line}: expected `{expected}`, found `{found}`", file.display())]
    Header { file: PathBuf, line: usize, expected: &'static str, found: String },

    /// The file ends inside the header.
    #[error("{}:{line}: the file ends where `{expected}` was expected", file.display())]
    Truncated { file: PathBuf, line: usize, expected: &'static str },

    /// A header line with nothing after the colon (`NULO____` is the word for none).
    #[error("{}:{line}: `{field}` has no value (write NULO____ for none)", file.display())]
    MissingValue { file: PathBuf, line: usize, field: &'static str },

    #[error("{}:{line}: {found} values where {expected} were expected", file.display())]
    ColumnCount { file: PathBuf, line: usize, expected: usize, found: usize },

    #[error("{}:{line}: column {column}: `{text}` is not a number", file.display())]
    BadNumber { file: PathBuf, line: usize, column: usize, text: String },

    #[error("{}:{line}: column {column}: `{text}` is not a finite number", file.display())]
    NonFinite { file: PathBuf, line: usize, column: usize, text: String },

    /// Something other than the colliding mark `*` after the six numbers.
    #[error("{}:{line}: `{text}` after the six values (only `*`, the colliding mark, may follow)", file.display())]
    BadMark { file: PathBuf, line: usize, text: String },

    /// A header value that could not be read back as itself.
    #[error("{}: cannot write `{field}` = \"{}\": {reason}", file.display(), excerpt(.value))]
    BadHeaderValue { file: PathBuf, field: &'static str, value: String, reason: &'static str },

    /// A point to be written holds NaN or an infinity; `point` is 1-based.
    #[error("{}: point {point}, column {column} is {value}", file.display())]
    NonFiniteValue { file: PathBuf, point: usize, column: usize, value: f64 },

    /// A trajectory that names another robot than the one it is used with.
    #[error("{}: the trajectory is for robot `{}`, not `{}`", file.display(), excerpt(.named), excerpt(.given))]
    OtherRobot { file: PathBuf, named: String, given: String },
}

/// An edit of a trajectory that cannot be done. Point numbers are 1-based, as the thesis
/// counts them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EditError {
    #[error("nothing to join")]
    NothingToJoin,

    #[error("point {number} does not exist: the trajectory has {len} points")]
    NoSuchPoint { number: usize, len: usize },

    /// Insertion goes after point `number`; 0 puts the point first.
    #[error("cannot insert after point {number}: the trajectory has {len} points")]
    InsertOutOfRange { number: usize, len: usize },

    #[error("joint {joint} of the new point is {value}")]
    NonFiniteJoint { joint: usize, value: f64 },

    /// `--keep` needs at least the first and the last point.
    #[error("cannot keep {keep} points: at least 2 (the first and the last) are kept")]
    KeepTooFew { keep: usize },

    #[error("cannot keep every 0th point")]
    ZeroStride,

    /// A range of points that is not within the trajectory (1-based, inclusive).
    #[error("points {first}..{last} are not within the trajectory's {len} points (they count from 1)")]
    BadRange { first: usize, last: usize, len: usize },
}
