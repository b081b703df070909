//! [`SystemInfo`]: what a system is called, its states and parameters, how its base frequency
//! is fixed and the discretisation hints it suggests, given once per system.
//!
//! A system builds its [`SystemInfo`] once (a unit-struct builtin keeps it in a `static`
//! [`std::sync::LazyLock`], a system built at run time keeps it as a field) and
//! [`Dynamics::info`](crate::model::dynamics::Dynamics::info) hands it out by reference.

use crate::spectral::basis::Coefficient;
use crate::spectral::selection::HarmonicSelection;

/// A named parameter with its default value.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The name used in specs, `--set NAME=VALUE` and JSON.
    pub name: String,
    /// The value used when the spec does not set one.
    pub default: f64,
    /// A one-line description for `hb systems`.
    pub description: String,
}

impl Parameter {
    /// A parameter with a name, a default and a description.
    pub fn new(name: &str, default: f64, description: &str) -> Self {
        Self {
            name: name.to_string(),
            default,
            description: description.to_string(),
        }
    }
}

/// How the base angular frequency `omega` of the periodic solution is fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrequencyKind {
    /// A forced system: `omega` is the parameter with this index (e.g. the forcing `Omega`).
    Parameter(usize),
    /// A self-excited system: `omega` is an unknown, closed by a phase condition.
    Autonomous,
}

/// Discretisation hints: which harmonics each state carries and the polynomial degree of the
/// equations in the states. They only choose the default spectral basis; a problem can
/// override the selections ([`HbProblem::with_selection`](crate::problem::HbProblem)).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Hints {
    /// The harmonics of every state, in state order; empty means every state carries all
    /// harmonics (the default).
    pub harmonics: Vec<HarmonicSelection>,
    /// The polynomial degree `d` of the equations in the states, used for the alias-free
    /// sample count `N >= (d + 1) H + 1`. `None` (the default) means "not a polynomial"; the
    /// sample-count rule then treats it as cubic.
    pub polynomial_degree: Option<u32>,
}

impl Hints {
    /// The harmonics state `state` carries ([`HarmonicSelection::All`] unless set).
    pub fn harmonics(&self, state: usize) -> HarmonicSelection {
        self.harmonics.get(state).cloned().unwrap_or_default()
    }

    /// The selections of the first `dim` states, one per state.
    pub fn selections(&self, dim: usize) -> Vec<HarmonicSelection> {
        (0..dim).map(|i| self.harmonics(i)).collect()
    }
}

/// The description of a system, given once: name, states, parameters, frequency rule and
/// discretisation hints.
///
/// ```
/// use hb_core::{FrequencyKind, HarmonicSelection, Parameter, SystemInfo};
///
/// let info = SystemInfo::new(
///     "pendulum",
///     ["theta", "omega_p"],
///     vec![Parameter::new("g", 9.81, "gravity"), Parameter::new("Omega", 1.0, "forcing")],
///     FrequencyKind::Parameter(1),
/// )
/// .with_harmonics(vec![HarmonicSelection::Odd, HarmonicSelection::Odd]);
/// assert_eq!(info.dim(), 2);
/// assert_eq!(info.parameter_index("Omega"), Some(1));
/// assert_eq!(info.defaults(), vec![9.81, 1.0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SystemInfo {
    name: String,
    states: Vec<String>,
    parameters: Vec<Parameter>,
    frequency: FrequencyKind,
    hints: Hints,
    coefficient_names: Vec<(usize, Coefficient, String)>,
}

impl SystemInfo {
    /// A system `name` with states `states` (in the order of `x`), parameters `parameters`
    /// (in the order of `p`) and frequency rule `frequency`, with default hints (all
    /// harmonics, no polynomial degree).
    pub fn new<S: Into<String>>(
        name: impl Into<String>,
        states: impl IntoIterator<Item = S>,
        parameters: Vec<Parameter>,
        frequency: FrequencyKind,
    ) -> Self {
        Self {
            name: name.into(),
            states: states.into_iter().map(Into::into).collect(),
            parameters,
            frequency,
            hints: Hints::default(),
            coefficient_names: Vec::new(),
        }
    }

    /// Names some coefficients in the system's own notation, as `(state, coefficient, name)`
    /// (the sleigh: the paper's `u_c`, `A_u = sin_u2`, `B_u = cos_u2`, ...). Readable output
    /// shows a name beside its value; coefficients without a name are shown as usual.
    ///
    /// ```
    /// use hb_core::{Coefficient, FrequencyKind, SystemInfo};
    ///
    /// let info = SystemInfo::new("osc", ["x"], vec![], FrequencyKind::Autonomous)
    ///     .with_coefficient_names(vec![(0, Coefficient::Cos(1), "a".into())]);
    /// assert_eq!(info.coefficient_name(0, Coefficient::Cos(1)), Some("a"));
    /// assert_eq!(info.coefficient_name(0, Coefficient::Sin(1)), None);
    /// ```
    pub fn with_coefficient_names(mut self, names: Vec<(usize, Coefficient, String)>) -> Self {
        self.coefficient_names = names;
        self
    }

    /// The name of `coefficient` of state `state` in the system's own notation, if it has one
    /// (see [`SystemInfo::with_coefficient_names`]).
    pub fn coefficient_name(&self, state: usize, coefficient: Coefficient) -> Option<&str> {
        self.coefficient_names
            .iter()
            .find(|(s, c, _)| *s == state && *c == coefficient)
            .map(|(_, _, n)| n.as_str())
    }

    /// Sets the harmonics of every state, in state order (see [`Hints::harmonics`]).
    pub fn with_harmonics(mut self, harmonics: Vec<HarmonicSelection>) -> Self {
        self.hints.harmonics = harmonics;
        self
    }

    /// Sets the polynomial degree of the equations (see [`Hints::polynomial_degree`]).
    pub fn with_polynomial_degree(mut self, degree: Option<u32>) -> Self {
        self.hints.polynomial_degree = degree;
        self
    }

    /// A short identifier such as `"sleigh"`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The state names, in the order of `x`.
    pub fn state_names(&self) -> &[String] {
        &self.states
    }

    /// The number of states.
    pub fn dim(&self) -> usize {
        self.states.len()
    }

    /// The parameters with their defaults, in the order of `p`.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The default parameter vector.
    pub fn defaults(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.default).collect()
    }

    /// The index of parameter `name`, if there is one.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// The index of state `name`, if there is one.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s == name)
    }

    /// How the base frequency is fixed.
    pub fn frequency(&self) -> FrequencyKind {
        self.frequency
    }

    /// The discretisation hints.
    pub fn hints(&self) -> &Hints {
        &self.hints
    }
}
