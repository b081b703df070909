//! Independent time-domain references for harmonic balance: monodromy matrices with their
//! Floquet multipliers, and shooting for periodic orbits.
//!
//! Nothing here uses the spectral machinery of the crate: the state is integrated together with
//! its variational equations `Phi' = J(t, x(t)) Phi`, `Phi(t0) = I`, by the adaptive DOP853 of
//! `ode_solvers` (as in [`crate::simulate()`]), so the monodromy matrix `M = Phi(t0 + T)` and
//! its eigenvalues (the Floquet multipliers) are an independent check of the stability computed
//! from a harmonic-balance solution. Shooting solves `phi_T(x0) = x0` by Newton's method with
//! the exact Jacobian `M - I` ([`shoot_forced`]), or, for self-excited systems, the bordered
//! system with the period as an unknown and a Poincare phase condition ([`shoot_autonomous`]).
//!
//! Shooting always starts at `t0 = 0`, where a harmonic-balance orbit is evaluated at phase 0.

use std::cell::RefCell;

use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;
use ode_solvers::{DVector, Dop853, OutputType, System};

use crate::error::{HbError, Stage};
use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::model::info::FrequencyKind;
use crate::time::simulate::SimulationOptions;

/// The monodromy matrix of a trajectory over one period, with its end state and eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct Monodromy {
    /// `Phi(t0 + T)`, the state transition matrix over the period, row-major `n x n`:
    /// `matrix[i * n + j] = d x_i(t0 + T) / d x_j(t0)`.
    pub matrix: Vec<f64>,
    /// The state `x(t0 + T)` reached from the initial state.
    pub end_state: Vec<f64>,
    /// The eigenvalues of `matrix` (the Floquet multipliers when the trajectory is periodic),
    /// sorted by descending modulus.
    pub multipliers: Vec<Complex64>,
}

impl Monodromy {
    /// The number of states `n`.
    pub fn dim(&self) -> usize {
        self.end_state.len()
    }

    /// The entry `d x_i(t0 + T) / d x_j(t0)`.
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        self.matrix[i * self.dim() + j]
    }
}

/// Options of the shooting Newton iteration. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct ShootingOptions {
    /// Convergence when the max-norm of the residual (`phi_T(x0) - x0`, and the phase condition
    /// in the autonomous case) is at most this. Default `1e-11`.
    pub tolerance: f64,
    /// The cap on Newton steps. Default `30`.
    pub max_iterations: usize,
    /// The integrator options used for every period integration. Default
    /// [`SimulationOptions::default`] (`rtol = atol = 1e-12`).
    pub integration: SimulationOptions,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-11,
            max_iterations: 30,
            integration: SimulationOptions::default(),
        }
    }
}

/// A periodic orbit found by shooting.
#[derive(Clone, Debug, PartialEq)]
pub struct ShootingResult {
    /// The initial state at `t = 0` of the periodic orbit.
    pub x0: Vec<f64>,
    /// The period: the given one for forced systems, the solved one for autonomous systems.
    pub period: f64,
    /// The number of Newton steps taken.
    pub iterations: usize,
    /// The max-norm of the residual at `x0` (including the phase condition when autonomous).
    pub residual: f64,
    /// The monodromy matrix of the orbit from `x0` over `period`, with its Floquet multipliers.
    pub monodromy: Monodromy,
}

/// The state with its variational equations, and time as the last component.
///
/// Layout of `y`: `x` (n), `Phi` row-major (n^2), `t` (1). Time is a state for the reason given
/// in [`crate::simulate()`]: `ode_solvers` 0.6.2's DOP853 tableau has `c_12 = 0`.
struct Variational<'a> {
    system: &'a dyn Dynamics,
    p: &'a [f64],
    n: usize,
    pattern: Vec<JacobianEntry>,
    /// The Jacobian values in the order of `pattern`.
    values: RefCell<Vec<f64>>,
    /// The dense row-major Jacobian.
    dense: RefCell<Vec<f64>>,
}

