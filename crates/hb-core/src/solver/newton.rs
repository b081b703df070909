//! Damped Newton's method on any square system with a fixed Jacobian sparsity pattern.
//!
//! Knows nothing of harmonics: a [`NewtonSystem`] supplies the residual, the Jacobian values
//! in its pattern's order, and the pattern. Each iteration factors the Jacobian (dense or
//! sparse LU, see [`crate::solver::linear`]), takes the Newton step and backtracks by halving until the
//! residual norm decreases sufficiently (Armijo: `|R(x + l dx)| <= (1 - 1e-4 l) |R(x)|`).
//! At the smallest damping factor any decrease is accepted; no decrease at all stops the
//! iteration with [`StopReason::LineSearchFailed`].

use crate::error::HbError;
use crate::solver::linear::{LinearSolver, LinearSolverKind};
use crate::solver::pattern::SparsityPattern;

/// A square nonlinear system `R(x) = 0` for Newton's method.
pub trait NewtonSystem {
    /// The number of unknowns (and equations).
    fn len(&self) -> usize;

    /// Whether there are no unknowns.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The sparsity pattern of `dR/dx`.
    fn pattern(&self) -> &SparsityPattern;

    /// Writes `R(x)` into `r`.
    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError>;

    /// Writes the values of `dR/dx` at `x`, in pattern order, into `values`.
    fn jacobian(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), HbError>;
}

/// Options of Newton's method. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Converged when the residual 2-norm is at most this. Default `1e-10`.
    pub tolerance: f64,
    /// Converged when a full step has 2-norm at most `step_tolerance (1 + |x|)`. Default `1e-13`.
    pub step_tolerance: f64,
    /// The iteration cap. Default 50.
    pub max_iterations: usize,
    /// The smallest damping factor tried by the line search. Default `2^-12`.
    pub min_damping: f64,
    /// The linear solver. Default [`LinearSolverKind::Auto`].
    pub linear_solver: LinearSolverKind,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            step_tolerance: 1e-13,
            max_iterations: 50,
            min_damping: 1.0 / 4096.0,
            linear_solver: LinearSolverKind::Auto,
        }
    }
}

/// Why Newton's method stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The residual norm fell below the tolerance.
    ResidualTolerance,
    /// A full step fell below the step tolerance.
    StepTolerance,
    /// The iteration cap was reached.
    MaxIterations,
    /// No damping factor decreased the residual (a stall).
    LineSearchFailed,
    /// The Jacobian was singular or nearly so.
    SingularJacobian,
}

impl StopReason {
    /// Whether this reason means convergence.
    pub fn converged(self) -> bool {
        matches!(
            self,
            StopReason::ResidualTolerance | StopReason::StepTolerance
        )
    }

    /// A short lowercase description.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::ResidualTolerance => "residual below tolerance",
            StopReason::StepTolerance => "step below tolerance",
            StopReason::MaxIterations => "iteration cap reached",
            StopReason::LineSearchFailed => "line search could not decrease the residual",
            StopReason::SingularJacobian => "singular Jacobian",
        }
    }
}

/// What Newton's method did.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonReport {
    /// Whether it converged.
    pub converged: bool,
    /// Newton iterations taken (Jacobian factorisations).
    pub iterations: usize,
    /// The residual 2-norm at the returned iterate.
    pub residual_norm: f64,
    /// The 2-norm of the last step taken.
    pub step_norm: f64,
    /// Why it stopped.
    pub reason: StopReason,
    /// The linear solver used.
    pub linear_solver: LinearSolverKind,
}

