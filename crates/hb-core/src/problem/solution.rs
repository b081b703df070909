//! [`HbSolution`]: a periodic orbit with its parameters, outputs and how Newton found it.

use crate::solver::newton::NewtonReport;
use crate::spectral::orbit::Orbit;

/// A periodic solution with how it was found.
#[derive(Clone, Debug)]
pub struct HbSolution {
    /// The periodic orbit (coefficients, basis, frequency).
    pub orbit: Orbit,
    /// The parameter values, in the system's order.
    pub parameters: Vec<f64>,
    /// The parameter names, in the system's order.
    pub parameter_names: Vec<String>,
    /// The state names.
    pub state_names: Vec<String>,
    /// The system's output functionals on this orbit, by name.
    pub outputs: Vec<(String, f64)>,
    /// What Newton's method did.
    pub report: NewtonReport,
    /// How the start was found when Newton failed from the one given (`None`: it did not).
    pub fallback: Option<Fallback>,
}

/// A start found by a fall-back after Newton failed from the start it was given: what a
/// report and its `warnings` say.
#[derive(Clone, Debug, PartialEq)]
pub struct Fallback {
    /// Why Newton failed from the given start.
    pub failure: String,
    /// What found the start that converged.
    pub method: FallbackMethod,
}

/// The fall-back that found a start.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FallbackMethod {
    /// A forced system integrated from rest until periodic at the forcing period
    /// ([`crate::time::warmstart::guess_from_steady_state`]), over this many periods.
    SteadyState {
        /// The periods integrated.
        periods: usize,
    },
    /// An autonomous system integrated until its period settled
    /// ([`crate::time::warmstart::guess_from_simulation`]), after Newton failed from the
    /// complete guess (`[solve] guess` and `[frequency] guess`).
    Simulation,
}

impl std::fmt::Display for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.method {
            FallbackMethod::SteadyState { periods } => write!(
                f,
                "Newton failed from the given start ({}); the start that converged came from a \
                 time integration from rest over {periods} forcing periods to a steady state",
                self.failure
            ),
            FallbackMethod::Simulation => write!(
                f,
                "Newton failed from the given guess ({}); the start that converged came from a \
                 time integration until the period settled",
                self.failure
            ),
        }
    }
}

impl HbSolution {
    /// Whether Newton converged.
    pub fn converged(&self) -> bool {
        self.report.converged
    }

    /// The value of output `name`, if the system has it.
    pub fn output(&self, name: &str) -> Option<f64> {
        self.outputs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// The index of state `name`.
    pub fn state(&self, name: &str) -> Option<usize> {
        self.state_names.iter().position(|n| n == name)
    }
}