impl System<f64, DVector<f64>> for Variational<'_> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let n = self.n;
        let m = n + n * n;
        let y = y.as_slice();
        let t = y[m];
        let (x, phi) = y[..m].split_at(n);
        let dy = dy.as_mut_slice();
        dy[m] = 1.0;
        let (dx, dphi) = dy[..m].split_at_mut(n);
        self.system.rhs(t, x, self.p, dx);

        let mut values = self.values.borrow_mut();
        let mut jac = self.dense.borrow_mut();
        self.system.jacobian(t, x, self.p, &mut values);
        jac.iter_mut().for_each(|v| *v = 0.0);
        for (e, v) in self.pattern.iter().zip(values.iter()) {
            jac[e.row * n + e.col] = *v;
        }
        // dPhi = J Phi.
        for i in 0..n {
            let row = &jac[i * n..(i + 1) * n];
            let out = &mut dphi[i * n..(i + 1) * n];
            out.iter_mut().for_each(|v| *v = 0.0);
            for (k, &jik) in row.iter().enumerate() {
                if jik != 0.0 {
                    let phi_k = &phi[k * n..(k + 1) * n];
                    for (o, &pkj) in out.iter_mut().zip(phi_k) {
                        *o += jik * pkj;
                    }
                }
            }
        }
    }
}

/// Checks the parameter vector, the state vector and the Jacobian pattern of `system`.
fn check_system(system: &dyn Dynamics, p: &[f64], x: &[f64]) -> Result<usize, HbError> {
    let n = system.info().dim();
    if n == 0 {
        return Err(HbError::InvalidInput(
            "the system has no states".to_string(),
        ));
    }
    let n_par = system.info().parameters().len();
    if p.len() != n_par {
        return Err(HbError::InvalidInput(format!(
            "expected {n_par} parameters, got {}",
            p.len()
        )));
    }
    if x.len() != n {
        return Err(HbError::InvalidInput(format!(
            "initial state: expected {n} states, got {}",
            x.len()
        )));
    }
    if x.iter().chain(p).any(|v| !v.is_finite()) {
        return Err(HbError::InvalidInput(
            "the initial state and the parameters must be finite".to_string(),
        ));
    }
    Ok(n)
}

/// The Jacobian of `system` at `(t, x)` as a dense row-major `n x n` matrix.
fn dense_jacobian(
    system: &dyn Dynamics,
    pattern: &[JacobianEntry],
    t: f64,
    x: &[f64],
    p: &[f64],
) -> Vec<f64> {
    let n = x.len();
    let mut values = vec![0.0; pattern.len()];
    system.jacobian(t, x, p, &mut values);
    let mut jac = vec![0.0; n * n];
    for (e, v) in pattern.iter().zip(&values) {
        jac[e.row * n + e.col] = *v;
    }
    jac
}

/// The eigenvalues of the row-major `n x n` matrix, sorted by descending modulus.
fn sorted_eigenvalues(n: usize, matrix: &[f64]) -> Result<Vec<Complex64>, HbError> {
    let a = Mat::<f64>::from_fn(n, n, |i, j| matrix[i * n + j]);
    let mut eig = a.eigenvalues().map_err(|e| {
        HbError::integration(
            Stage::new(MONODROMY),
            format!("the eigenvalues of the monodromy matrix could not be computed: {e:?}"),
        )
    })?;
    eig.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok(eig)
}

