//! [`EquationError`]: everything that can be wrong with an equation-defined system, and
//! [`Location`]: what each error is about.

/// Why an equation-defined system could not be built. Every variant names what the user
/// wrote; [`EquationError::location`] says which piece it is about.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EquationError {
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
    /// The builder was given neither a forcing-frequency parameter nor `autonomous`.
    #[error(
        "system `{system}` has no frequency rule: name its forcing-frequency parameter or \
         make it autonomous"
    )]
    NoFrequency {
        /// The system name.
        system: String,
    },
    /// The builder's forcing-frequency parameter is not one of its parameters.
    #[error("the forcing frequency `{name}` is not a parameter; the parameters are: {parameters}")]
    UnknownFrequency {
        /// The name given.
        name: String,
        /// The parameter names, listed for the message (`none` if there are none).
        parameters: String,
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
        /// The byte offset in `equation` of the fault, when one place is at fault (not for an
        /// empty equation nor for exmex's own messages).
        offset: Option<usize>,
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
        /// The byte offset of `symbol` in `equation`.
        offset: usize,
    },
    /// An equation over one of the size limits (length, nesting).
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

/// What an [`EquationError`] is about, by the names the system was built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location<'a> {
    /// The system as a whole: it has no states, or the construction failed inside.
    System,
    /// The frequency rule (a missing rule, or a forcing-frequency parameter that is not one).
    Frequency,
    /// The state of this name in the state list (its first entry if listed twice).
    State(&'a str),
    /// The parameter of this name in the parameter list (its first entry if listed twice).
    Parameter(&'a str),
    /// Two declarations of this name clash: a state and a parameter, or either and the time
    /// `t`.
    Name(&'a str),
    /// The equation given for this name (a state, or a name that is not one), and the byte
    /// offset in its text of the fault when one place is at fault.
    Equation {
        /// The name the equation is given for.
        state: &'a str,
        /// A byte offset into the equation text.
        offset: Option<usize>,
    },
}

impl EquationError {
    /// What the error is about: the equation, state or parameter it names, or the system.
    pub fn location(&self) -> Location<'_> {
        match self {
            Self::Parse { state, offset, .. } => Location::Equation {
                state,
                offset: *offset,
            },
            Self::UnknownSymbol { state, offset, .. } => Location::Equation {
                state,
                offset: Some(*offset),
            },
            Self::TooComplex { state, .. }
            | Self::Derivative { state, .. }
            | Self::DuplicateEquation { state }
            | Self::MissingEquation { state } => Location::Equation {
                state,
                offset: None,
            },
            Self::UnknownEquation { name, .. } => Location::Equation {
                state: name,
                offset: None,
            },
            Self::DuplicateState { name } => Location::State(name),
            Self::DuplicateParameter { name } | Self::NonFiniteDefault { name, .. } => {
                Location::Parameter(name)
            }
            Self::InvalidName { kind, name, .. } | Self::ReservedName { kind, name, .. } => {
                if *kind == "state" {
                    Location::State(name)
                } else {
                    Location::Parameter(name)
                }
            }
            Self::NameClash { name, .. } => Location::Name(name),
            Self::NoFrequency { .. }
            | Self::UnknownFrequency { .. }
            | Self::FrequencyOutOfRange { .. } => Location::Frequency,
            Self::NoStates { .. } | Self::Internal { .. } => Location::System,
        }
    }
}
