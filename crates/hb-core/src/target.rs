//! Inverse problems: free `k` parameters and demand `k` output values (the paper's
//! feedforward control, section 5.1, in general form).
//!
//! Unknowns `y = (X, [omega], p_free)`; equations `R(X) = 0`, the phase condition for
//! autonomous systems, and `output_j(X, p) - value_j = 0`. Newton runs on the joint system with
//! the bordered Jacobian: the HB block is exact, the output rows use
//! [`crate::output::Output::gradient`] (exact for generic outputs), the parameter columns are
//! central differences of the residual and outputs (exact up to rounding for parameters that
//! enter linearly, like the sleigh's torque `A`).

use crate::balance::Balance;
use crate::dynamics::FrequencyKind;
use crate::error::HbError;
use crate::newton::{Newton, NewtonReport, NewtonSystem};
use crate::orbit::Orbit;
use crate::output::Output;
use crate::pattern::SparsityPattern;
use crate::problem::HbProblem;
use crate::solve::HbSolution;

/// The joint system of an inverse problem.
struct TargetBalance<'a> {
    balance: Balance<'a>,
    parameters: Vec<f64>,
    free: Vec<usize>,
    frequency: Option<usize>,
    outputs: Vec<Output>,
    values: Vec<f64>,
    pattern: SparsityPattern,
    inner_slots: Vec<usize>,
    inner_values: Vec<f64>,
    phase: Vec<f64>,
    grad: Vec<f64>,
    dx: Vec<f64>,
    rp: Vec<f64>,
    rm: Vec<f64>,
}

impl<'a> TargetBalance<'a> {
    fn extra_start(&self) -> usize {
        self.balance.len() + usize::from(self.frequency.is_none())
    }

    fn set(&mut self, y: &[f64]) -> f64 {
        let s = self.extra_start();
        for (j, &k) in self.free.iter().enumerate() {
            self.parameters[k] = y[s + j];
        }
        match self.frequency {
            Some(i) => self.parameters[i],
            None => y[self.balance.len()],
        }
    }

    fn orbit(&self, y: &[f64], omega: f64) -> Orbit {
        let m = self.balance.len();
        Orbit::new(self.balance.basis().clone(), y[..m].to_vec(), omega)
    }

    /// All equations but the goals, into `r`.
    fn balance_equations(&mut self, y: &[f64], r: &mut [f64]) -> Result<f64, HbError> {
        let m = self.balance.len();
        let omega = self.set(y);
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
        Ok(omega)
    }

    fn goals(&self, y: &[f64], omega: f64, r: &mut [f64]) {
        let orbit = self.orbit(y, omega);
        let s = self.extra_start();
        for (j, out) in self.outputs.iter().enumerate() {
            r[s + j] = out.eval(self.balance.system(), &orbit, &self.parameters) - self.values[j];
        }
    }
}