/// Integrates `system` at parameters `p` from `x0` at time `t0` over one `period` together with
/// its variational equations, and returns the monodromy matrix `Phi(t0 + period)`, the end state
/// and the eigenvalues of the matrix (the Floquet multipliers when the trajectory is periodic).
///
/// The integration is DOP853 with `options.rtol` and `options.atol` applied to the state and the
/// matrix alike; the end values are those of the integrator's last step, which ends exactly at
/// `t0 + period` (no dense-output interpolation).
///
/// Errors: [`HbError::InvalidInput`] for wrong lengths, non-finite values, a Jacobian pattern
/// outside `n x n` or a non-positive period; [`HbError::Integration`] when the integrator fails
/// or the solution becomes non-finite.
pub fn monodromy(
    system: &dyn Dynamics,
    p: &[f64],
    x0: &[f64],
    t0: f64,
    period: f64,
    options: &SimulationOptions,
) -> Result<Monodromy, HbError> {
    let n = check_system(system, p, x0)?;
    if !(period.is_finite() && period > 0.0 && t0.is_finite()) {
        return Err(HbError::InvalidInput(format!(
            "monodromy: start time {t0} and period {period} must be finite, the period positive"
        )));
    }
    let pattern = system.jacobian_pattern();
    if let Some(e) = pattern.iter().find(|e| e.row >= n || e.col >= n) {
        return Err(HbError::InvalidInput(format!(
            "the Jacobian pattern entry ({}, {}) lies outside the {n} x {n} Jacobian",
            e.row, e.col
        )));
    }
    let m = n + n * n;
    let mut y0 = DVector::zeros(m + 1);
    {
        let y = y0.as_mut_slice();
        y[..n].copy_from_slice(x0);
        for i in 0..n {
            y[n + i * n + i] = 1.0;
        }
        y[m] = t0;
    }
    let n_values = pattern.len();
    let rhs = Variational {
        system,
        p,
        n,
        pattern,
        values: RefCell::new(vec![0.0; n_values]),
        dense: RefCell::new(vec![0.0; n * n]),
    };
    // Sparse output records the solution after every accepted step; the last step is shortened
    // to end exactly at `t0 + period`, so its value is the integrator's own, not interpolated.
    let mut stepper = Dop853::from_param(
        rhs,
        t0,
        t0 + period,
        period,
        y0,
        options.rtol,
        options.atol,
        0.9,
        0.0,
        0.333,
        6.0,
        period,
        0.0,
        options.max_steps,
        1000,
        OutputType::Sparse,
    );
    stepper.integrate().map_err(|e| {
        HbError::integration(
            Stage::new(MONODROMY),
            format!("monodromy over [{t0}, {}]: {e}", t0 + period),
        )
    })?;
    let last = stepper.y_out().last().ok_or_else(|| {
        HbError::integration(Stage::new(MONODROMY), "the integrator returned no output")
    })?;
    let last = last.as_slice();
    if last.iter().any(|v| !v.is_finite()) {
        return Err(HbError::integration(
            Stage::new(MONODROMY),
            format!(
                "the state or its variational matrix became non-finite before t = {}",
                t0 + period
            ),
        ));
    }
    let end_state = last[..n].to_vec();
    let matrix = last[n..m].to_vec();
    let multipliers = sorted_eigenvalues(n, &matrix)?;
    Ok(Monodromy {
        matrix,
        end_state,
        multipliers,
    })
}

fn check_shooting_options(options: &ShootingOptions) -> Result<(), HbError> {
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(HbError::InvalidInput(format!(
            "shooting tolerance {} must be positive and finite",
            options.tolerance
        )));
    }
    Ok(())
}

fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, &b| a.max(b.abs()))
}

/// Solves the dense system `a x = b` (row-major `a`) by LU with partial pivoting.
fn dense_solve(size: usize, a: &[f64], b: &[f64], iteration: usize) -> Result<Vec<f64>, HbError> {
    let a = Mat::<f64>::from_fn(size, size, |i, j| a[i * size + j]);
    let b = Mat::<f64>::from_fn(size, 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&b);
    let x: Vec<f64> = (0..size).map(|i| x[(i, 0)]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(HbError::SingularJacobian { iteration });
    }
    Ok(x)
}

