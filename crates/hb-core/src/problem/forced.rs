//! The forced harmonic-balance equations `R(X) = 0` at the forcing's frequency, as a Newton system.

use crate::balance::form::FormBalance;
use crate::error::HbError;
use crate::problem::HbProblem;
use crate::solver::newton::NewtonSystem;
use crate::solver::pattern::SparsityPattern;

/// The HB equations of a forced system as a [`NewtonSystem`] in the coefficients `X`.
pub struct ForcedBalance<'a> {
    balance: FormBalance<'a>,
    omega: f64,
    parameters: Vec<f64>,
}

impl<'a> ForcedBalance<'a> {
    /// Sets up the evaluator for `problem` (forced systems only).
    pub fn new(problem: &HbProblem<'a>) -> Result<Self, HbError> {
        let omega = problem.forcing_frequency()?;
        Ok(Self {
            balance: problem.balance()?,
            omega,
            parameters: problem.parameters().to_vec(),
        })
    }

    /// The base angular frequency (the forcing's).
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The AFT evaluator.
    pub fn balance(&mut self) -> &mut FormBalance<'a> {
        &mut self.balance
    }
}

impl NewtonSystem for ForcedBalance<'_> {
    fn len(&self) -> usize {
        self.balance.len()
    }

    fn pattern(&self) -> &SparsityPattern {
        self.balance.pattern()
    }

    fn eliminable(&self) -> &[usize] {
        self.balance.eliminable()
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.balance.residual(x, self.omega, &self.parameters, r)
    }

    fn jacobian(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        self.balance
            .jacobian(x, self.omega, &self.parameters, values)
    }
}
