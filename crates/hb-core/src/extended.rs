//! The HB equations extended by a free parameter `lambda` and one scalar closing equation:
//! the corrector system of pseudo-arclength continuation, also used to pin `lambda`.
//!
//! Unknowns `y = (X, [omega], lambda)` (`omega` only for autonomous systems, with the phase
//! condition of [`crate::autonomous`]); the last equation is either the arclength condition
//! `t . (y - y_pred) = 0` or `lambda - value = 0`. The column `dR/dlambda` is a central
//! difference of the residual (`h = 1e-7 (1 + |lambda|)`); when `lambda` is the forcing
//! frequency, `omega` moves with it. Every other entry is exact.

use crate::balance::Balance;
use crate::dynamics::FrequencyKind;
use crate::error::HbError;
use crate::newton::NewtonSystem;
use crate::pattern::SparsityPattern;
use crate::problem::HbProblem;

/// What the last equation says.
#[derive(Clone, Debug, PartialEq)]
pub enum Closure {
    /// `tangent . (y - predicted) = 0`.
    Arclength {
        /// The unit tangent at the previous point.
        tangent: Vec<f64>,
        /// The predicted point.
        predicted: Vec<f64>,
    },
    /// `lambda = value`.
    Fixed(f64),
}

/// The extended HB system in `y = (X, [omega], lambda)`.
pub struct ExtendedBalance<'a> {
    balance: Balance<'a>,
    parameters: Vec<f64>,
    lambda: usize,
    /// `Some(i)`: forced with frequency parameter `i`; `None`: autonomous.
    frequency: Option<usize>,
    pattern: SparsityPattern,
    inner_slots: Vec<usize>,
    omega_col: Vec<usize>,
    phase_row: Vec<usize>,
    lambda_col: Vec<usize>,
    last_row: Vec<usize>,
    phase: Vec<f64>,
    inner_values: Vec<f64>,
    rp: Vec<f64>,
    rm: Vec<f64>,
    dx: Vec<f64>,
    yy: Vec<f64>,
    /// The closing equation.
    pub closure: Closure,
}

impl<'a> ExtendedBalance<'a> {
    /// The extended system of `problem` with parameter `lambda_name` free.
    pub fn new(problem: &HbProblem<'a>, lambda_name: &str) -> Result<Self, HbError> {
        let lambda = problem.parameter_index(lambda_name)?;
        let frequency = match problem.system().frequency() {
            FrequencyKind::Parameter(i) => Some(i),
            FrequencyKind::Autonomous => None,
        };
        let balance = Balance::new(problem.system(), problem.basis().clone())?;
        let m = balance.len();
        let extra = if frequency.is_some() { 1 } else { 2 };
        let pattern = balance.pattern().bordered(extra);
        let slot = |r: usize, c: usize| pattern.slot(r, c).unwrap_or(usize::MAX);
        let inner_slots = balance
            .pattern()
            .positions()
            .map(|(r, c)| slot(r, c))
            .collect();
        let n = m + extra;
        let omega_col = (0..m).map(|i| slot(i, m)).collect();
        let phase_row = (0..m).map(|i| slot(m, i)).collect();
        let lambda_col = (0..n - 1).map(|i| slot(i, n - 1)).collect();
        let last_row = (0..n).map(|i| slot(n - 1, i)).collect();
        Ok(Self {
            inner_values: vec![0.0; balance.pattern().nnz()],
            balance,
            parameters: problem.parameters().to_vec(),
            lambda,
            frequency,
            pattern,
            inner_slots,
            omega_col,
            phase_row,
            lambda_col,
            last_row,
            phase: vec![0.0; m],
            rp: vec![0.0; n],
            rm: vec![0.0; n],
            dx: vec![0.0; m],
            yy: vec![0.0; n],
            closure: Closure::Fixed(problem.parameters()[lambda]),
        })
    }

    /// The number of HB coefficients `M`.
    pub fn coefficients(&self) -> usize {
        self.balance.len()
    }