/// Newton's method with its buffers and linear solver, reusable across solves with the same
/// pattern (continuation, sweeps).
pub struct Newton {
    solver: LinearSolver,
    options: NewtonOptions,
    r: Vec<f64>,
    dx: Vec<f64>,
    trial: Vec<f64>,
    r_trial: Vec<f64>,
    values: Vec<f64>,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl Newton {
    /// Sets up for systems with `pattern`.
    ///
    /// The options must bound the iteration: `min_damping` in `(0, 1]` (the line search
    /// halves at most `log2(1 / min_damping)` times), a positive `tolerance` and a
    /// non-negative `step_tolerance`; anything else is [`HbError::InvalidInput`].
    pub fn new(pattern: &SparsityPattern, options: NewtonOptions) -> Result<Self, HbError> {
        if !(options.min_damping > 0.0 && options.min_damping <= 1.0) {
            return Err(HbError::InvalidInput(format!(
                "Newton's smallest damping factor must lie in (0, 1], got {}",
                options.min_damping
            )));
        }
        if !(options.tolerance > 0.0 && options.step_tolerance >= 0.0) {
            return Err(HbError::InvalidInput(format!(
                "Newton's tolerances must be positive (residual) and non-negative (step), got \
                 {} and {}",
                options.tolerance, options.step_tolerance
            )));
        }
        let solver = LinearSolver::new(pattern, options.linear_solver)
            .map_err(|e| HbError::InvalidInput(e.to_string()))?;
        let n = pattern.dim();
        Ok(Self {
            solver,
            options,
            r: vec![0.0; n],
            dx: vec![0.0; n],
            trial: vec![0.0; n],
            r_trial: vec![0.0; n],
            values: vec![0.0; pattern.nnz()],
        })
    }

    /// The options in use.
    pub fn options(&self) -> &NewtonOptions {
        &self.options
    }

    /// Factors the matrix with `values` (in the pattern's order) and solves `A z = rhs` in
    /// place, with the solver and buffers of this Newton instance (e.g. for tangents).
    pub fn solve_linear(&mut self, values: &[f64], rhs: &mut [f64]) -> Result<(), HbError> {
        self.solver
            .factor(values)
            .and_then(|_| self.solver.solve_in_place(rhs))
            .map_err(|_| HbError::SingularJacobian { iteration: 0 })
    }

    /// Solves `R(x) = 0` from the guess in `x`, leaving the last iterate in `x`.
    ///
    /// A non-finite residual at the starting point is an error; elsewhere it makes the line
    /// search shorten the step. Not converging is not an error: see the report.
    pub fn solve(
        &mut self,
        system: &mut dyn NewtonSystem,
        x: &mut [f64],
    ) -> Result<NewtonReport, HbError> {
        let n = system.len();
        if x.len() != n || self.r.len() != n {
            return Err(HbError::InvalidInput(format!(
                "the guess has {} entries, the system {n}",
                x.len()
            )));
        }
        let opts = self.options.clone();
        system.residual(x, &mut self.r)?;
        let mut rnorm = norm(&self.r);
        let mut report = NewtonReport {
            converged: false,
            iterations: 0,
            residual_norm: rnorm,
            step_norm: 0.0,
            reason: StopReason::MaxIterations,
            linear_solver: self.solver.kind(),
        };
        if rnorm <= opts.tolerance {
            report.converged = true;
            report.reason = StopReason::ResidualTolerance;
            return Ok(report);
        }
        while report.iterations < opts.max_iterations {
            report.iterations += 1;
            system.jacobian(x, &mut self.values)?;
            self.dx.copy_from_slice(&self.r);
            let solved = self
                .solver
                .factor(&self.values)
                .and_then(|_| self.solver.solve_in_place(&mut self.dx));
            if solved.is_err() {
                report.reason = StopReason::SingularJacobian;
                return Ok(report);
            }
            // dx = -J^-1 R
            self.dx.iter_mut().for_each(|d| *d = -*d);
            let dnorm = norm(&self.dx);
            let xnorm = norm(x);
            let mut lambda = 1.0;
            let accepted = loop {
                for ((t, xi), d) in self.trial.iter_mut().zip(x.iter()).zip(&self.dx) {
                    *t = xi + lambda * d;
                }
                let ok = system.residual(&self.trial, &mut self.r_trial).is_ok();
                let tnorm = if ok {
                    norm(&self.r_trial)
                } else {
                    f64::INFINITY
                };
                if tnorm.is_finite() && tnorm <= (1.0 - 1e-4 * lambda) * rnorm {
                    break Some(tnorm);
                }
                if lambda * 0.5 < opts.min_damping {
                    break if tnorm < rnorm { Some(tnorm) } else { None };
                }
                lambda *= 0.5;
            };
            let Some(tnorm) = accepted else {
                report.reason = StopReason::LineSearchFailed;
                return Ok(report);
            };
            x.copy_from_slice(&self.trial);
            std::mem::swap(&mut self.r, &mut self.r_trial);
            rnorm = tnorm;
            report.residual_norm = rnorm;
            report.step_norm = lambda * dnorm;
            if rnorm <= opts.tolerance {
                report.converged = true;
                report.reason = StopReason::ResidualTolerance;
                return Ok(report);
            }
            if lambda == 1.0 && dnorm <= opts.step_tolerance * (1.0 + xnorm) {
                report.converged = true;
                report.reason = StopReason::StepTolerance;
                return Ok(report);
            }
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// x^2 - 2 = 0, y - x = 0.
    struct Sqrt2 {
        pattern: SparsityPattern,
    }

    impl NewtonSystem for Sqrt2 {
        fn len(&self) -> usize {
            2
        }
        fn pattern(&self) -> &SparsityPattern {
            &self.pattern
        }
        fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError> {
            r[0] = x[0] * x[0] - 2.0;
            r[1] = x[1] - x[0];
            Ok(())
        }
        fn jacobian(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), HbError> {
            // column-major pattern: (0,0) (1,0) (1,1)
            v[0] = 2.0 * x[0];
            v[1] = -1.0;
            v[2] = 1.0;
            Ok(())
        }
    }

    #[test]
    fn converges_quadratically() {
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        let mut sys = Sqrt2 { pattern };
        let opts = NewtonOptions {
            tolerance: 1e-14,
            ..NewtonOptions::default()
        };
        let mut newton = Newton::new(sys.pattern(), opts).unwrap();
        let mut x = [1.0, 0.0];
        let rep = newton.solve(&mut sys, &mut x).unwrap();
        assert!(rep.converged);
        assert!(rep.iterations <= 6);
        assert_relative_eq!(x[0], 2f64.sqrt(), epsilon = 1e-12);
    }

    #[test]
    fn options_that_would_not_bound_the_line_search_are_refused() {
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        for min_damping in [0.0, -1.0, f64::NAN, 2.0] {
            let opts = NewtonOptions {
                min_damping,
                ..NewtonOptions::default()
            };
            assert!(matches!(
                Newton::new(&pattern, opts),
                Err(HbError::InvalidInput(_))
            ));
        }
        let opts = NewtonOptions {
            tolerance: f64::NAN,
            ..NewtonOptions::default()
        };
        assert!(Newton::new(&pattern, opts).is_err());
    }

    #[test]
    fn singular_start_is_reported() {
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        let mut sys = Sqrt2 { pattern };
        let mut newton = Newton::new(sys.pattern(), NewtonOptions::default()).unwrap();
        let mut x = [0.0, 0.0];
        let rep = newton.solve(&mut sys, &mut x).unwrap();
        assert!(!rep.converged);
        assert_eq!(rep.reason, StopReason::SingularJacobian);
    }
}
