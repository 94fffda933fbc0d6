//! Errors: every message names the file, the field and what to do about it.

use std::path::PathBuf;

/// Result alias of the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A problem with one field of a scenario, found after parsing.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// Dotted path of the field, e.g. `vehicles.list[2].start_km`.
    pub field: String,
    /// What is wrong with the value.
    pub problem: String,
    /// What is allowed, or how to fix it.
    pub fix: String,
}

impl FieldError {
    /// Creates a field error.
    pub fn new(field: impl Into<String>, problem: impl Into<String>, fix: impl Into<String>) -> Self {
        Self { field: field.into(), problem: problem.into(), fix: fix.into() }
    }
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "field `{}`: {}; {}", self.field, self.problem, self.fix)
    }
}

/// Errors of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scenario file is not valid TOML or does not match the schema
    /// (the message carries the parser's line and column).
    #[error("{file}: {message}")]
    Parse {
        /// The file that failed to parse.
        file: String,
        /// The parser's message, with line, column and field.
        message: String,
    },
    /// A field holds a value outside what is allowed.
    #[error("{file}: {error}")]
    Invalid {
        /// The scenario's file (or `<built-in default>`).
        file: String,
        /// The offending field.
        error: FieldError,
    },
    /// A file could not be read or written.
    #[error("{}: cannot {action}: {error}", path.display())]
    Io {
        /// The path involved.
        path: PathBuf,
        /// What was being done ("read the scenario", "write", ...).
        action: &'static str,
        /// The underlying error (shown in the message, not chained, so it is printed once).
        error: std::io::Error,
    },
    /// A data file (currents) could not be used.
    #[error("{file}: {message}")]
    Data {
        /// The file (or files).
        file: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// Random drawing could not produce a valid scenario.
    #[error("{file}: field `{field}`: no valid draw after {attempts} attempts ({why}); {fix}")]
    Draw {
        /// The scenario's file.
        file: String,
        /// The random block that could not be drawn.
        field: String,
        /// How many draws were tried.
        attempts: usize,
        /// The last reason a draw was rejected.
        why: String,
        /// What to change.
        fix: String,
    },
}

impl Error {
    /// Wraps an I/O error with the path it concerns and what was being done.
    pub fn io(path: impl Into<PathBuf>, action: &'static str, error: std::io::Error) -> Self {
        Error::Io { path: path.into(), action, error }
    }
}