    /// Whether `omega` is an unknown.
    pub fn autonomous(&self) -> bool {
        self.frequency.is_none()
    }

    /// The parameter vector with `lambda` set from `y`.
    pub fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let mut p = self.parameters.clone();
        p[self.lambda] = y[y.len() - 1];
        p
    }

    /// The base frequency at `y`.
    pub fn omega_at(&self, y: &[f64]) -> f64 {
        let m = self.balance.len();
        match self.frequency {
            None => y[m],
            Some(i) if i == self.lambda => y[y.len() - 1],
            Some(i) => self.parameters[i],
        }
    }

    /// Moves the phase condition's reference to the coefficients `x` (autonomous only).
    pub fn set_phase_reference(&mut self, x: &[f64]) {
        self.balance.basis().differentiate(x, &mut self.phase);
        let norm: f64 = self.phase.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 {
            self.phase.iter_mut().for_each(|v| *v /= norm);
        }
    }

    /// `R` and the phase condition (not the closing equation) at `y`, into `r[..n-1]`.
    fn equations(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        let m = self.balance.len();
        let lam = y[y.len() - 1];
        if !lam.is_finite() {
            return Err(HbError::InvalidInput(
                "the parameter became non-finite".into(),
            ));
        }
        self.parameters[self.lambda] = lam;
        let omega = self.omega_at(y);
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(HbError::InvalidInput(format!(
                "the base frequency left the positive axis ({omega})"
            )));
        }
        self.balance
            .residual(&y[..m], omega, &self.parameters, &mut r[..m])?;
        if self.frequency.is_none() {
            r[m] = self.phase.iter().zip(&y[..m]).map(|(a, b)| a * b).sum();
        }
        Ok(())
    }
}

impl NewtonSystem for ExtendedBalance<'_> {
    fn len(&self) -> usize {
        self.pattern.dim()
    }

    fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.equations(y, r)?;
        let n = y.len();
        r[n - 1] = match &self.closure {
            Closure::Arclength { tangent, predicted } => tangent
                .iter()
                .zip(y.iter().zip(predicted))
                .map(|(t, (a, b))| t * (a - b))
                .sum(),
            Closure::Fixed(v) => y[n - 1] - v,
        };
        Ok(())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        let m = self.balance.len();
        let n = y.len();
        let lam = y[n - 1];
        self.parameters[self.lambda] = lam;
        let omega = self.omega_at(y);
        self.balance
            .jacobian(&y[..m], omega, &self.parameters, &mut self.inner_values)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.inner_slots.iter().zip(&self.inner_values) {
            values[s] = v;
        }
        if self.frequency.is_none() {
            self.balance.basis().differentiate(&y[..m], &mut self.dx);
            for i in 0..m {
                values[self.omega_col[i]] = self.dx[i];
                values[self.phase_row[i]] = self.phase[i];
            }
        }
        // d/dlambda by central differences of the equations.
        let h = 1e-7 * (1.0 + lam.abs());
        let mut yy = std::mem::take(&mut self.yy);
        yy.copy_from_slice(y);
        yy[n - 1] = lam + h;
        let mut rp = std::mem::take(&mut self.rp);
        let mut rm = std::mem::take(&mut self.rm);
        let res = self.equations(&yy, &mut rp).and_then(|_| {
            yy[n - 1] = lam - h;
            self.equations(&yy, &mut rm)
        });
        self.parameters[self.lambda] = lam;
        if let Err(e) = res {
            self.rp = rp;
            self.rm = rm;
            self.yy = yy;
            return Err(e);
        }
        for i in 0..n - 1 {
            values[self.lambda_col[i]] = (rp[i] - rm[i]) / (2.0 * h);
        }
        self.rp = rp;
        self.rm = rm;
        self.yy = yy;
        match &self.closure {
            Closure::Arclength { tangent, .. } => {
                for i in 0..n {
                    values[self.last_row[i]] = tangent[i];
                }
            }
            Closure::Fixed(_) => values[self.last_row[n - 1]] = 1.0,
        }
        Ok(())
    }
}
