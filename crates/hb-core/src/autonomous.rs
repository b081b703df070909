//! Self-excited (autonomous) systems: the base frequency `omega` is an unknown.
//!
//! The unknowns are `(X, omega)`; the extra equation is the integral phase condition
//! `integral of <x(tau) - x_ref(tau), x_ref'(tau)> dtau = 0`, which in coefficients reads
//! `(D X_ref) . X = 0` (`(D X_ref) . X_ref = 0` because `D` is antisymmetric). It picks, among
//! the one-parameter family of time-shifted orbits, the one closest to the reference `X_ref`
//! (the guess, or the previous point of a branch). It is preferred to fixing one coefficient
//! (e.g. `sin_1 = 0` of one state) because it never degenerates while the reference moves, and
//! it is the condition AUTO and MANLAB use.

use crate::balance::Balance;
use crate::error::HbError;
use crate::newton::NewtonSystem;
use crate::pattern::SparsityPattern;

/// The HB equations of an autonomous system with the phase condition, as a [`NewtonSystem`]
/// in `(X, omega)`.
pub struct AutonomousBalance<'a> {
    balance: Balance<'a>,
    parameters: Vec<f64>,
    pattern: SparsityPattern,
    inner_slots: Vec<usize>,
    phase: Vec<f64>,
    inner_values: Vec<f64>,
    dx: Vec<f64>,
}

impl<'a> AutonomousBalance<'a> {
    /// The system of `balance` at parameters `p`, with the phase condition relative to the
    /// coefficients `reference`.
    pub fn new(
        balance: Balance<'a>,
        parameters: Vec<f64>,
        reference: &[f64],
    ) -> Result<Self, HbError> {
        let m = balance.len();
        let pattern = balance.pattern().bordered(1);
        let inner_slots = balance
            .pattern()
            .positions()
            .map(|(r, c)| pattern.slot(r, c).unwrap_or(usize::MAX))
            .collect();
        let inner_values = vec![0.0; balance.pattern().nnz()];
        let mut s = Self {
            balance,
            parameters,
            pattern,
            inner_slots,
            phase: vec![0.0; m],
            inner_values,
            dx: vec![0.0; m],
        };
        s.set_reference(reference)?;
        Ok(s)
    }

    /// Moves the phase condition's reference orbit to `reference`.
    pub fn set_reference(&mut self, reference: &[f64]) -> Result<(), HbError> {
        self.balance
            .basis()
            .differentiate(reference, &mut self.phase);
        let norm: f64 = self.phase.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-12 {
            return Err(HbError::InvalidInput(
                "the guess of an autonomous orbit must oscillate (a non-zero harmonic): the phase condition needs it"
                    .to_string(),
            ));
        }
        self.phase.iter_mut().for_each(|v| *v /= norm);
        Ok(())
    }

    /// The AFT evaluator.
    pub fn balance(&mut self) -> &mut Balance<'a> {
        &mut self.balance
    }
}

impl NewtonSystem for AutonomousBalance<'_> {
    fn len(&self) -> usize {
        self.balance.len() + 1
    }

    fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        let m = self.balance.len();
        let omega = y[m];
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(HbError::InvalidInput(format!(
                "the frequency left the positive axis ({omega})"
            )));
        }
        self.balance
            .residual(&y[..m], omega, &self.parameters, &mut r[..m])?;
        r[m] = self.phase.iter().zip(&y[..m]).map(|(a, b)| a * b).sum();
        Ok(())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        let m = self.balance.len();
        self.balance
            .jacobian(&y[..m], y[m], &self.parameters, &mut self.inner_values)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.inner_slots.iter().zip(&self.inner_values) {
            values[s] = v;
        }
        self.balance.basis().differentiate(&y[..m], &mut self.dx);
        for i in 0..m {
            // d R_i / d omega = (D X)_i ; phase row.
            if let Some(s) = self.pattern.slot(i, m) {
                values[s] = self.dx[i];
            }
            if let Some(s) = self.pattern.slot(m, i) {
                values[s] = self.phase[i];
            }
        }
        Ok(())
    }
}
