//! Damped Newton's method on any square system with a fixed Jacobian sparsity pattern.
//!
//! Knows nothing of harmonics: a [`NewtonSystem`] supplies the residual, the Jacobian values
//! in its pattern's order, and the pattern. Each iteration factors the Jacobian (dense or
//! sparse LU, see [`crate::solver::linear`]), takes the Newton step and backtracks by halving until the
//! residual norm decreases sufficiently (Armijo: `|R(x + l dx)| <= (1 - 1e-4 l) |R(x)|`).
//! At the smallest damping factor any decrease is accepted; no decrease at all stops the
//! iteration with [`StopReason::LineSearchFailed`].
//!
//! # Chord steps
//! Near a root a full step contracts the residual by much more than it needs to, and the
//! factorisation it used is still good: after a full step that cut the residual norm by at
//! least [`CHORD_CONTRACTION`], the next iteration first tries the step `-J_old^-1 R(x)` with
//! the factorisation it already has (a chord step: one solve and one residual, no Jacobian,
//! no LU). It is kept when it cuts the residual norm by at least half, and the one after
//! is a chord step again while each cuts it by [`CHORD_CONTRACTION`]; otherwise the iteration
//! factors a fresh Jacobian at the same point. Chord steps count as iterations
//! ([`NewtonReport::iterations`]); [`NewtonReport::factorisations`] counts the Jacobians.
//! The contraction of a chord step is about that of the full step before it (both go as the
//! distance between the points the Jacobian and the residual are taken at), so the rule
//! takes one only where it nearly matches Newton's own rate. [`NewtonOptions::chord`] turns
//! them on: off by default (a solve ends with a full step and its quadratic overshoot), on in
//! a continuation's corrector ([`crate::ContinuationOptions::chord`]).

use crate::error::HbError;
use crate::solver::condensed::Condense;
use crate::solver::linear::{LinearSolver, LinearSolverKind};
use crate::solver::pattern::SparsityPattern;

/// The residual reduction of a full Newton step (or of a chord step) after which the next
/// iteration reuses its factorisation: `|R(x_new)| <= CHORD_CONTRACTION |R(x)|`.
pub const CHORD_CONTRACTION: f64 = 1e-2;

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

    /// The unknowns a Schur complement may eliminate ([`NewtonOptions::condense`]): those whose
    /// rows and columns of `dR/dx` do not change while Newton iterates at fixed frequency and
    /// parameters (the linear dofs of a structure). Sorted. Default: none.
    fn eliminable(&self) -> &[usize] {
        &[]
    }

    /// How many trailing unknowns border the system: their equations are dense rows (an
    /// arclength condition) and their columns dense, around a block that is nonsingular where
    /// the solution is regular (the Jacobian of a forced HB system). faer's sparse LU bounds
    /// its fill by the structure of `A^T A`, which one dense row makes full (22 000 unknowns:
    /// 3.9 GB of factors), so a sparse solve condenses onto the border instead
    /// ([`NewtonOptions::condense`] permitting): sparse LU of the block, the border by a Schur
    /// complement. Default 0.
    fn border(&self) -> usize {
        0
    }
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
    /// Whether to condense the unknowns the system marks eliminable (a Schur complement onto
    /// the others, [`crate::solver::condensed`]), or for a sparse solve all but the system's
    /// border ([`NewtonSystem::border`]); applies only through [`Newton::for_system`].
    /// Default [`Condense::Auto`].
    pub condense: Condense,
    /// Whether an iteration after a strongly contracting one first tries a chord step with
    /// the factorisation it has (see the module docs). Default `false`: a solve then ends
    /// with a full step, whose quadratic convergence leaves the root far below the tolerance
    /// (about `1e-14` where a chord step would stop just below `1e-10`). A continuation's
    /// corrector turns them on ([`crate::ContinuationOptions::chord`]), where the cost per
    /// point matters and the points are defined by the tolerance.
    pub chord: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            step_tolerance: 1e-13,
            max_iterations: 50,
            min_damping: 1.0 / 4096.0,
            linear_solver: LinearSolverKind::Auto,
            condense: Condense::Auto,
            chord: false,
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
    /// Iterations taken: full Newton steps and chord steps (see the module docs).
    pub iterations: usize,
    /// The Jacobians evaluated and factored (the full Newton steps among the iterations).
    pub factorisations: usize,
    /// The residual 2-norm at the returned iterate.
    pub residual_norm: f64,
    /// The 2-norm of the last step taken.
    pub step_norm: f64,
    /// Why it stopped.
    pub reason: StopReason,
    /// The linear solver used.
    pub linear_solver: LinearSolverKind,
    /// Whether its solves condensed ([`NewtonOptions::condense`]).
    pub condensed: bool,
}

