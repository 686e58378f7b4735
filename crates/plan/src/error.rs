//! The errors of the planning crate.

use trajeto_kin::KinError;

/// What can go wrong when reading or planning a task.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    #[error("cannot read {file}: {reason}")]
    Io { file: String, reason: String },

    /// The task file is not valid TOML or does not fit the format.
    #[error("{file}:{line}:{column}: {message}")]
    Task { file: String, line: usize, column: usize, message: String },

    /// The task file is well formed but asks for something impossible.
    #[error("{file}: {message}")]
    InvalidTask { file: String, message: String },

    /// A segment's path cannot be built.
    #[error("segment {segment}: {reason}")]
    Segment { segment: usize, reason: String },

    /// A path's geometry is degenerate.
    #[error("{reason}")]
    BadPath { reason: String },

    #[error(transparent)]
    Kinematics(#[from] KinError),
}
