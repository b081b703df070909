//! [`EquationSystemBuilder`]: an [`EquationSystem`] piece by piece, without a spec file.

use hb_core::FrequencyKind;

use super::{quoted_list, EquationError, EquationSystem};

/// How the builder was told to fix the base frequency.
#[derive(Clone, Debug, PartialEq)]
enum Frequency {
    /// Not told yet ([`EquationError::NoFrequency`] at [`EquationSystemBuilder::build`]).
    Unset,
    /// Forced at the parameter of this name.
    Named(String),
    /// As given.
    Kind(FrequencyKind),
}

/// Collects the states with their equations, the parameters with their defaults and the
/// frequency rule of an [`EquationSystem`]; [`EquationSystemBuilder::build`] checks and
/// compiles them. Made by [`EquationSystem::builder`]; the module documentation has an
/// example.
///
/// Nothing is checked before `build`: every problem is an [`EquationError`] from it.
#[derive(Clone, Debug, PartialEq)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct EquationSystemBuilder {
    name: String,
    states: Vec<String>,
    equations: Vec<(String, String)>,
    parameters: Vec<(String, f64)>,
    frequency: Frequency,
}

impl EquationSystem {
    /// A builder of the system called `name` (used in messages and as
    /// [`hb_core::SystemInfo::name`]), with no states, no parameters and no frequency rule yet.
    pub fn builder(name: impl Into<String>) -> EquationSystemBuilder {
        EquationSystemBuilder {
            name: name.into(),
            states: Vec::new(),
            equations: Vec::new(),
            parameters: Vec::new(),
            frequency: Frequency::Unset,
        }
    }
}

impl EquationSystemBuilder {
    /// Adds the state `name` with its equation `name' = equation`. States are in the order
    /// of `x` as added.
    pub fn state(mut self, name: impl Into<String>, equation: impl Into<String>) -> Self {
        let name = name.into();
        self.equations.push((name.clone(), equation.into()));
        self.states.push(name);
        self
    }

    /// Adds the parameter `name` with its default value. Parameters are in the order of `p`
    /// as added.
    pub fn parameter(mut self, name: impl Into<String>, default: f64) -> Self {
        self.parameters.push((name.into(), default));
        self
    }

    /// Makes the system forced: its base angular frequency is the parameter `name` (which
    /// must be added with [`EquationSystemBuilder::parameter`], before or after this call).
    pub fn forced_by(mut self, name: impl Into<String>) -> Self {
        self.frequency = Frequency::Named(name.into());
        self
    }

    /// Makes the system autonomous (self-excited): its frequency is an unknown.
    pub fn autonomous(self) -> Self {
        self.frequency(FrequencyKind::Autonomous)
    }

    /// Sets the frequency rule directly; `FrequencyKind::Parameter(k)` indexes the parameters
    /// in the order they are added.
    pub fn frequency(mut self, frequency: FrequencyKind) -> Self {
        self.frequency = Frequency::Kind(frequency);
        self
    }

    /// Checks and compiles the system, as [`EquationSystem::new`] does; also an error when no
    /// frequency rule was given or the forcing-frequency parameter is not a parameter.
    pub fn build(self) -> Result<EquationSystem, EquationError> {
        let frequency = match self.frequency {
            Frequency::Unset => return Err(EquationError::NoFrequency { system: self.name }),
            Frequency::Kind(kind) => kind,
            Frequency::Named(name) => match self.parameters.iter().position(|(n, _)| *n == name) {
                Some(k) => FrequencyKind::Parameter(k),
                None => {
                    let names: Vec<&str> =
                        self.parameters.iter().map(|(n, _)| n.as_str()).collect();
                    return Err(EquationError::UnknownFrequency {
                        name,
                        parameters: quoted_list(&names),
                    });
                }
            },
        };
        EquationSystem::new(
            self.name,
            self.states,
            self.equations,
            self.parameters,
            frequency,
        )
    }
}
