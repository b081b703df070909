//! [`MechanicalError`]: everything that can be wrong with a structure built from matrices and
//! elements.

use crate::equations::EquationError;

/// Why a [`MechanicalSystem`](super::MechanicalSystem) could not be built. Each variant names
/// the matrix, element or dof it is about.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MechanicalError {
    /// No dofs, or a dof listed twice.
    #[error("{0}")]
    Dofs(String),
    /// A matrix that is not `n x n` for the `n` dofs, or an entry outside it.
    #[error("matrix {matrix}: {message}")]
    Shape {
        /// `"M"`, `"D"` or `"K"`.
        matrix: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The mass matrix is missing, not symmetric or not positive definite at the defaults.
    #[error("matrix M: {0}")]
    Mass(String),
    /// An element on a dof that does not exist, or with a meaningless value.
    #[error("element {index} ({kind}): {message}")]
    Element {
        /// The element's index (0-based, in the order added).
        index: usize,
        /// Its kind, e.g. `"unilateral_spring"`.
        kind: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A value that names no parameter.
    #[error("`{name}` in {context} is not a parameter (parameters: {known})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// Where it was given.
        context: String,
        /// The parameters there are.
        known: String,
    },
    /// A forcing on a dof that does not exist.
    #[error("forcing on `{dof}`: there is no such dof")]
    UnknownDof {
        /// The dof named.
        dof: String,
    },
    /// No frequency rule, or a frequency parameter that is not one.
    #[error("{0}")]
    Frequency(String),
    /// An expression (matrix entry, forcing or force law) that does not parse or uses names it
    /// may not; `what` says which expression.
    #[error("{what}: {source}")]
    Expression {
        /// Which expression, e.g. `"forcing of q1"`, `"K[0][1]"`, `"force law of element 2"`.
        what: String,
        /// The byte offset in the expression text of the fault, when known.
        offset: Option<usize>,
        /// The underlying error.
        source: Box<EquationError>,
    },
}