/// How one [`Newton::step`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOutcome {
    /// A damped step was accepted: the iterate moved.
    Accepted,
    /// The Jacobian was singular or nearly so: no step.
    SingularJacobian,
    /// No damping factor decreased the residual (a stall): no step.
    LineSearchFailed,
}

/// What one [`Newton::step`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    /// How it ended.
    pub outcome: StepOutcome,
    /// The residual 2-norm at the iterate it started from.
    pub residual_before: f64,
    /// The residual 2-norm at the iterate it left (`residual_before` unless accepted).
    pub residual_after: f64,
    /// The 2-norm of the full Newton step `dx` (0 when the Jacobian was singular).
    pub full_step_norm: f64,
    /// The damping factor `l` of the step taken (0 when none was).
    pub damping: f64,
    /// The 2-norm of the step taken, `l |dx|` (0 when none was).
    pub step_norm: f64,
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
        Self::with_elimination(pattern, options, &[])
    }

    /// Sets up for `system`: as [`Newton::new`] on its pattern, condensing the unknowns it
    /// marks eliminable when [`NewtonOptions::condense`] says so for its sizes, or else, when
    /// the solve is sparse, every unknown but its border ([`NewtonSystem::border`]).
    pub fn for_system(system: &dyn NewtonSystem, options: NewtonOptions) -> Result<Self, HbError> {
        let pattern = system.pattern();
        let n = pattern.dim();
        let eliminable = system.eliminable();
        let border = system.border().min(n);
        let inner: Vec<usize>;
        let eliminate = if options.condense.applies(n, eliminable.len()) {
            eliminable
        } else if border > 0
            && options.linear_solver.resolve(pattern) == LinearSolverKind::Sparse
            && options.condense.applies(n, n - border)
        {
            inner = (0..n - border).collect();
            &inner
        } else {
            &[][..]
        };
        Self::with_elimination(pattern, options, eliminate)
    }

    /// [`Newton::new`] with the unknowns `eliminate` condensed (none: one LU of the whole).
    fn with_elimination(
        pattern: &SparsityPattern,
        options: NewtonOptions,
        eliminate: &[usize],
    ) -> Result<Self, HbError> {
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
        let solver = if eliminate.is_empty() {
            LinearSolver::new(pattern, options.linear_solver)
        } else {
            LinearSolver::condensed(pattern, eliminate)
        }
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

    /// The sign of the determinant of the matrix the linear solver factored last (after
    /// [`Newton::solve_linear`] or a step), when its path reads it
    /// ([`LinearSolver::determinant_sign`]).
    pub fn determinant_sign(&self) -> Option<f64> {
        self.solver.determinant_sign()
    }

    /// Solves `R(x) = 0` from the guess in `x`, leaving the last iterate in `x`.
    ///
    /// A loop over [`Newton::step`] and chord steps (module docs; with
    /// [`NewtonOptions::chord`] off, over [`Newton::step`] alone): the residual at the guess,
    /// then steps until the residual norm is at most `tolerance`, a full step is at most
    /// `step_tolerance (1 + |x|)`, a step fails or `max_iterations` is reached.
    ///
    /// A non-finite residual at the starting point is an error; elsewhere it makes the line
    /// search shorten the step. Not converging is not an error: see the report. A
    /// [`HbError::Numerical`] failure of the system is returned with the Newton iteration it
    /// happened in (see [`HbError::in_newton_iteration`]).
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
        let mut r = std::mem::take(&mut self.r);
        let report = self.iterate(system, x, &mut r);
        self.r = r;
        report
    }

    /// The iteration of [`Newton::solve`], with the residual in `r`.
    fn iterate(
        &mut self,
        system: &mut dyn NewtonSystem,
        x: &mut [f64],
        r: &mut [f64],
    ) -> Result<NewtonReport, HbError> {
        let (tolerance, step_tolerance) = (self.options.tolerance, self.options.step_tolerance);
        system
            .residual(x, r)
            .map_err(|e| e.in_newton_iteration(0))?;
        let mut report = NewtonReport {
            converged: false,
            iterations: 0,
            factorisations: 0,
            residual_norm: norm(r),
            step_norm: 0.0,
            reason: StopReason::MaxIterations,
            linear_solver: self.solver.kind(),
            condensed: self.solver.is_condensed(),
        };
        if report.residual_norm <= tolerance {
            report.converged = true;
            report.reason = StopReason::ResidualTolerance;
            return Ok(report);
        }
        // Whether the last factorisation may serve a chord step.
        let mut chord = false;
        while report.iterations < self.options.max_iterations {
            report.iterations += 1;
            let xnorm = norm(x);
            let chord_step = if chord {
                self.chord_step(system, x, r)
            } else {
                None
            };
            let step = match chord_step {
                Some(step) => step,
                None => {
                    report.factorisations += 1;
                    let step = self
                        .step(system, x, r)
                        .map_err(|e| e.in_newton_iteration(report.iterations))?;
                    match step.outcome {
                        StepOutcome::Accepted => {}
                        StepOutcome::SingularJacobian => {
                            report.reason = StopReason::SingularJacobian;
                            return Ok(report);
                        }
                        StepOutcome::LineSearchFailed => {
                            report.reason = StopReason::LineSearchFailed;
                            return Ok(report);
                        }
                    }
                    step
                }
            };
            report.residual_norm = step.residual_after;
            report.step_norm = step.step_norm;
            if step.residual_after <= tolerance {
                report.converged = true;
                report.reason = StopReason::ResidualTolerance;
                return Ok(report);
            }
            if step.damping == 1.0 && step.full_step_norm <= step_tolerance * (1.0 + xnorm) {
                report.converged = true;
                report.reason = StopReason::StepTolerance;
                return Ok(report);
            }
            chord = self.options.chord
                && step.damping == 1.0
                && step.residual_after <= CHORD_CONTRACTION * step.residual_before;
        }
        Ok(report)
    }

    /// A chord step from `x` with the factorisation of the last full step: `dx = -J_old^-1 R`,
    /// kept when `|R(x + dx)| <= |R(x)| / 2`. On `Some`, `x` and `r` hold the new iterate and
    /// its residual; on `None` (not kept, or the solve or the residual failed) both are
    /// unchanged.
    fn chord_step(
        &mut self,
        system: &mut dyn NewtonSystem,
        x: &mut [f64],
        r: &mut [f64],
    ) -> Option<StepReport> {
        self.dx.copy_from_slice(r);
        self.solver.solve_in_place(&mut self.dx).ok()?;
        self.dx.iter_mut().for_each(|d| *d = -*d);
        for ((t, xi), d) in self.trial.iter_mut().zip(x.iter()).zip(&self.dx) {
            *t = xi + d;
        }
        system.residual(&self.trial, &mut self.r_trial).ok()?;
        let (before, after) = (norm(r), norm(&self.r_trial));
        if !(after.is_finite() && after <= 0.5 * before) {
            return None;
        }
        let dnorm = norm(&self.dx);
        x.copy_from_slice(&self.trial);
        r.copy_from_slice(&self.r_trial);
        Some(StepReport {
            outcome: StepOutcome::Accepted,
            residual_before: before,
            residual_after: after,
            full_step_norm: dnorm,
            damping: 1.0,
            step_norm: dnorm,
        })
    }

    /// One damped Newton iteration from `x`, whose residual `R(x)` the caller passes in `r`
    /// (from [`NewtonSystem::residual`], or left there by the previous step): the Jacobian
    /// values at `x`, their factorisation, the solve for the full step `dx = -J^-1 R` and the
    /// line search, which evaluates the residual at `x + l dx` for `l = 1, 1/2, ...` down to
    /// `min_damping` and accepts the first that decreases its norm sufficiently (see the
    /// module docs).
    ///
    /// On [`StepOutcome::Accepted`], `x` holds the new iterate and `r` its residual; on any
    /// other outcome both are unchanged. A singular Jacobian or a failed line search is an
    /// outcome, not an error; an error of the system's Jacobian is returned as it is.
    /// [`Newton::solve`] is a loop over this and chord steps; a caller may drive the iteration itself
    /// (benches time one step; a continuation may look at each iterate).
    ///
    /// ```
    /// use hb_core::solver::newton::{Newton, NewtonOptions, NewtonSystem, StepOutcome};
    /// use hb_core::solver::pattern::SparsityPattern;
    /// use hb_core::HbError;
    ///
    /// /// `x^2 - 2 = 0`.
    /// struct Sqrt2(SparsityPattern);
    /// impl NewtonSystem for Sqrt2 {
    ///     fn len(&self) -> usize { 1 }
    ///     fn pattern(&self) -> &SparsityPattern { &self.0 }
    ///     fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError> {
    ///         r[0] = x[0] * x[0] - 2.0;
    ///         Ok(())
    ///     }
    ///     fn jacobian(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), HbError> {
    ///         v[0] = 2.0 * x[0];
    ///         Ok(())
    ///     }
    /// }
    ///
    /// let mut system = Sqrt2(SparsityPattern::from_positions(1, vec![(0, 0)]));
    /// let mut newton = Newton::new(system.pattern(), NewtonOptions::default())?;
    /// let (mut x, mut r) = ([1.0], [0.0]);
    /// system.residual(&x, &mut r)?;
    /// let step = newton.step(&mut system, &mut x, &mut r)?;
    /// assert_eq!(step.outcome, StepOutcome::Accepted);
    /// assert_eq!((step.residual_before, step.damping), (1.0, 1.0));
    /// assert_eq!(x[0], 1.5); // 1 - (1 - 2) / 2
    /// assert_eq!(step.residual_after, 0.25);
    /// # Ok::<(), HbError>(())
    /// ```
    pub fn step(
        &mut self,
        system: &mut dyn NewtonSystem,
        x: &mut [f64],
        r: &mut [f64],
    ) -> Result<StepReport, HbError> {
        let n = system.len();
        if x.len() != n || r.len() != n || self.dx.len() != n {
            return Err(HbError::InvalidInput(format!(
                "a Newton step of a system of {n} unknowns from {} entries and a residual of {} \
                 (Newton was set up for {})",
                x.len(),
                r.len(),
                self.dx.len()
            )));
        }
        let rnorm = norm(r);
        let mut report = StepReport {
            outcome: StepOutcome::SingularJacobian,
            residual_before: rnorm,
            residual_after: rnorm,
            full_step_norm: 0.0,
            damping: 0.0,
            step_norm: 0.0,
        };
        system.jacobian(x, &mut self.values)?;
        self.dx.copy_from_slice(r);
        let solved = self
            .solver
            .factor(&self.values)
            .and_then(|_| self.solver.solve_in_place(&mut self.dx));
        if solved.is_err() {
            return Ok(report);
        }
        // dx = -J^-1 R
        self.dx.iter_mut().for_each(|d| *d = -*d);
        let dnorm = norm(&self.dx);
        report.full_step_norm = dnorm;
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
            if lambda * 0.5 < self.options.min_damping {
                break if tnorm < rnorm { Some(tnorm) } else { None };
            }
            lambda *= 0.5;
        };
        let Some(tnorm) = accepted else {
            report.outcome = StepOutcome::LineSearchFailed;
            return Ok(report);
        };
        x.copy_from_slice(&self.trial);
        r.copy_from_slice(&self.r_trial);
        report.outcome = StepOutcome::Accepted;
        report.residual_after = tnorm;
        report.damping = lambda;
        report.step_norm = lambda * dnorm;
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
            chord: false,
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
    fn chord_steps_reach_the_same_root_with_fewer_factorisations() {
        // Near the root a full step contracts the residual by far more than 1e-2, so chord
        // steps take over; they must converge to sqrt(2) as tightly, with fewer Jacobians.
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        let mut sys = Sqrt2 { pattern };
        let mut reports = Vec::new();
        for chord in [false, true] {
            let opts = NewtonOptions {
                tolerance: 1e-14,
                chord,
                ..NewtonOptions::default()
            };
            let mut newton = Newton::new(sys.pattern(), opts).unwrap();
            let mut x = [1.0, 0.0];
            let rep = newton.solve(&mut sys, &mut x).unwrap();
            assert!(rep.converged);
            assert_relative_eq!(x[0], 2f64.sqrt(), epsilon = 1e-14);
            assert_relative_eq!(x[1], 2f64.sqrt(), epsilon = 1e-14);
            reports.push(rep);
        }
        let (newton, chord) = (&reports[0], &reports[1]);
        assert_eq!(newton.factorisations, newton.iterations);
        assert!(chord.factorisations < chord.iterations, "{chord:?}");
        assert!(
            chord.factorisations < newton.factorisations,
            "{chord:?} {newton:?}"
        );
    }

    #[test]
    fn steps_driven_by_hand_reach_the_iterates_of_solve_bit_for_bit() {
        // Without chord steps, `solve` is a loop over `step`.
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        let mut sys = Sqrt2 { pattern };
        let opts = NewtonOptions {
            tolerance: 1e-14,
            chord: false,
            ..NewtonOptions::default()
        };
        let mut newton = Newton::new(sys.pattern(), opts.clone()).unwrap();
        let mut solved = [1.0, 0.0];
        let rep = newton.solve(&mut sys, &mut solved).unwrap();
        assert!(rep.converged);

        let mut newton = Newton::new(sys.pattern(), opts).unwrap();
        let (mut x, mut r) = ([1.0, 0.0], [0.0; 2]);
        sys.residual(&x, &mut r).unwrap();
        let mut last = None;
        for _ in 0..rep.iterations {
            let before = norm(&r);
            let step = newton.step(&mut sys, &mut x, &mut r).unwrap();
            assert_eq!(step.outcome, StepOutcome::Accepted);
            assert_eq!(step.residual_before, before);
            assert_eq!(step.residual_after, norm(&r));
            assert_eq!(step.step_norm, step.damping * step.full_step_norm);
            last = Some(step);
        }
        assert_eq!(x.map(f64::to_bits), solved.map(f64::to_bits));
        let last = last.unwrap();
        assert_eq!(last.residual_after, rep.residual_norm);
        assert_eq!(last.step_norm, rep.step_norm);
    }

    #[test]
    fn a_step_at_a_singular_jacobian_leaves_the_iterate() {
        let pattern = SparsityPattern::from_positions(2, vec![(0, 0), (1, 0), (1, 1)]);
        let mut sys = Sqrt2 { pattern };
        let mut newton = Newton::new(sys.pattern(), NewtonOptions::default()).unwrap();
        let (mut x, mut r) = ([0.0, 0.0], [0.0; 2]);
        sys.residual(&x, &mut r).unwrap();
        let step = newton.step(&mut sys, &mut x, &mut r).unwrap();
        assert_eq!(step.outcome, StepOutcome::SingularJacobian);
        assert_eq!((x, r), ([0.0, 0.0], [-2.0, 0.0]));
        assert_eq!(step.residual_after, step.residual_before);
        let mut short = [0.0];
        assert!(matches!(
            newton.step(&mut sys, &mut short, &mut r),
            Err(HbError::InvalidInput(_))
        ));
    }

    /// `x^2 - 2 = 0` whose residual fails as a numerical failure below `x = 1.2`.
    struct Fragile(SparsityPattern);

    impl NewtonSystem for Fragile {
        fn len(&self) -> usize {
            1
        }
        fn pattern(&self) -> &SparsityPattern {
            &self.0
        }
        fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError> {
            r[0] = x[0] * x[0] - 2.0;
            Ok(())
        }
        fn jacobian(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), HbError> {
            if x[0] < 1.45 {
                return Err(HbError::numerical(
                    crate::error::Stage::new("the fragile system"),
                    format!("x = {} is below 1.45", x[0]),
                ));
            }
            v[0] = 2.0 * x[0];
            Ok(())
        }
    }

    #[test]
    fn a_numerical_failure_of_the_system_names_the_newton_iteration() {
        let mut sys = Fragile(SparsityPattern::from_positions(1, vec![(0, 0)]));
        let mut newton = Newton::new(sys.pattern(), NewtonOptions::default()).unwrap();
        // From 2: 1.5, then 1.41666..., where the Jacobian fails (iteration 3).
        let mut x = [2.0];
        let e = newton.solve(&mut sys, &mut x).unwrap_err();
        let HbError::Numerical { stage, .. } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(stage.newton_iteration, Some(3));
        assert!(e
            .to_string()
            .starts_with("Newton on the fragile system, iteration 3: x = 1.41"));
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
