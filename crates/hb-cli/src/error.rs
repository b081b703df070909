//! [`CliError`]: everything that ends a command early, with its exit code
//! (2 bad input, 1 numerical failure; see docs/cli.md).

use std::ops::Range;

use hb_core::HbError;
use thiserror::Error;

use crate::source::{Location, SourceFile};

/// Exit code for bad input (spec, flags).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a numerical failure.
pub const EXIT_NUMERICAL: u8 = 1;

/// ` (the temporary file for `TARGET`)`, or nothing.
fn for_target(target: Option<&str>) -> String {
    target.map_or_else(String::new, |t| format!(" (the temporary file for `{t}`)"))
}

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
    /// An output file (`--out`, `--plot`, a journal, a lock, stdout) cannot be written: exit 2
    /// whichever it is, the message naming the file that failed.
    #[error("cannot write `{path}`{}: {source}", for_target(.target.as_deref()))]
    Write {
        /// The file that failed (the output, or the temporary file beside it).
        path: String,
        /// The output a temporary file was written for, when `path` is that temporary file.
        target: Option<String>,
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
    /// A numerical failure reported by hb-core (singular Jacobian, no convergence, an iterate
    /// that left the domain, ...): its message names the stage that failed.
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
    /// An error at `span` of `source`. The empty span `0..0` stands for the spec as a whole
    /// (a section it lacks): that is [`CliError::missing`], with no caret under whatever line
    /// (often a comment) comes first.
    pub fn at(source: &SourceFile, span: &Range<usize>, message: impl Into<String>) -> Self {
        if *span == (0..0) {
            return Self::missing(source, message);
        }
        CliError::Spec {
            location: source.locate(span.start),
            message: message.into(),
            snippet: source.snippet(span),
        }
    }

    /// An error about something the spec lacks (a section a command needs): located at the
    /// end of the file, where it would be added, with no line to point at.
    pub fn missing(source: &SourceFile, message: impl Into<String>) -> Self {
        CliError::Spec {
            location: source.locate(source.text.len()),
            message: message.into(),
            snippet: String::new(),
        }
    }

    /// The error of writing `path`, for `map_err`.
    pub fn writing(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
        move |source| CliError::Write {
            path: path.display().to_string(),
            target: None,
            source,
        }
    }

    /// The error of writing the temporary file `tmp` for the output `target`, for `map_err`.
    pub fn writing_temporary<'p>(
        tmp: &'p std::path::Path,
        target: &'p std::path::Path,
    ) -> impl FnOnce(std::io::Error) -> CliError + 'p {
        move |source| CliError::Write {
            path: tmp.display().to_string(),
            target: Some(target.display().to_string()),
            source,
        }
    }

    /// Maps an hb-core error: invalid input and a problem too large for the memory limit are
    /// bad input (prefixed by `context`, e.g. the file name; exit 2), anything else
    /// ([`HbError::Numerical`], [`HbError::NoConvergence`], [`HbError::Integration`], a
    /// singular Jacobian, ...) a numerical failure on acceptable input (exit 1), whose message
    /// names the stage that failed (see docs/cli.md).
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
            other => {
                debug_assert!(!other.is_input());
                CliError::Numerical(other)
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use hb_core::Stage;

    #[test]
    fn a_missing_section_points_at_the_end_of_the_file_without_a_caret() {
        let source = SourceFile::new("s.toml", "# a comment\n[system]\nbuiltin = \"sleigh\"\n");
        let e = CliError::at(&source, &(0..0), "the spec has no [target] section");
        assert_eq!(
            e.to_string(),
            "s.toml:4:1: the spec has no [target] section"
        );
        // A real span keeps its caret.
        let e = CliError::at(&source, &(12..20), "here");
        assert!(e.to_string().contains("2 | [system]\n  | ^^^^^^^^"), "{e}");
    }

    #[test]
    fn numerical_failures_of_hb_core_exit_1_naming_the_stage_bad_input_exits_2() {
        let e = CliError::from_core(
            "spec.toml",
            HbError::numerical(Stage::newton("the bordered system", 3), "omega left"),
        );
        assert_eq!(e.exit_code(), EXIT_NUMERICAL);
        assert_eq!(
            e.to_string(),
            "numerical failure: Newton on the bordered system, iteration 3: omega left"
        );
        let e = CliError::from_core(
            "spec.toml",
            HbError::no_convergence(Stage::new("shooting"), "it stalled"),
        );
        assert_eq!(e.exit_code(), EXIT_NUMERICAL);
        assert_eq!(
            e.to_string(),
            "numerical failure: no convergence: it stalled"
        );
        let e = CliError::from_core("spec.toml", HbError::InvalidInput("H = 0".into()));
        assert_eq!(e.exit_code(), EXIT_BAD_INPUT);
        assert_eq!(e.to_string(), "spec.toml: H = 0");
    }
}