/// The stage of the monodromy matrix's integration and eigenvalues.
const MONODROMY: &str = "the monodromy matrix";
/// The stage of [`shoot_forced`]'s Newton iteration.
const FORCED: &str = "the shooting equations";
/// The stage of [`shoot_autonomous`]'s Newton iteration.
const AUTONOMOUS: &str = "the autonomous shooting equations";

/// Shooting at `stage` that ran out of Newton steps: a numerical failure, the inputs were
/// acceptable.
fn not_converged(stage: &str, max_iterations: usize, residual: f64, tolerance: f64) -> HbError {
    HbError::no_convergence(
        Stage::newton(stage, max_iterations),
        format!(
            "shooting did not converge in {max_iterations} Newton steps (residual {residual:e} > \
             tolerance {tolerance:e}); the guess is too far from a periodic orbit"
        ),
    )
}

/// Finds the periodic orbit of period `period` of a forced system by shooting from `t = 0`:
/// Newton's method on `F(x0) = phi_T(x0) - x0 = 0` with the exact Jacobian `M - I`, `M` the
/// monodromy matrix from [`monodromy`].
///
/// `period` is normally `2 pi / Omega`; a multiple of it finds a subharmonic orbit. Full Newton
/// steps are taken (no damping): the guess should be near the orbit, e.g. the end of a
/// transient simulation.
///
/// Errors: [`HbError::InvalidInput`] for wrong inputs or an autonomous system (use
/// [`shoot_autonomous`]); [`HbError::NoConvergence`] without convergence within
/// `options.max_iterations` steps;
/// [`HbError::SingularJacobian`] when `M - I` is singular (a multiplier equal to 1);
/// [`HbError::Integration`] when an integration fails.
pub fn shoot_forced(
    system: &dyn Dynamics,
    p: &[f64],
    x_guess: &[f64],
    period: f64,
    options: &ShootingOptions,
) -> Result<ShootingResult, HbError> {
    let n = check_system(system, p, x_guess)?;
    check_shooting_options(options)?;
    if system.info().frequency() == FrequencyKind::Autonomous {
        return Err(HbError::InvalidInput(format!(
            "`{}` is autonomous: its period is an unknown, use shoot_autonomous",
            system.info().name()
        )));
    }
    let mut x = x_guess.to_vec();
    let mut iterations = 0;
    loop {
        let mono = monodromy(system, p, &x, 0.0, period, &options.integration)?;
        let f: Vec<f64> = mono.end_state.iter().zip(&x).map(|(e, x)| e - x).collect();
        let residual = max_norm(&f);
        if residual <= options.tolerance {
            return Ok(ShootingResult {
                x0: x,
                period,
                iterations,
                residual,
                monodromy: mono,
            });
        }
        if iterations >= options.max_iterations {
            return Err(not_converged(
                FORCED,
                options.max_iterations,
                residual,
                options.tolerance,
            ));
        }
        let mut a = mono.matrix.clone();
        for i in 0..n {
            a[i * n + i] -= 1.0;
        }
        let minus_f: Vec<f64> = f.iter().map(|v| -v).collect();
        let dx = dense_solve(n, &a, &minus_f, iterations)?;
        x.iter_mut().zip(&dx).for_each(|(x, d)| *x += d);
        iterations += 1;
    }
}

