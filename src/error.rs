//! The library's error types.
//!
//! Input errors carry the file, the line and column, the key and what was expected, so that an
//! engineer can fix an inventory without reading code. Numerical failures say where they
//! happened (step, time, cause). The CLI maps [`Error::is_input`] to exit status 2 and anything
//! else to 3.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// Result alias for the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in spancheck's library.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("failed to {action} {path}")]
    Io {
        /// "read", "write", …
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// An input file is malformed or a value is out of range.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A request names something the inventory does not hold, or combines options that do
    /// not fit together.
    #[error("{0}")]
    Usage(String),
    /// The time integration became unbounded or produced non-finite numbers.
    #[error("simulation diverged at step {step} (t = {time_s:.4} s): {cause}")]
    Diverged {
        /// Time step index at which growth was detected.
        step: usize,
        /// Simulated time at that step.
        time_s: f64,
        /// What was observed.
        cause: String,
    },
    /// A signal metric could not be computed.
    #[error("signal metric: {0}")]
    Signal(#[from] crate::signal::SignalError),
    /// A rule table is malformed.
    #[error(transparent)]
    Codes(#[from] crate::codes::CodesError),
    /// A set of shard results cannot be merged, or a shard request is malformed.
    #[error(transparent)]
    Shard(#[from] crate::shard::ShardError),
    /// A matrix that must be positive definite was not (a modelling bug or absurd input).
    #[error("{what}: {source}")]
    Factorisation {
        /// Which matrix.
        what: &'static str,
        /// The factorisation failure.
        source: crate::fe::band::BandError,
    },
    /// A number is out of its documented bound, or the resource estimate exceeds a ceiling
    /// ([`crate::bounds`]).
    #[error(transparent)]
    Bounds(#[from] crate::bounds::BoundsError),
    /// The modal analysis failed (a mechanism, or no convergence).
    #[error(transparent)]
    Modal(crate::fe::eigen::EigenError),
}

impl Error {
    /// True when the error is the user's input (exit status 2) rather than an internal failure.
    #[must_use]
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_)
                | Error::Usage(_)
                | Error::Io { .. }
                | Error::Codes(_)
                | Error::Shard(_)
                | Error::Bounds(_)
        )
    }
}

/// A problem in an input file, located as precisely as the parser allows.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct InputError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line and column, where known.
    pub position: Option<(usize, usize)>,
    /// Dotted key path, e.g. `bridge[1] (id "IR-25.28").span_m`.
    pub key: String,
    /// What was wrong and what was expected.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.key, self.message)
        }
    }
}

/// 1-based (line, column) of a byte offset in `src`.
#[must_use]
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
    (line, col)
}
