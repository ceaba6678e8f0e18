//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in `siams-report`: bad input data (named precisely), numerical
/// failures, drawing and file errors.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A series, data set or figure had nothing in it.
    #[error("{what} is empty")]
    Empty {
        /// What was empty, e.g. "sample a" or "series \"SIAMS\"".
        what: String,
    },
    /// A value was NaN or infinite.
    #[error("{what} has a non-finite value ({value}) at index {index}")]
    NonFinite {
        /// Where the value was.
        what: String,
        /// Its index in that collection.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two collections that must have the same length did not.
    #[error("{what}: expected length {expected}, found {found}")]
    LengthMismatch {
        /// Which collection.
        what: String,
        /// The length it had to have.
        expected: usize,
        /// The length it had.
        found: usize,
    },
    /// Too few samples for the statistic.
    #[error("not enough samples in {what}: {found} (need at least {needed})")]
    NotEnoughSamples {
        /// Which sample.
        what: String,
        /// How many it had.
        found: usize,
        /// How many are needed.
        needed: usize,
    },
    /// An argument or a value outside the range it must lie in (the message says which).
    #[error("invalid input: {0}")]
    Invalid(String),
    /// A numerical routine failed (e.g. the SVD did not converge).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// The DejaVu font could not be registered with plotters.
    #[error("could not register the figure font")]
    Font,
    /// plotters reported an error while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl ReportError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::Invalid(message.into())
    }

    pub(crate) fn empty(what: impl Into<String>) -> Self {
        Self::Empty { what: what.into() }
    }
}

/// Returns an error for the first non-finite value of `values`, which `what` names.
pub(crate) fn check_finite<I>(what: impl FnOnce() -> String, values: I) -> Result<(), ReportError>
where
    I: IntoIterator<Item = f64>,
{
    match values.into_iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, value)) => Err(ReportError::NonFinite {
            what: what(),
            index,
            value,
        }),
        None => Ok(()),
    }
}