impl NewtonSystem for TargetBalance<'_> {
    fn len(&self) -> usize {
        self.pattern.dim()
    }

    fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    fn residual(&mut self, y: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        let omega = self.balance_equations(y, r)?;
        self.goals(y, omega, r);
        if r.iter().any(|v| !v.is_finite()) {
            return Err(HbError::InvalidInput("an output is not finite".into()));
        }
        Ok(())
    }

    fn jacobian(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        let m = self.balance.len();
        let n = y.len();
        let s = self.extra_start();
        let omega = self.set(y);
        self.balance
            .jacobian(&y[..m], omega, &self.parameters, &mut self.inner_values)?;
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&slot, &v) in self.inner_slots.iter().zip(&self.inner_values) {
            values[slot] = v;
        }
        let put = |values: &mut [f64], r: usize, c: usize, v: f64| {
            if let Some(slot) = self.pattern.slot(r, c) {
                values[slot] = v;
            }
        };
        if self.frequency.is_none() {
            self.balance.basis().differentiate(&y[..m], &mut self.dx);
            for i in 0..m {
                put(values, i, m, self.dx[i]);
                put(values, m, i, self.phase[i]);
            }
        }
        // Goal rows with respect to X.
        let orbit = self.orbit(y, omega);
        for (j, out) in self.outputs.clone().iter().enumerate() {
            out.gradient(
                self.balance.system(),
                &orbit,
                &self.parameters,
                &mut self.grad,
            );
            for i in 0..m {
                put(values, s + j, i, self.grad[i]);
            }
        }
        // Columns of the extra unknowns (omega for autonomous systems, free parameters) by
        // central differences of every equation.
        let mut yy = y.to_vec();
        let mut rp = std::mem::take(&mut self.rp);
        let mut rm = std::mem::take(&mut self.rm);
        let first_extra = if self.frequency.is_none() { m } else { s };
        for c in first_extra..n {
            let h = 1e-7 * (1.0 + y[c].abs());
            yy[c] = y[c] + h;
            let res = self.residual(&yy, &mut rp);
            yy[c] = y[c] - h;
            let res = res.and_then(|_| self.residual(&yy, &mut rm));
            yy[c] = y[c];
            if let Err(e) = res {
                self.rp = rp;
                self.rm = rm;
                self.set(y);
                return Err(e);
            }
            for r in 0..n {
                // The omega column of the balance rows is exact (D X) and already set.
                if c == m && self.frequency.is_none() && r <= m {
                    continue;
                }
                if let Some(slot) = self.pattern.slot(r, c) {
                    values[slot] = (rp[r] - rm[r]) / (2.0 * h);
                }
            }
        }
        self.rp = rp;
        self.rm = rm;
        self.set(y);
        Ok(())
    }
}

/// The solution of an inverse problem.
#[derive(Clone, Debug)]
pub struct TargetSolution {
    /// The periodic solution at the found parameters.
    pub solution: HbSolution,
    /// The free parameters with their found values.
    pub free: Vec<(String, f64)>,
    /// Each goal: the output's name, the wanted value and the value reached.
    pub goals: Vec<(String, f64, f64)>,
}

impl TargetSolution {
    /// Whether Newton converged on the joint system.
    pub fn converged(&self) -> bool {
        self.solution.converged()
    }
}

