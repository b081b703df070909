//! `HbProblem::solve_resolved`: raise `H` until the orbit is resolved.
//!
//! A solve at a fixed `H` can converge to round-off while its orbit is still far from the
//! periodic solution of the ODE (the truncation error is invisible to Newton). Resolution
//! is judged on two measures at once:
//!
//! - the orbit's relative spectral tail ([`Orbit::tail`](crate::Orbit::tail)) is at most the
//!   tolerance, and
//! - the quantities asked for (every state's minimum and maximum, the system's outputs and
//!   whatever the caller watches) moved by at most `tolerance * max(1, |value|)` from the
//!   previous `H`.
//!
//! `H` grows by half (at least by 2) from the problem's own, each solve starting from the
//! previous orbit, up to [`Resolution::max_harmonics`]. A sample count set on the problem
//! grows in proportion; the default (alias-free) count follows `H`.

use crate::error::HbError;
use crate::problem::solution::HbSolution;
use crate::problem::HbProblem;

/// How [`HbProblem::solve_resolved`] raises `H`.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolution {
    /// The tolerance of the tail and of the watched quantities. Default `1e-8`.
    pub tolerance: f64,
    /// The largest `H` tried. Default [`DEFAULT_MAX_AUTO_HARMONICS`].
    pub max_harmonics: usize,
}

/// The default cap on `H` of an automatic resolution.
pub const DEFAULT_MAX_AUTO_HARMONICS: usize = 200;

impl Default for Resolution {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            max_harmonics: DEFAULT_MAX_AUTO_HARMONICS,
        }
    }
}

/// What [`HbProblem::solve_resolved`] (or [`HbProblem::resolve_with`]) found.
#[derive(Clone)]
pub struct Resolved<'a, T = HbSolution> {
    /// The problem at the `H` used (for stability, outputs or a further solve).
    pub problem: HbProblem<'a>,
    /// The solution at that `H`.
    pub solution: T,
    /// Its spectral tail.
    pub tail: f64,
    /// Whether both measures met the tolerance. `false` when `H` reached its cap or a solve
    /// did not converge (the solution is then the last one computed).
    pub resolved: bool,
    /// `(H, tail)` of every solve, in order.
    pub history: Vec<(usize, f64)>,
}

