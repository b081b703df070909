//! Errors of the harmonic-balance core.
//!
//! Two kinds of failure, kept apart because the CLI answers them differently (exit 2 and
//! exit 1, see docs/cli.md):
//! - [`HbError::InvalidInput`] (and [`HbError::TooLarge`]): the input itself is not
//!   acceptable (a harmonic count out of range, a guess of the wrong length, an unknown
//!   parameter, a non-positive frequency given by the user);
//! - everything else is a numerical failure on acceptable input: an iterate left the domain
//!   of the equations ([`HbError::Numerical`]), an iteration did not converge
//!   ([`HbError::NoConvergence`]), the time integrator failed ([`HbError::Integration`]), a
//!   singular Jacobian or a non-finite value. Each names the [`Stage`] that failed.

use std::fmt;

use thiserror::Error;

/// `v` for a message: the shortest round-trip decimal, in exponent form when it would
/// otherwise be long (`1e-300`, not three hundred zeros; `0.01` stays `0.01`).
pub fn number(v: f64) -> String {
    decimal_below(v, 1e15)
}

/// `v` as the shortest round-trip decimal, in exponent form when its magnitude is below
/// `1e-4` or at least `upper` (the CLI's tables use `1e6`, messages [`number`]'s `1e15`).
pub fn decimal_below(v: f64, upper: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..upper).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Where in the method a numerical failure happened: what was being computed and, inside
/// Newton's method, at which iteration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stage {
    /// What was being computed or solved, e.g. `the bordered system`, `the Hill
    /// eigenproblem`.
    pub what: String,
    /// The iteration of Newton's method on `what`, if it happened inside one: `Some(0)` at
    /// the guess, `Some(k)` in iteration `k` (counted from 1).
    pub newton_iteration: Option<usize>,
}

impl Stage {
    /// The stage `what`, outside any Newton iteration.
    pub fn new(what: impl Into<String>) -> Self {
        Self {
            what: what.into(),
            newton_iteration: None,
        }
    }

    /// The stage `what` in iteration `k` of Newton's method (`0`: at the guess).
    pub fn newton(what: impl Into<String>, k: usize) -> Self {
        Self {
            what: what.into(),
            newton_iteration: Some(k),
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.newton_iteration {
            None => write!(f, "{}", self.what),
            Some(0) => write!(f, "Newton on {}, at the guess", self.what),
            Some(k) => write!(f, "Newton on {}, iteration {k}", self.what),
        }
    }
}

/// Everything that can go wrong in hb-core, as a value.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum HbError {
    /// An input (harmonic count, sample count, parameter vector, guess) is not acceptable.
    /// Only for what the caller gave; a failure of the method on acceptable input is one of
    /// the numerical variants.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A numerical failure on acceptable input that no more specific variant describes: an
    /// iterate left the domain of the equations (a base frequency that is no longer
    /// positive, a free parameter or an output that became non-finite), an eigenproblem
    /// failed, a search found nothing.
    #[error("{stage}: {detail}")]
    Numerical {
        /// Where it happened.
        stage: Stage,
        /// What happened.
        detail: String,
    },
    /// The right-hand side or its Jacobian produced a non-finite value.
    #[error("the system produced a non-finite value in {what} of state `{state}` at time sample {sample} (t = {time})")]
    NonFinite {
        /// `"f"` or `"df/dx"`.
        what: &'static str,
        /// The state (equation) name.
        state: String,
        /// The collocation sample index.
        sample: usize,
        /// The time of that sample.
        time: f64,
    },
    /// The linear solve failed or produced non-finite values: the Jacobian is singular or nearly
    /// so (e.g. at a fold; continuation passes such points).
    #[error("the Jacobian is singular or nearly singular at iteration {iteration}; near a fold or bifurcation, use continuation")]
    SingularJacobian {
        /// The Newton iteration at which it happened.
        iteration: usize,
    },
    /// An iteration that a computation starts from did not converge (e.g. the first point of
    /// a branch, or the forward solve before an inverse problem).
    #[error("no convergence: {message}")]
    NoConvergence {
        /// The iteration that did not converge.
        stage: Stage,
        /// What happened and what to do, the whole message after `no convergence: `.
        message: String,
    },
    /// The time integrator failed.
    #[error("time integration failed: {message}")]
    Integration {
        /// The integration that failed (a simulation, a monodromy matrix, a warm start).
        stage: Stage,
        /// What happened, the whole message after `time integration failed: `.
        message: String,
    },
    /// The computation would need more memory than allowed (estimated from the sizes alone,
    /// before anything big is allocated; see [`crate::resources`]). The sizes are in bytes; a
    /// front end prints them with units.
    #[error(
        "the computation needs about {estimate} bytes of memory ({}), above the limit of {limit} bytes",
        list_components(components)
    )]
    TooLarge {
        /// The estimated total, in bytes.
        estimate: u64,
        /// The limit it exceeds, in bytes.
        limit: u64,
        /// Every component, largest first, with its size in bytes, e.g.
        /// `("dense LU of 70002 unknowns", 39200000000)`.
        components: Vec<(String, u64)>,
    },
}