impl HbProblem<'_> {
    /// Frees the parameters `free` (starting from their current values) and solves for the
    /// periodic solution whose outputs `goals` (name, wanted value) are met. `start` is a guess
    /// of the coefficients at the starting parameters (as for [`HbProblem::solve`]).
    ///
    /// The forward problem is solved first at the starting parameters; then Newton runs on the
    /// joint unknowns. Not converging is not an error: see the solution's report.
    pub fn solve_target(
        &self,
        free: &[&str],
        goals: &[(&str, f64)],
        start: Option<&[f64]>,
    ) -> Result<TargetSolution, HbError> {
        if free.len() != goals.len() || free.is_empty() {
            return Err(HbError::InvalidInput(format!(
                "an inverse problem needs as many free parameters as goals (got {} and {})",
                free.len(),
                goals.len()
            )));
        }
        let free_idx: Vec<usize> = free
            .iter()
            .map(|f| self.parameter_index(f))
            .collect::<Result<_, _>>()?;
        for (a, &i) in free_idx.iter().enumerate() {
            if free_idx[..a].contains(&i) {
                return Err(HbError::InvalidInput(format!(
                    "parameter `{}` is freed twice",
                    free[a]
                )));
            }
        }
        let outputs: Vec<Output> = goals
            .iter()
            .map(|(g, _)| Output::parse(g, self.system()))
            .collect::<Result<_, _>>()?;
        let first = self.solve(start)?;
        if !first.converged() {
            return Err(HbError::NoConvergence(format!(
                "no periodic solution at the starting parameters ({}): give a better guess",
                first.report.reason.describe()
            )));
        }
        let frequency = match self.system().frequency() {
            FrequencyKind::Parameter(i) => Some(i),
            FrequencyKind::Autonomous => None,
        };
        let balance = Balance::new(self.system(), self.basis().clone())?;
        let m = balance.len();
        let extra = free.len() + usize::from(frequency.is_none());
        let pattern = balance.pattern().bordered(extra);
        let inner_slots = balance
            .pattern()
            .positions()
            .map(|(r, c)| pattern.slot(r, c).unwrap_or(usize::MAX))
            .collect();
        let mut phase = vec![0.0; m];
        if frequency.is_none() {
            // The phase condition of crate::autonomous, relative to the starting orbit.
            self.basis()
                .differentiate(first.orbit.coefficients(), &mut phase);
            let norm: f64 = phase.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 0.0 {
                phase.iter_mut().for_each(|v| *v /= norm);
            }
        }
        let n = m + extra;
        let mut sys = TargetBalance {
            inner_values: vec![0.0; balance.pattern().nnz()],
            balance,
            parameters: self.parameters().to_vec(),
            free: free_idx.clone(),
            frequency,
            outputs,
            values: goals.iter().map(|g| g.1).collect(),
            pattern,
            inner_slots,
            phase,
            grad: vec![0.0; m],
            dx: vec![0.0; m],
            rp: vec![0.0; n],
            rm: vec![0.0; n],
        };
        let mut y = first.orbit.coefficients().to_vec();
        if frequency.is_none() {
            y.push(first.orbit.omega());
        }
        y.extend(free_idx.iter().map(|&i| self.parameters()[i]));
        let mut newton = Newton::new(sys.pattern(), self.newton.clone())?;
        let report: NewtonReport = newton.solve(&mut sys, &mut y)?;
        let omega = sys.set(&y);
        let found: Vec<(String, f64)> = free
            .iter()
            .zip(&free_idx)
            .map(|(f, &i)| (f.to_string(), sys.parameters[i]))
            .collect();
        let mut at = self.clone();
        for (name, v) in &found {
            at = at.with_parameter(name, *v)?;
        }
        let solution = at.solution(y[..m].to_vec(), omega, report);
        let reached: Vec<(String, f64, f64)> = goals
            .iter()
            .zip(&sys.outputs)
            .map(|((g, v), out)| {
                (
                    g.to_string(),
                    *v,
                    out.eval(self.system(), &solution.orbit, &solution.parameters),
                )
            })
            .collect();
        Ok(TargetSolution {
            solution,
            free: found,
            goals: reached,
        })
    }
}

/// Where an unreachable goal comes closest.
#[derive(Clone, Debug, PartialEq)]
pub struct Closest {
    /// The free parameter's value there.
    pub parameter: f64,
    /// The output's value there.
    pub value: f64,
    /// The range of the output seen along the branch (min, max).
    pub seen: (f64, f64),
}

impl HbProblem<'_> {
    /// Follows the forward problem in `free` across `range` (by continuation, which passes
    /// folds) and returns where `output` comes closest to `goal`: what to report when
    /// [`HbProblem::solve_target`] cannot reach the goal.
    pub fn closest_reachable(
        &self,
        free: &str,
        output: &str,
        goal: f64,
        range: (f64, f64),
    ) -> Result<Closest, HbError> {
        let out = Output::parse(output, self.system())?;
        let k = self.parameter_index(free)?;
        let mut opts = crate::continuation::ContinuationOptions::new(free, range.0, range.1);
        opts.stability = false;
        let branch = crate::continuation::continuation(self, &opts, None, &mut |_| true)?;
        let mut best: Option<Closest> = None;
        let mut seen = (f64::INFINITY, f64::NEG_INFINITY);
        for pt in &branch.points {
            let orbit = Orbit::new(self.basis().clone(), pt.coefficients.clone(), pt.omega);
            let mut p = self.parameters().to_vec();
            p[k] = pt.parameter;
            let v = out.eval(self.system(), &orbit, &p);
            if !v.is_finite() {
                continue;
            }
            seen = (seen.0.min(v), seen.1.max(v));
            if best
                .as_ref()
                .is_none_or(|b| (v - goal).abs() < (b.value - goal).abs())
            {
                best = Some(Closest {
                    parameter: pt.parameter,
                    value: v,
                    seen,
                });
            }
        }
        best.map(|b| Closest { seen, ..b }).ok_or_else(|| {
            HbError::InvalidInput(format!(
                "no periodic solution along {free} in [{}, {}]",
                range.0, range.1
            ))
        })
    }
}
