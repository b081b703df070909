//! Errors of the harmonic-balance core.

use thiserror::Error;

/// Everything that can go wrong in hb-core, as a value.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum HbError {
    /// An input (harmonic count, sample count, parameter vector, guess) is not acceptable.
    #[error("invalid input: {0}")]
    InvalidInput(String),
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
    #[error("no convergence: {0}")]
    NoConvergence(String),
    /// The time integrator failed.
    #[error("time integration failed: {0}")]
    Integration(String),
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
