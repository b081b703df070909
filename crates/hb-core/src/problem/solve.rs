//! `HbProblem::solve`: Newton on the forced equations `R(X) = 0`, or on the autonomous ones
//! with `omega` unknown, and the packing of the result into an [`HbSolution`].

use crate::error::{HbError, Stage};
use crate::model::output;
use crate::problem::autonomous::AutonomousBalance;
use crate::problem::forced::ForcedBalance;
use crate::problem::solution::{Fallback, FallbackMethod, HbSolution};
use crate::problem::HbProblem;
use crate::solver::newton::{Newton, NewtonReport, StopReason};
use crate::spectral::basis::SpectralBasis;
use crate::spectral::orbit::Orbit;
use crate::time::warmstart::guess_from_steady_state;

impl HbProblem<'_> {
    /// Solves for the periodic orbit from `guess` (coefficients in the layout of
    /// [`crate::spectral::basis`]; `None`: zero).
    ///
    /// Not converging is not an error: the solution carries the last iterate and a report.
    ///
    /// ```
    /// use std::sync::LazyLock;
    /// use hb_core::{Dynamics, FrequencyKind, HbProblem, Parameter, SystemInfo};
    ///
    /// /// x' = -x + cos(t): the periodic response is (cos t + sin t) / 2.
    /// struct Relax;
    /// static RELAX: LazyLock<SystemInfo> = LazyLock::new(|| {
    ///     let omega = Parameter::new("Omega", 1.0, "frequency");
    ///     SystemInfo::new("relax", ["x"], vec![omega], FrequencyKind::Parameter(0))
    /// });
    /// impl Dynamics for Relax {
    ///     fn info(&self) -> &SystemInfo { &RELAX }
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
        let mut newton = Newton::for_system(&sys, self.newton.clone())?;
        let first = newton
            .solve(&mut sys, &mut x)
            .map(|report| self.solution(x, sys.omega(), report));
        // A stall (the line search, a singular Jacobian) or a numerical error falls back; an
        // iteration cap reached was progress the caller chose to stop.
        let failure = match &first {
            Ok(sol) if sol.converged() || sol.report.reason == StopReason::MaxIterations => {
                return first
            }
            Err(e) if e.is_input() => return first,
            _ if !self.falls_back() => return first,
            Ok(sol) => newton_failure(sol),
            Err(e) => e.to_string(),
        };
        match self.solve_from_steady_state(&mut sys, &mut newton) {
            Some((mut sol, periods)) => {
                sol.fallback = Some(Fallback {
                    failure,
                    method: FallbackMethod::SteadyState { periods },
                });
                Ok(sol)
            }
            None => first,
        }
    }

    /// Newton from the steady state of a time integration from rest
    /// ([`guess_from_steady_state`]): the converged solution and the periods integrated, or
    /// `None` when the integration or Newton fails.
    fn solve_from_steady_state(
        &self,
        sys: &mut ForcedBalance<'_>,
        newton: &mut Newton,
    ) -> Option<(HbSolution, usize)> {
        let rest = vec![0.0; self.system().info().dim()];
        let (mut x, periods) =
            guess_from_steady_state(self.system(), self.parameters(), &rest, self.basis()).ok()?;
        let report = newton.solve(sys, &mut x).ok()?;
        let sol = self.solution(x, sys.omega(), report);
        sol.converged().then_some((sol, periods))
    }

    /// The autonomous solve: unknowns `(X, omega)` with the phase condition of
    /// [`crate::problem::autonomous`]. From `guess` and [`HbProblem::frequency_guess`] when both are
    /// given; otherwise, or when Newton fails from them, from
    /// [`crate::time::warmstart::guess_from_simulation`].
    fn solve_autonomous(&self, guess: Option<&[f64]>) -> Result<HbSolution, HbError> {
        let m = self.basis().len();
        let attempt = |x0: &[f64], omega0: f64| self.solve_cycle_from(x0, omega0);
        // A failure from the given guess, reported if the warm start fails too.
        let mut from_guess: Option<HbError> = None;
        // Why Newton failed from the complete guess, for the report of a warm start that then
        // converged.
        let mut guess_failure: Option<String> = None;
        if let (Some(g), Some(w)) = (guess, self.frequency_guess()) {
            if g.len() != m {
                return Err(HbError::InvalidInput(format!(
                    "the guess has {} coefficients, the basis {m}",
                    g.len()
                )));
            }
            match attempt(g, w) {
                Ok(sol) if sol.converged() => return Ok(sol),
                Ok(sol) => guess_failure = Some(newton_failure(&sol)),
                Err(e) if !e.is_input() => {
                    guess_failure = Some(e.to_string());
                    from_guess = Some(e);
                }
                Err(e) => return Err(e),
            }
        }
        let x0 = vec![0.1; self.system().info().dim()];
        let hint = self
            .frequency_guess()
            .map(|w| 2.0 * std::f64::consts::PI / w);
        let warm = crate::time::warmstart::guess_from_simulation(
            self.system(),
            self.parameters(),
            &x0,
            self.basis(),
            hint,
        );
        match (warm, from_guess) {
            (Ok((g, w)), _) => attempt(&g, w).map(|mut sol| {
                if let Some(failure) = guess_failure.filter(|_| sol.converged()) {
                    sol.fallback = Some(Fallback {
                        failure,
                        method: FallbackMethod::Simulation,
                    });
                }
                sol
            }),
            (Err(_), Some(e)) => Err(e),
            (Err(e), None) => Err(e),
        }
    }

    /// Newton from `guess` alone, with no fall-back start: for a forced system the forced
    /// equations (`omega` is ignored), for an autonomous one the equations in `(X, omega)`
    /// from `(guess, omega)` with the phase condition relative to `guess`. An autonomous
    /// solve that converges onto an equilibrium is a [`HbError::Numerical`] failure. Used
    /// where a start near a known orbit must not be replaced by another one (branch
    /// switching).
    pub fn solve_from(&self, guess: &[f64], omega: f64) -> Result<HbSolution, HbError> {
        if !self.is_autonomous() {
            return self.clone().with_fallback(false).solve(Some(guess));
        }
        if guess.len() != self.basis().len() {
            return Err(HbError::InvalidInput(format!(
                "the guess has {} coefficients, the basis {}",
                guess.len(),
                self.basis().len()
            )));
        }
        self.solve_cycle_from(guess, omega)
    }

    /// Newton on the autonomous equations from `(x0, omega0)`, the phase condition relative
    /// to `x0`; a converged equilibrium is refused.
    fn solve_cycle_from(&self, x0: &[f64], omega0: f64) -> Result<HbSolution, HbError> {
        let mut sys = AutonomousBalance::new(self, x0)?;
        let layout = sys.layout();
        let mut y = layout.pack(x0, omega0, &[]);
        let mut newton = Newton::for_system(&sys, self.newton.clone())?;
        let report = newton.solve(&mut sys, &mut y)?;
        let omega = layout.omega(&y).unwrap_or(omega0);
        y.truncate(layout.coefficient_count());
        let sol = self.solution(y, omega, report);
        match sol.converged().then(|| equilibrium(&sol.orbit)).flatten() {
            Some((amplitude, mean)) => Err(HbError::numerical(
                Stage::new(AUTONOMOUS),
                format!(
                    "Newton converged onto an equilibrium, not a limit cycle: every harmonic \
                     is at round-off (largest amplitude {amplitude:.1e} against states of \
                     size {mean:.3}), so there is no cycle near this start"
                ),
            )),
            None => Ok(sol),
        }
    }

    /// Packs coefficients, frequency and a report into an [`HbSolution`], evaluating outputs.
    pub fn solution(&self, x: Vec<f64>, omega: f64, report: NewtonReport) -> HbSolution {
        let orbit = Orbit::new(self.shared_basis().clone(), x, omega);
        let system = self.system();
        let outputs = output::names(system)
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let v = output::system_output(system, k, &orbit, self.parameters());
                (name.clone(), v)
            })
            .collect();
        HbSolution {
            orbit,
            parameters: self.parameters().to_vec(),
            parameter_names: self.parameter_names().to_vec(),
            state_names: self.balanced_info().state_names().to_vec(),
            outputs,
            report,
            fallback: None,
        }
    }
}

/// Why Newton stopped short on `sol`, in words.
fn newton_failure(sol: &HbSolution) -> String {
    format!(
        "{} after {} iterations, residual norm {:.1e}",
        sol.report.reason.describe(),
        sol.report.iterations,
        sol.report.residual_norm
    )
}

/// The stage of the autonomous solve.
const AUTONOMOUS: &str = "the autonomous solve";

/// `(largest harmonic amplitude, largest |mean|)` of `orbit` when every harmonic `k >= 1` is
/// at round-off against the states' size (`1e-9` relative): the orbit is an equilibrium.
fn equilibrium(orbit: &Orbit) -> Option<(f64, f64)> {
    let (mut amplitude, mut mean): (f64, f64) = (0.0, 0.0);
    for i in 0..orbit.dim() {
        mean = mean.max(orbit.mean(i).abs());
        for (_, c, s) in orbit.harmonics(i) {
            amplitude = amplitude.max(c.hypot(s));
        }
    }
    (amplitude <= 1e-9 * (1.0 + mean)).then_some((amplitude, mean))
}

/// A zero coefficient vector for `basis`.
pub fn zero_guess(basis: &SpectralBasis) -> Vec<f64> {
    vec![0.0; basis.len()]
}