/// `what N bytes, what N bytes, ...` for [`HbError::TooLarge`].
fn list_components(components: &[(String, u64)]) -> String {
    components
        .iter()
        .map(|(what, bytes)| format!("{what} {bytes} bytes"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl HbError {
    /// A numerical failure at `stage`.
    pub fn numerical(stage: Stage, detail: impl Into<String>) -> Self {
        HbError::Numerical {
            stage,
            detail: detail.into(),
        }
    }

    /// An iteration at `stage` that did not converge.
    pub fn no_convergence(stage: Stage, message: impl Into<String>) -> Self {
        HbError::NoConvergence {
            stage,
            message: message.into(),
        }
    }

    /// A failed time integration at `stage`.
    pub fn integration(stage: Stage, message: impl Into<String>) -> Self {
        HbError::Integration {
            stage,
            message: message.into(),
        }
    }

    /// Whether this is bad input ([`HbError::InvalidInput`], [`HbError::TooLarge`]) rather
    /// than a numerical failure on acceptable input.
    pub fn is_input(&self) -> bool {
        matches!(self, HbError::InvalidInput(_) | HbError::TooLarge { .. })
    }

    /// Places a [`HbError::Numerical`] failure that names no Newton iteration in iteration
    /// `k` of Newton's method (`0`: at the guess); any other error is returned unchanged.
    pub fn in_newton_iteration(self, k: usize) -> Self {
        match self {
            HbError::Numerical { mut stage, detail } if stage.newton_iteration.is_none() => {
                stage.newton_iteration = Some(k);
                HbError::Numerical { stage, detail }
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_numerical_failure_names_its_stage_and_newton_iteration() {
        let e = HbError::numerical(Stage::new("the bordered system"), "omega left");
        assert_eq!(e.to_string(), "the bordered system: omega left");
        assert!(!e.is_input());
        let e = e.in_newton_iteration(3);
        assert_eq!(
            e.to_string(),
            "Newton on the bordered system, iteration 3: omega left"
        );
        // The innermost iteration is kept.
        assert_eq!(e.clone().in_newton_iteration(7), e);
        let at_guess = HbError::numerical(Stage::new("x"), "y").in_newton_iteration(0);
        assert_eq!(at_guess.to_string(), "Newton on x, at the guess: y");
        assert!(HbError::InvalidInput("z".into()).is_input());
    }

    #[test]
    fn the_stage_of_no_convergence_and_integration_is_not_displayed() {
        let e = HbError::no_convergence(Stage::new("shooting"), "it stalled");
        assert_eq!(e.to_string(), "no convergence: it stalled");
        let e = HbError::integration(Stage::new("a simulation"), "step too small");
        assert_eq!(e.to_string(), "time integration failed: step too small");
    }
}