impl<'a> HbProblem<'a> {
    /// Solves from `guess` at this problem's `H`, then at larger `H` until the orbit is
    /// resolved to `resolution` (the module documentation says how), watching also the
    /// values `watch` returns of each solution (e.g. a target's outputs).
    ///
    /// A solve that does not converge ends the search: the result holds it, `resolved` false.
    ///
    /// ```
    /// use std::sync::LazyLock;
    /// use hb_core::problem::resolve::Resolution;
    /// use hb_core::{Dynamics, FrequencyKind, HbProblem, Parameter, SystemInfo};
    ///
    /// /// A forced Duffing oscillator x'' + 0.1 x' + x + x^3 = cos(t).
    /// struct Duffing;
    /// static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
    ///     let omega = Parameter::new("Omega", 1.0, "frequency");
    ///     SystemInfo::new("duffing", ["x", "v"], vec![omega], FrequencyKind::Parameter(0))
    /// });
    /// impl Dynamics for Duffing {
    ///     fn info(&self) -> &SystemInfo { &INFO }
    ///     fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
    ///         out[0] = x[1];
    ///         out[1] = -0.1 * x[1] - x[0] - x[0].powi(3) + (p[0] * t).cos();
    ///     }
    ///     fn jacobian(&self, _t: f64, x: &[f64], _p: &[f64], j: &mut [f64]) {
    ///         j.copy_from_slice(&[0.0, 1.0, -1.0 - 3.0 * x[0] * x[0], -0.1]);
    ///     }
    /// }
    ///
    /// let r = HbProblem::new(&Duffing, 3)?.solve_resolved(None, &Resolution::default(), |_| vec![])?;
    /// assert!(r.resolved && r.tail <= 1e-8);
    /// assert!(r.problem.basis().harmonics() > 3);
    /// # Ok::<(), hb_core::HbError>(())
    /// ```
    pub fn solve_resolved(
        &self,
        guess: Option<&[f64]>,
        resolution: &Resolution,
        watch: impl FnMut(&HbSolution) -> Vec<f64>,
    ) -> Result<Resolved<'a>, HbError> {
        self.resolve_with(
            resolution,
            |p, previous: Option<&HbSolution>| match previous {
                None => p.solve(guess),
                Some(s) => p.solve(Some(&s.orbit.coefficients_on(p.basis()))),
            },
            |s| s,
            watch,
        )
    }

    /// The resolution loop of any solve that yields a periodic solution: `solve(problem,
    /// previous)` solves `problem` (this one first, with `previous = None`; then each raised
    /// one, seeded from the previous result, whose frequency is already set as the guess of
    /// an autonomous problem), `solution` reads the orbit of a result, and `watch` the values
    /// that must settle besides the extremes and outputs. [`HbProblem::solve_resolved`] is
    /// this with the plain solve; hb-core's targets use it with the inverse problem.
    pub fn resolve_with<T>(
        &self,
        resolution: &Resolution,
        mut solve: impl FnMut(&HbProblem<'a>, Option<&T>) -> Result<T, HbError>,
        solution: impl Fn(&T) -> &HbSolution,
        mut watch: impl FnMut(&T) -> Vec<f64>,
    ) -> Result<Resolved<'a, T>, HbError> {
        if !(resolution.tolerance.is_finite() && resolution.tolerance > 0.0) {
            return Err(HbError::InvalidInput(format!(
                "the resolution tolerance must be positive and finite, got {}",
                resolution.tolerance
            )));
        }
        let h0 = self.basis().harmonics();
        let mut problem = self.clone();
        let mut result = solve(&problem, None)?;
        let mut history = Vec::new();
        let mut previous: Option<Vec<f64>> = None;
        loop {
            let sol = solution(&result);
            let tail = sol.orbit.tail();
            let h = problem.basis().harmonics();
            history.push((h, tail));
            if !sol.converged() {
                return Ok(Resolved {
                    problem,
                    solution: result,
                    tail,
                    resolved: false,
                    history,
                });
            }
            let mut values = watched(sol);
            values.extend(watch(&result));
            let settled = previous.as_ref().is_some_and(|p| {
                p.len() == values.len()
                    && p.iter().zip(&values).all(|(a, b)| {
                        (a - b).abs() <= resolution.tolerance * b.abs().max(1.0)
                            || (a.is_nan() && b.is_nan())
                    })
            });
            let resolved = settled && tail <= resolution.tolerance;
            let next = (h + 2).max(h.div_ceil(2) * 3).min(resolution.max_harmonics);
            if resolved || next <= h {
                return Ok(Resolved {
                    problem,
                    solution: result,
                    tail,
                    resolved,
                    history,
                });
            }
            previous = Some(values);
            let mut raised = problem.clone().with_harmonics(next)?;
            if let Some(n) = self.samples {
                raised = raised.with_samples((n * next).div_ceil(h0))?;
            }
            if raised.is_autonomous() {
                raised = raised.with_frequency_guess(sol.orbit.omega())?;
            }
            result = solve(&raised, Some(&result))?;
            problem = raised;
        }
    }
}

/// Every state's minimum and maximum, then the system's outputs.
fn watched(solution: &HbSolution) -> Vec<f64> {
    let orbit = &solution.orbit;
    let mut values: Vec<f64> = (0..orbit.dim())
        .flat_map(|i| {
            let (lo, hi) = orbit.extremes(i);
            [lo, hi]
        })
        .collect();
    values.extend(solution.outputs.iter().map(|(_, v)| *v));
    values
}
