//! Layer 4, the harmonic-balance problem and its Newton systems.
//!
//! [`HbProblem`] holds a system, its parameter values, the spectral basis and the solver
//! options; nothing in this file runs an iteration. The Newton systems built from it are the
//! forced equations ([`forced`]), the autonomous ones with `omega` unknown ([`autonomous`]),
//! and the bordered ([`bordered`]) and extended ([`extended`]) systems of inverse problems and
//! continuation, whose unknowns are packed as [`packed`] lays out. [`solve`] runs Newton and packs an [`HbSolution`](solution::HbSolution).

pub mod autonomous;
pub mod bordered;
pub mod extended;
pub mod forced;
pub mod packed;
pub mod resolve;
pub mod solution;
pub mod solve;

use std::sync::Arc;

use crate::balance::form::FormBalance;
use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::model::info::{FrequencyKind, SystemInfo};
use crate::solver::newton::NewtonOptions;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::selection::HarmonicSelection;

/// A harmonic-balance problem: what to solve, not how far a solver has got.
///
/// ```
/// use hb_core::test_models::LinearOscillator;
/// use hb_core::HbProblem;
///
/// let problem = HbProblem::new(&LinearOscillator, 4)?.with_parameter("Omega", 1.2)?;
/// assert_eq!(problem.basis().harmonics(), 4);
/// assert_eq!(problem.forcing_frequency()?, 1.2);
/// # Ok::<(), hb_core::HbError>(())
/// ```
#[derive(Clone)]
pub struct HbProblem<'a> {
    system: &'a dyn Dynamics,
    /// Whether the system is balanced in second-order form (it views a structure).
    second_order: bool,
    parameters: Vec<f64>,
    names: Vec<String>,
    selections: Vec<HarmonicSelection>,
    harmonics: usize,
    samples: Option<usize>,
    basis: Arc<SpectralBasis>,
    frequency_guess: Option<f64>,
    /// Whether a forced solve that fails from its start falls back to a time integration.
    fallback: bool,
    /// The base frequency of a forced system is the forcing's divided by this (1: the
    /// forcing's own period; 2: orbits of twice the period, after a period doubling).
    subharmonic: usize,
    /// Options of Newton's method.
    pub newton: NewtonOptions,
}

impl<'a> HbProblem<'a> {
    /// A problem for `system` with `harmonics` harmonics, the system's default parameters and
    /// harmonic selections, and the default (alias-free) sample count.
    ///
    /// When `system` is the first-order view of a structure ([`Dynamics::mechanical`], e.g.
    /// [`FirstOrder`](crate::model::first_order::FirstOrder)), the problem balances the
    /// second-order form: its unknowns and orbits carry the dofs `q` only (selections, state
    /// names and indices are the structure's), while time-domain tools and Hill's method use
    /// the view. [`HbProblem::with_first_order_form`] balances the view instead.
    pub fn new(system: &'a dyn Dynamics, harmonics: usize) -> Result<Self, HbError> {
        let info = balanced_info(system, true);
        let selections = info.hints().selections(info.dim());
        Self::discretised(system, harmonics, selections, None)
    }

    /// The same problem balanced in first-order form `x = (q, q')` (every state of the
    /// system); selections of the velocities repeat those of their dofs. A problem that is
    /// already first order is returned unchanged.
    pub fn with_first_order_form(mut self) -> Result<Self, HbError> {
        if !self.second_order {
            return Ok(self);
        }
        let mut selections = self.selections.clone();
        selections.extend(self.selections.iter().cloned());
        if selections.len() != self.system.info().dim() {
            selections = self
                .system
                .info()
                .hints()
                .selections(self.system.info().dim());
        }
        self.selections = selections;
        self.second_order = false;
        self.rebuild()
    }

    /// Whether the unknowns are the harmonics of a structure's dofs (second-order form).
    pub fn is_second_order(&self) -> bool {
        self.second_order
    }

