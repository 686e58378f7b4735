//! What kind of failure an error is, for callers that act on the kind rather than the detail:
//! a server maps it to a status code, the command line to an exit code.

/// The kind of an error. Every error type of the workspace has a `kind()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The input is malformed or asks for something impossible: fix the input (HTTP 400/422).
    BadInput,
    /// A file, robot, point or other named thing does not exist (404).
    NotFound,
    /// The request is well formed but not allowed: a path outside the root, an output that
    /// would overwrite an input, a file that is not a regular file (403).
    Refused,
    /// The request clashes with the current state: a file changed on disk since it was read,
    /// a lock held by someone else (409).
    Conflict,
    /// Something failed that the caller cannot fix: an I/O error, a bug (500).
    Internal,
}

impl ErrorKind {
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::BadInput => "bad input",
            ErrorKind::NotFound => "not found",
            ErrorKind::Refused => "refused",
            ErrorKind::Conflict => "conflict",
            ErrorKind::Internal => "internal",
        }
    }
}

impl std::fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
