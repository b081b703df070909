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