    /// The description of what is balanced: the structure's (dofs as states) in second-order
    /// form, the system's otherwise.
    pub fn balanced_info(&self) -> &'a SystemInfo {
        balanced_info(self.system, self.second_order)
    }

    /// The residual evaluator of this problem in its form.
    pub fn balance(&self) -> Result<FormBalance<'a>, HbError> {
        FormBalance::new(self.system, self.basis().clone(), self.second_order)
    }

    /// A problem for `system` with the system's default parameters and the whole
    /// discretisation given at once: `harmonics` harmonics, one selection per state, and a
    /// sample count (`None`: the alias-free default). The basis is built once, where
    /// [`HbProblem::new`] followed by [`HbProblem::with_samples`] and
    /// [`HbProblem::with_selection`] builds it at every step.
    pub fn discretised(
        system: &'a dyn Dynamics,
        harmonics: usize,
        selections: Vec<HarmonicSelection>,
        samples: Option<usize>,
    ) -> Result<Self, HbError> {
        let parameters = system.info().parameters();
        let second_order = system.mechanical().is_some();
        let basis = Arc::new(SpectralBasis::new(
            harmonics,
            &selections,
            system.info().hints().polynomial_degree,
            samples,
        )?);
        Ok(Self {
            system,
            second_order,
            names: parameters.iter().map(|p| p.name.clone()).collect(),
            parameters: parameters.iter().map(|p| p.default).collect(),
            selections,
            harmonics,
            samples,
            basis,
            frequency_guess: None,
            fallback: true,
            subharmonic: 1,
            newton: NewtonOptions::default(),
        })
    }

    fn rebuild(mut self) -> Result<Self, HbError> {
        self.basis = Arc::new(SpectralBasis::new(
            self.harmonics,
            &self.selections,
            self.system.info().hints().polynomial_degree,
            self.samples,
        )?);
        Ok(self)
    }

    /// Sets parameter `name` to `value`.
    pub fn with_parameter(mut self, name: &str, value: f64) -> Result<Self, HbError> {
        let i = self.parameter_index(name)?;
        if !value.is_finite() {
            return Err(HbError::InvalidInput(format!(
                "parameter `{name}` must be finite, got {}",
                crate::error::number(value)
            )));
        }
        self.parameters[i] = value;
        Ok(self)
    }

    /// Sets the parameter with index `index` (in the system's order) to `value`.
    pub fn with_parameter_index(self, index: usize, value: f64) -> Result<Self, HbError> {
        let name = self.parameter_name(index)?.to_string();
        self.with_parameter(&name, value)
    }

    /// Sets the number of time samples per period (at least `2H + 1`).
    pub fn with_samples(mut self, samples: usize) -> Result<Self, HbError> {
        self.samples = Some(samples);
        self.rebuild()
    }

    /// Changes the harmonic count `H`, keeping the selections (and a set sample count).
    pub fn with_harmonics(mut self, harmonics: usize) -> Result<Self, HbError> {
        self.harmonics = harmonics;
        self.rebuild()
    }

    /// Sets which harmonics state `state` carries.
    pub fn with_selection(
        mut self,
        state: &str,
        selection: HarmonicSelection,
    ) -> Result<Self, HbError> {
        let i = self.state_index(state)?;
        self.selections[i] = selection;
        self.rebuild()
    }

    /// Sets the first guess of the base angular frequency of an autonomous system.
    pub fn with_frequency_guess(mut self, omega: f64) -> Result<Self, HbError> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(HbError::InvalidInput(format!(
                "the frequency guess must be positive and finite, got {}",
                crate::error::number(omega)
            )));
        }
        self.frequency_guess = Some(omega);
        Ok(self)
    }

    /// Whether [`HbProblem::solve`] of a forced system falls back to a start from a time
    /// integration to steady state when Newton stalls from the start it was given (its line
    /// search fails, its Jacobian is singular, or a numerical error stops it; an iteration
    /// cap reached does not fall back) (default
    /// `true`; the solution's [`fallback`](crate::HbSolution::fallback) then says so). A
    /// sweep's neighbour-seeded attempts turn it off: a failure there is retried anyway.
    pub fn with_fallback(mut self, fallback: bool) -> Self {
        self.fallback = fallback;
        self
    }

    /// Whether a failed forced solve falls back to a time integration
    /// ([`HbProblem::with_fallback`]; never for a subharmonic problem, whose period is not
    /// the forcing's).
    pub fn falls_back(&self) -> bool {
        self.fallback && self.subharmonic == 1
    }

    /// Makes the base frequency of a forced system the forcing frequency divided by `order`
    /// (`order >= 1`): orbits of `order` forcing periods, e.g. `2` for the branch born at a
    /// period doubling. Harmonic `k` of such an orbit oscillates at `k Omega / order`. An
    /// autonomous system is refused (its frequency is an unknown already).
    pub fn with_subharmonic(mut self, order: usize) -> Result<Self, HbError> {
        if order == 0 || self.is_autonomous() {
            return Err(HbError::InvalidInput(format!(
                "a subharmonic order must be at least 1 and the system forced (got {order} for `{}`)",
                self.system.info().name()
            )));
        }
        self.subharmonic = order;
        Ok(self)
    }

    /// The subharmonic order: the base frequency is the forcing's divided by it (1 unless
    /// [`HbProblem::with_subharmonic`] set it).
    pub fn subharmonic(&self) -> usize {
        self.subharmonic
    }

    /// The first guess of the base angular frequency of an autonomous system, if set.
    pub fn frequency_guess(&self) -> Option<f64> {
        self.frequency_guess
    }

    /// Whether the base frequency is an unknown (a self-excited system).
    pub fn is_autonomous(&self) -> bool {
        matches!(self.system.info().frequency(), FrequencyKind::Autonomous)
    }

    /// Replaces Newton's options.
    pub fn with_newton(mut self, options: NewtonOptions) -> Self {
        self.newton = options;
        self
    }

    /// The system.
    pub fn system(&self) -> &'a dyn Dynamics {
        self.system
    }

    /// The spectral basis.
    pub fn basis(&self) -> &SpectralBasis {
        &self.basis
    }

    /// The spectral basis as shared: the orbits of this problem's solutions hold this one.
    pub fn shared_basis(&self) -> &Arc<SpectralBasis> {
        &self.basis
    }

    /// The parameter values, in the system's order.
    pub fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    /// The parameter names, in the system's order.
    pub fn parameter_names(&self) -> &[String] {
        &self.names
    }

    /// The value of parameter `name`.
    pub fn parameter(&self, name: &str) -> Result<f64, HbError> {
        Ok(self.parameters[self.parameter_index(name)?])
    }

    /// The name of the parameter with index `index`.
    pub fn parameter_name(&self, index: usize) -> Result<&str, HbError> {
        self.names.get(index).map(String::as_str).ok_or_else(|| {
            HbError::InvalidInput(format!(
                "system `{}` has no parameter with index {index} (it has {})",
                self.system.info().name(),
                self.names.len()
            ))
        })
    }

    /// The index of parameter `name`: where parameter names become the typed indices that
    /// continuation ([`crate::ContinuationOptions::parameter`]), inverse problems
    /// ([`HbProblem::solve_target`]) and sweep axes ([`crate::branch::sweep::Axis`]) take.
    pub fn parameter_index(&self, name: &str) -> Result<usize, HbError> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            HbError::InvalidInput(format!(
                "system `{}` has no parameter `{name}` (it has: {})",
                self.system.info().name(),
                self.names.join(", ")
            ))
        })
    }

    /// The index of state `name` (a dof in second-order form).
    pub fn state_index(&self, name: &str) -> Result<usize, HbError> {
        let states = self.balanced_info().state_names();
        states.iter().position(|n| n == name).ok_or_else(|| {
            HbError::InvalidInput(format!(
                "system `{}` has no state `{name}` (it has: {})",
                self.system.info().name(),
                states.join(", ")
            ))
        })
    }

    /// The base angular frequency of a forced system: the value of its frequency parameter,
    /// divided by the [subharmonic order](HbProblem::subharmonic).
    pub fn forcing_frequency(&self) -> Result<f64, HbError> {
        match self.system.info().frequency() {
            FrequencyKind::Parameter(i) => {
                let omega = *self.parameters.get(i).ok_or_else(|| {
                    HbError::InvalidInput(format!("frequency parameter index {i} is out of range"))
                })?;
                if omega > 0.0 && omega.is_finite() {
                    Ok(omega / self.subharmonic as f64)
                } else {
                    Err(HbError::InvalidInput(format!(
                        "the base frequency `{}` must be positive and finite, got {}",
                        self.names[i],
                        crate::error::number(omega)
                    )))
                }
            }
            FrequencyKind::Autonomous => Err(HbError::InvalidInput(format!(
                "system `{}` is autonomous: its frequency is an unknown",
                self.system.info().name()
            ))),
        }
    }
}

