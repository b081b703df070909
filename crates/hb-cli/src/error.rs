//! [`CliError`]: everything that ends a command early, with its exit code
//! (2 bad input, 1 numerical failure; see docs/CLI.md).

use std::ops::Range;

use hb_core::HbError;
use thiserror::Error;

use crate::source::{Location, SourceFile};

/// Exit code for bad input (spec, flags).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a numerical failure.
pub const EXIT_NUMERICAL: u8 = 1;

/// An error of the `hb` command.
#[derive(Debug, Error)]
pub enum CliError {
    /// Something wrong in a spec file, at a position.
    #[error("{location}: {message}{snippet}")]
    Spec {
        /// Where.
        location: Location,
        /// What is wrong and what was expected.
        message: String,
        /// The offending line with carets (may be empty).
        snippet: String,
    },
    /// A flag or argument that cannot be used.
    #[error("{0}")]
    Usage(String),
    /// The spec file cannot be read.
    #[error("cannot read `{path}`: {source}")]
    Read {
        /// The path as given.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// An output file cannot be written.
    #[error("cannot write `{path}`: {source}")]
    Write {
        /// The path as given.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Newton's method stopped without converging (what was computed has been printed).
    #[error("Newton's method did not converge: {reason} after {iterations} iterations (residual norm {residual_norm:.3e})")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// The final residual norm.
        residual_norm: f64,
        /// Why it stopped.
        reason: &'static str,
    },
    /// A continuation branch stopped before the end of its interval (what was computed has
    /// been printed and written).
    #[error("the branch stopped early at {parameter} = {value}: {reason}")]
    BranchStopped {
        /// The continuation parameter.
        parameter: String,
        /// Its value at the last point.
        value: f64,
        /// Why.
        reason: String,
    },
    /// A numerical failure reported by hb-core (non-finite values, singular Jacobian, ...).
    #[error("numerical failure: {0}")]
    Numerical(HbError),
    /// A plot could not be drawn or written (the numeric output has been printed first).
    #[error("{0}")]
    Plot(String),
    /// A result could not be encoded as JSON.
    #[error("cannot encode the result as JSON: {0}")]
    Encode(#[from] serde_json::Error),
}

impl CliError {
    /// An error at `span` of `source`.
    pub fn at(source: &SourceFile, span: &Range<usize>, message: impl Into<String>) -> Self {
        CliError::Spec {
            location: source.locate(span.start),
            message: message.into(),
            snippet: source.snippet(span),
        }
    }

    /// The error of writing `path`, for `map_err`.
    pub fn writing(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
        move |source| CliError::Write {
            path: path.display().to_string(),
            source,
        }
    }

    /// Maps an hb-core error: invalid input and a problem too large for the memory limit are
    /// bad input (prefixed by `context`, e.g. the file name), anything else a numerical
    /// failure.
    pub fn from_core(context: &str, e: HbError) -> Self {
        match e {
            HbError::InvalidInput(msg) => CliError::Usage(format!("{context}: {msg}")),
            HbError::TooLarge {
                estimate,
                limit,
                components,
            } => CliError::Usage(format!(
                "{context}: {}; pass --force to run anyway",
                crate::memory::too_large(estimate, limit, &components)
            )),
            other => CliError::Numerical(other),
        }
    }

    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::NotConverged { .. }
            | CliError::BranchStopped { .. }
            | CliError::Numerical(_)
            | CliError::Plot(_)
            | CliError::Encode(_) => EXIT_NUMERICAL,
            CliError::Spec { .. }
            | CliError::Usage(_)
            | CliError::Read { .. }
            | CliError::Write { .. } => EXIT_BAD_INPUT,
        }
    }
}
