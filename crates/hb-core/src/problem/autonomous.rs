//! Self-excited (autonomous) systems: the base frequency `omega` is an unknown.
//!
//! The unknowns are `(X, omega)`; the extra equation is the integral phase condition
//! `integral of <x(tau) - x_ref(tau), x_ref'(tau)> dtau = 0`, which in coefficients reads
//! `(D X_ref) . X = 0` (`(D X_ref) . X_ref = 0` because `D` is antisymmetric). It picks, among
//! the one-parameter family of time-shifted orbits, the one closest to the reference `X_ref`
//! (the guess, or the previous point of a branch). It is preferred to fixing one coefficient
//! (e.g. `sin_1 = 0` of one state) because it never degenerates while the reference moves, and
//! it is the condition AUTO and MANLAB use.

use crate::error::HbError;
use crate::problem::bordered::Bordered;
use crate::problem::packed::PackedLayout;
use crate::problem::HbProblem;
use crate::solver::newton::NewtonSystem;
use crate::solver::pattern::SparsityPattern;

/// The HB equations of an autonomous system with the phase condition, as a [`NewtonSystem`]
/// in `(X, omega)`.
pub struct AutonomousBalance<'a> {
    core: Bordered<'a>,
}

impl<'a> AutonomousBalance<'a> {
    /// The system of `problem` with the phase condition relative to the coefficients
    /// `reference`.
    pub fn new(problem: &HbProblem<'a>, reference: &[f64]) -> Result<Self, HbError> {
        let mut core = Bordered::new(problem, &[])?;
        if !core.autonomous() {
            return Err(HbError::InvalidInput(format!(
                "system `{}` is forced: its frequency is a parameter",
                problem.system().info().name()
            )));
        }
        core.set_phase_reference(reference)?;
        Ok(Self { core })
    }

    /// The layout of the unknowns `(X, omega)`.
    pub fn layout(&self) -> PackedLayout {
        self.core.layout()
    }

    /// Moves the phase condition's reference orbit to `reference`.
    pub fn set_reference(&mut self, reference: &[f64]) -> Result<(), HbError> {
        self.core.set_phase_reference(reference)
    }
}

impl NewtonSystem for AutonomousBalance<'_> {
    fn len(&self) -> usize {
        self.core.pattern().dim()
    }

    fn pattern(&self) -> &SparsityPattern {
        self.core.pattern()
    }

    fn eliminable(&self) -> &[usize] {
        self.core.balance().eliminable()
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.core.equations(y, r).map(|_| ())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        self.core.jacobian_block(y, values).map(|_| ())
    }
}
