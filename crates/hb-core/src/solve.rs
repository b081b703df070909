//! Solving a forced harmonic-balance problem: Newton on `R(X) = 0` at fixed frequency.

use crate::autonomous::AutonomousBalance;
use crate::balance::Balance;
use crate::basis::SpectralBasis;
use crate::error::HbError;
use crate::newton::{Newton, NewtonReport, NewtonSystem};
use crate::orbit::Orbit;
use crate::pattern::SparsityPattern;
use crate::problem::HbProblem;

/// The HB equations of a forced system as a [`NewtonSystem`] in the coefficients `X`.
pub struct ForcedBalance<'a> {
    balance: Balance<'a>,
    omega: f64,
    parameters: Vec<f64>,
}

impl<'a> ForcedBalance<'a> {
    /// Sets up the evaluator for `problem` (forced systems only).
    pub fn new(problem: &HbProblem<'a>) -> Result<Self, HbError> {
        let omega = problem.forcing_frequency()?;
        Ok(Self {
            balance: Balance::new(problem.system(), problem.basis().clone())?,
            omega,
            parameters: problem.parameters().to_vec(),
        })
    }

    /// The AFT evaluator.
    pub fn balance(&mut self) -> &mut Balance<'a> {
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

    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        self.balance.residual(x, self.omega, &self.parameters, r)
    }

    fn jacobian(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), HbError> {
        self.balance
            .jacobian(x, self.omega, &self.parameters, values)
    }
}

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

impl HbProblem<'_> {
    /// Solves for the periodic orbit from `guess` (coefficients in the layout of
    /// [`crate::basis`]; `None`: zero).
    ///
    /// Not converging is not an error: the solution carries the last iterate and a report.
    ///
    /// ```
    /// use hb_core::{Dynamics, FrequencyKind, HbProblem, Parameter};
    ///
    /// /// x' = -x + cos(t): the periodic response is (cos t + sin t) / 2.
    /// struct Relax;
    /// impl Dynamics for Relax {
    ///     fn name(&self) -> &str { "relax" }
    ///     fn state_names(&self) -> Vec<String> { vec!["x".into()] }
    ///     fn parameters(&self) -> Vec<Parameter> { vec![Parameter::new("Omega", 1.0, "frequency")] }
    ///     fn frequency(&self) -> FrequencyKind { FrequencyKind::Parameter(0) }
    ///     fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) { out[0] = -x[0] + (p[0] * t).cos(); }
    ///     fn jacobian(&self, _t: f64, _x: &[f64], _p: &[f64], v: &mut [f64]) { v[0] = -1.0; }
    /// }
    ///
    /// let sol = HbProblem::new(&Relax, 3)?.solve(None)?;
    /// let (c, s) = sol.orbit.harmonic(0, 1).unwrap();
    /// assert!((c - 0.5).abs() < 1e-12 && (s - 0.5).abs() < 1e-12);
    /// # Ok::<(), hb_core::HbError>(())
    /// ```
    pub fn solve(&self, guess: Option<&[f64]>) -> Result<HbSolution, HbError> {
        if self.is_autonomous() {
            return self.solve_autonomous(guess);
        }
        let mut sys = ForcedBalance::new(self)?;
        let mut x = match guess {
            Some(g) if g.len() != self.basis().len() => {
                return Err(HbError::InvalidInput(format!(
                    "the guess has {} coefficients, the basis {}",
                    g.len(),
                    self.basis().len()
                )))
            }
            Some(g) => g.to_vec(),
            None => vec![0.0; self.basis().len()],
        };
        let mut newton = Newton::new(sys.pattern(), self.newton.clone())?;
        let report = newton.solve(&mut sys, &mut x)?;
        Ok(self.solution(x, sys.omega, report))
    }

    /// The autonomous solve: unknowns `(X, omega)` with the phase condition of
    /// [`crate::autonomous`]. From `guess` and [`HbProblem::frequency_guess`] when both are
    /// given; otherwise, or when Newton fails from them, from
    /// [`crate::warmstart::guess_from_simulation`].
    fn solve_autonomous(&self, guess: Option<&[f64]>) -> Result<HbSolution, HbError> {
        let m = self.basis().len();
        let attempt = |x0: &[f64], omega0: f64| -> Result<HbSolution, HbError> {
            let mut sys = AutonomousBalance::new(self, x0)?;
            let mut y = x0.to_vec();
            y.push(omega0);
            let mut newton = Newton::new(sys.pattern(), self.newton.clone())?;
            let report = newton.solve(&mut sys, &mut y)?;
            let omega = y[m];
            y.truncate(m);
            Ok(self.solution(y, omega, report))
        };
        if let (Some(g), Some(w)) = (guess, self.frequency_guess()) {
            if g.len() != m {
                return Err(HbError::InvalidInput(format!(
                    "the guess has {} coefficients, the basis {m}",
                    g.len()
                )));
            }
            if let Ok(sol) = attempt(g, w) {
                if sol.converged() {
                    return Ok(sol);
                }
            }
        }
        let x0 = vec![0.1; self.system().dim()];
        let hint = self
            .frequency_guess()
            .map(|w| 2.0 * std::f64::consts::PI / w);
        let (g, w) = crate::warmstart::guess_from_simulation(
            self.system(),
            self.parameters(),
            &x0,
            self.basis(),
            hint,
        )?;
        attempt(&g, w)
    }

    /// Packs coefficients, frequency and a report into an [`HbSolution`], evaluating outputs.
    pub fn solution(&self, x: Vec<f64>, omega: f64, report: NewtonReport) -> HbSolution {
        let orbit = Orbit::new(self.basis().clone(), x, omega);
        let system = self.system();
        let outputs = system
            .output_names()
            .into_iter()
            .enumerate()
            .map(|(k, name)| {
                let v = system.output(k, &orbit, self.parameters());
                (name, v)
            })
            .collect();
        HbSolution {
            orbit,
            parameters: self.parameters().to_vec(),
            parameter_names: self.parameter_names().to_vec(),
            state_names: system.state_names(),
            outputs,
            report,
        }
    }
}

/// A zero coefficient vector for `basis`.
pub fn zero_guess(basis: &SpectralBasis) -> Vec<f64> {
    vec![0.0; basis.len()]
}