/// The description of what `system` balances: its structure's in second-order form.
fn balanced_info(system: &dyn Dynamics, second_order: bool) -> &SystemInfo {
    if second_order {
        crate::model::first_order::balanced_info(system)
    } else {
        system.info()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::Ring;

    #[test]
    fn a_problem_discretised_at_once_has_the_basis_of_one_built_step_by_step() {
        let ring = Ring::new(3);
        let stepwise = HbProblem::new(&ring, 4)
            .and_then(|p| p.with_samples(23))
            .and_then(|p| p.with_selection("x1", HarmonicSelection::Odd))
            .unwrap();
        let sels = vec![
            HarmonicSelection::All,
            HarmonicSelection::Odd,
            HarmonicSelection::All,
        ];
        let at_once = HbProblem::discretised(&ring, 4, sels, Some(23)).unwrap();
        assert_eq!(at_once.basis(), stepwise.basis());
        assert_eq!(at_once.basis().samples(), 23);
        assert_eq!(at_once.parameters(), stepwise.parameters());
        // The checks are SpectralBasis::new's: too few samples is refused.
        let few = HbProblem::discretised(&ring, 4, vec![HarmonicSelection::All; 3], Some(5));
        assert!(matches!(few, Err(HbError::InvalidInput(_))));
    }
}
