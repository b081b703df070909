//! [`UserSystemError`]: everything that can be wrong with a user-defined system.

/// Why a user-defined system could not be built. Every variant names what the user wrote.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UserSystemError {
    /// The state list is empty.
    #[error("system `{system}` has no states")]
    NoStates {
        /// The system name.
        system: String,
    },
    /// A state name appears twice in the state list.
    #[error("state `{name}` is listed twice")]
    DuplicateState {
        /// The repeated name.
        name: String,
    },
    /// A parameter name appears twice in the parameter list.
    #[error("parameter `{name}` is listed twice")]
    DuplicateParameter {
        /// The repeated name.
        name: String,
    },
    /// A state, a parameter or the time `t` share a name.
    #[error("`{name}` is used as both {first} and {second}; names must be unique")]
    NameClash {
        /// The shared name.
        name: String,
        /// What it is first (`"a state"`, `"a parameter"`).
        first: &'static str,
        /// What it is as well (`"a parameter"`, `"the time variable t"`).
        second: &'static str,
    },
    /// A state or parameter name that equations could not refer to.
    #[error("`{name}` is not a valid {kind} name: {reason}")]
    InvalidName {
        /// `"state"` or `"parameter"`.
        kind: &'static str,
        /// The name as given.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A state or parameter named like a function or a constant of the equation language.
    #[error("`{name}` cannot be a {kind} name: it is the {what} `{name}` in equations")]
    ReservedName {
        /// `"state"` or `"parameter"`.
        kind: &'static str,
        /// The name as given.
        name: String,
        /// `"function"` or `"constant"`.
        what: &'static str,
    },
    /// A parameter default that is NaN or infinite.
    #[error("parameter `{name}` has the non-finite default {value}")]
    NonFiniteDefault {
        /// The parameter name.
        name: String,
        /// The default as given.
        value: f64,
    },
    /// `FrequencyKind::Parameter(index)` with an index past the parameter list.
    #[error(
        "the forcing frequency is parameter number {index} (0-based) but there are only \
         {count} parameters"
    )]
    FrequencyOutOfRange {
        /// The index given.
        index: usize,
        /// The number of parameters.
        count: usize,
    },
    /// A state without an equation.
    #[error("state `{state}` has no equation; give `{state}' = ...`")]
    MissingEquation {
        /// The state name.
        state: String,
    },
    /// An equation for a name that is not a state.
    #[error("there is an equation for `{name}`, which is not a state (the states are {states})")]
    UnknownEquation {
        /// The name the equation was given for.
        name: String,
        /// The state names, listed for the message.
        states: String,
    },
    /// Two equations for one state.
    #[error("state `{state}` has more than one equation")]
    DuplicateEquation {
        /// The state name.
        state: String,
    },
    /// An equation that is not a well-formed expression.
    #[error("cannot parse the equation of `{state}`, {equation:?}: {message}")]
    Parse {
        /// The state whose equation it is.
        state: String,
        /// The equation as given.
        equation: String,
        /// What is wrong (from this module's checks or from exmex).
        message: String,
    },
    /// A name in an equation that is not a state, parameter, `t`, `pi` or function.
    #[error(
        "unknown {what} `{symbol}` in the equation of `{state}`, {equation:?}; allowed: {allowed}"
    )]
    UnknownSymbol {
        /// The state whose equation it is.
        state: String,
        /// The equation as given.
        equation: String,
        /// The unknown name.
        symbol: String,
        /// `"name"` or `"function"`.
        what: &'static str,
        /// What may be used in its place.
        allowed: String,
    },
    /// An equation over one of the size limits (length, nesting, distinct names).
    #[error("the equation of `{state}` is too complex: {reason}")]
    TooComplex {
        /// The state whose equation it is.
        state: String,
        /// Which limit and by how much.
        reason: String,
    },
    /// exmex failed to differentiate an equation (not expected for the supported functions).
    #[error(
        "cannot differentiate the equation of `{state}` with respect to `{variable}`: {message}"
    )]
    Derivative {
        /// The state whose equation it is.
        state: String,
        /// The variable of the derivative.
        variable: String,
        /// The exmex message.
        message: String,
    },
    /// Not the user's fault: the construction thread could not start, or exmex panicked.
    #[error("internal error: {message}")]
    Internal {
        /// What happened.
        message: String,
    },
}
