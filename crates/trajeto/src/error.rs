//! How a command fails: a usage error (exit 2) or a failure (exit 1) with its causes.

use trajeto_io::message_chain;

/// A command's failure.
#[derive(Debug)]
pub enum CliError {
    /// The arguments do not fit together: exit 2, as clap's own usage errors.
    Usage(String),
    /// The work failed: exit 1.
    Failed(Box<dyn std::error::Error + Send + Sync>),
}

pub type CliResult<T> = Result<T, CliError>;

impl CliError {
    pub fn message(text: impl Into<String>) -> Self {
        CliError::Failed(text.into().into())
    }

    pub fn usage(text: impl Into<String>) -> Self {
        CliError::Usage(text.into())
    }

    /// The message and its causes on one line.
    pub fn text(&self) -> String {
        match self {
            CliError::Usage(text) => text.clone(),
            CliError::Failed(e) => message_chain(e.as_ref()),
        }
    }
}

impl<E: std::error::Error + Send + Sync + 'static> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError::Failed(Box::new(e))
    }
}