/// Finds a periodic orbit of an autonomous (self-excited) system by shooting from `t = 0`, with
/// the period as an unknown.
///
/// The unknowns are `(x0, T)` and the equations `phi_T(x0) - x0 = 0` and the Poincare phase
/// condition `f_s(x0) = 0`, `s = phase_state`: the orbit starts where state `s` is at an
/// extremum (`x_s'(0) = 0`). Newton's method uses the exact bordered Jacobian
///
/// ```text
/// [ M - I            f(phi_T(x0)) ]
/// [ df_s/dx (x0)     0            ]
/// ```
///
/// whose last column is `d phi_T / dT`. `f` must not depend on time. Full Newton steps are
/// taken (no damping): the guess should be near the orbit; for a family of orbits, continue
/// in small parameter steps (a secant predictor helps).
///
/// Errors: [`HbError::InvalidInput`] for wrong inputs, a forced system (use [`shoot_forced`])
/// or `phase_state >= dim`; [`HbError::Numerical`] when the period becomes non-positive;
/// [`HbError::NoConvergence`] without convergence within `options.max_iterations` steps;
/// [`HbError::SingularJacobian`] when the bordered Jacobian is
/// singular (e.g. when `f_s` does not vary transversally to the orbit);
/// [`HbError::Integration`] when an integration fails.
pub fn shoot_autonomous(
    system: &dyn Dynamics,
    p: &[f64],
    x_guess: &[f64],
    period_guess: f64,
    phase_state: usize,
    options: &ShootingOptions,
) -> Result<ShootingResult, HbError> {
    let n = check_system(system, p, x_guess)?;
    check_shooting_options(options)?;
    if let FrequencyKind::Parameter(_) = system.info().frequency() {
        return Err(HbError::InvalidInput(format!(
            "`{}` is forced: its period is fixed by the forcing, use shoot_forced",
            system.info().name()
        )));
    }
    if phase_state >= n {
        return Err(HbError::InvalidInput(format!(
            "phase state {phase_state} does not exist: the system has {n} states"
        )));
    }
    if !(period_guess.is_finite() && period_guess > 0.0) {
        return Err(HbError::InvalidInput(format!(
            "the period guess {period_guess} must be positive and finite"
        )));
    }
    let pattern = system.jacobian_pattern();
    let size = n + 1;
    let mut x = x_guess.to_vec();
    let mut period = period_guess;
    let mut f_start = vec![0.0; n];
    let mut f_end = vec![0.0; n];
    let mut iterations = 0;
    loop {
        let mono = monodromy(system, p, &x, 0.0, period, &options.integration)?;
        system.rhs(0.0, &x, p, &mut f_start);
        let mut residual_vec: Vec<f64> =
            mono.end_state.iter().zip(&x).map(|(e, x)| e - x).collect();
        residual_vec.push(f_start[phase_state]);
        let residual = max_norm(&residual_vec);
        if !residual.is_finite() {
            return Err(HbError::integration(
                Stage::newton(AUTONOMOUS, iterations),
                "the shooting residual is not finite",
            ));
        }
        if residual <= options.tolerance {
            return Ok(ShootingResult {
                x0: x,
                period,
                iterations,
                residual,
                monodromy: mono,
            });
        }
        if iterations >= options.max_iterations {
            return Err(not_converged(
                AUTONOMOUS,
                options.max_iterations,
                residual,
                options.tolerance,
            ));
        }
        system.rhs(period, &mono.end_state, p, &mut f_end);
        let jac0 = dense_jacobian(system, &pattern, 0.0, &x, p);
        let mut a = vec![0.0; size * size];
        for i in 0..n {
            for j in 0..n {
                a[i * size + j] = mono.matrix[i * n + j] - if i == j { 1.0 } else { 0.0 };
            }
            a[i * size + n] = f_end[i];
        }
        a[n * size..n * size + n].copy_from_slice(&jac0[phase_state * n..(phase_state + 1) * n]);
        let minus_r: Vec<f64> = residual_vec.iter().map(|v| -v).collect();
        let step = dense_solve(size, &a, &minus_r, iterations)?;
        x.iter_mut().zip(&step[..n]).for_each(|(x, d)| *x += d);
        period += step[n];
        if !(period.is_finite() && period > 0.0) {
            return Err(HbError::numerical(
                Stage::newton(AUTONOMOUS, iterations + 1),
                format!(
                    "the period became {period} at Newton step {}; the guess is too far from a \
                     periodic orbit",
                    iterations + 1
                ),
            ));
        }
        iterations += 1;
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::model::test_models::LinearOscillator;

    fn assert_multipliers(got: &[Complex64], expected: &[Complex64], tol: f64) {
        assert_eq!(got.len(), expected.len());
        for e in expected {
            let d = got
                .iter()
                .map(|g| (g - e).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < tol,
                "multiplier {e} not found in {got:?} (distance {d:e})"
            );
        }
    }

    #[test]
    fn linear_oscillator_multipliers_are_analytic() {
        let zeta = 0.1;
        // w0 = F = Omega = 1.
        let p = [zeta, 1.0, 1.0, 1.0];
        let t = 2.0 * PI;
        let opts = SimulationOptions::default();
        let mono = monodromy(&LinearOscillator, &p, &[0.3, -0.2], 0.0, t, &opts).unwrap();
        let wd = (1.0 - zeta * zeta).sqrt();
        let expected = [
            (Complex64::new(-zeta, wd) * t).exp(),
            (Complex64::new(-zeta, -wd) * t).exp(),
        ];
        let err = expected
            .iter()
            .map(|e| {
                mono.multipliers
                    .iter()
                    .map(|g| (g - e).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        println!(
            "linear oscillator multipliers {:?}, max error {err:e}",
            mono.multipliers
        );
        assert_multipliers(&mono.multipliers, &expected, 1e-10);
        // Also from a different start time (the matrix is independent of t0 here).
        let shifted = monodromy(&LinearOscillator, &p, &[0.3, -0.2], 1.3, t, &opts).unwrap();
        assert_multipliers(&shifted.multipliers, &expected, 1e-10);
    }

    #[test]
    fn linear_oscillator_shooting_gives_the_steady_state() {
        let zeta = 0.1;
        // w0 = F = Omega = 1.
        let p = [zeta, 1.0, 1.0, 1.0];
        let result = shoot_forced(
            &LinearOscillator,
            &p,
            &[1.0, 0.0],
            2.0 * PI,
            &ShootingOptions::default(),
        )
        .unwrap();
        // x(t) = Re(e^{it} / (2 i zeta)) = sin(t) / (2 zeta).
        let exact = [0.0, 1.0 / (2.0 * zeta)];
        let err = (result.x0[0] - exact[0])
            .abs()
            .max((result.x0[1] - exact[1]).abs());
        println!(
            "linear shooting: x0 = {:?}, {} iterations, residual {:e}, error {err:e}",
            result.x0, result.iterations, result.residual
        );
        assert!(err < 1e-10, "x0 = {:?}", result.x0);
        assert!(result.residual <= 1e-11);
        assert!(result.iterations <= 3);
    }

    #[test]
    fn bad_inputs_are_errors() {
        // The autonomous cases (a phase index out of range, forced shooting of an autonomous
        // system) are in tests/shooting.rs, with the builtin Van der Pol.
        let opts = SimulationOptions::default();
        let p = [0.1, 1.0, 1.0, 1.0];
        assert!(matches!(
            monodromy(&LinearOscillator, &p, &[0.0], 0.0, 1.0, &opts),
            Err(HbError::InvalidInput(_))
        ));
        assert!(matches!(
            monodromy(&LinearOscillator, &p, &[0.0, 0.0], 0.0, -1.0, &opts),
            Err(HbError::InvalidInput(_))
        ));
        assert!(matches!(
            monodromy(&LinearOscillator, &[0.1], &[0.0, 0.0], 0.0, 1.0, &opts),
            Err(HbError::InvalidInput(_))
        ));
        let shoot = ShootingOptions::default();
        assert!(matches!(
            shoot_autonomous(&LinearOscillator, &p, &[2.0, 0.0], 6.6, 0, &shoot),
            Err(HbError::InvalidInput(_))
        ));
        let few_steps = SimulationOptions {
            max_steps: 3,
            ..SimulationOptions::default()
        };
        assert!(matches!(
            monodromy(&LinearOscillator, &p, &[0.0, 0.0], 0.0, 100.0, &few_steps),
            Err(HbError::Integration { .. })
        ));
    }
}
