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
//!
//! | file | holds |
//! | --- | --- |
//! | `monodromy.rs` | the variational equations and the monodromy matrix with its multipliers |
//! | `forced.rs` | shooting for the periodic orbit of a forced system |
//! | `autonomous.rs` | shooting with the period as an unknown and a phase condition |
//!
//! This file holds the options, the result and the pieces the three share.

mod autonomous;
mod forced;
mod monodromy;

pub use autonomous::shoot_autonomous;
pub use forced::shoot_forced;
pub use monodromy::{monodromy, Monodromy};

use faer::linalg::solvers::Solve;
use faer::Mat;

use crate::error::{HbError, Stage};
use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::time::simulate::SimulationOptions;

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
pub(crate) fn dense_solve(
    size: usize,
    a: &[f64],
    b: &[f64],
    iteration: usize,
) -> Result<Vec<f64>, HbError> {
    let a = Mat::<f64>::from_fn(size, size, |i, j| a[i * size + j]);
    let b = Mat::<f64>::from_fn(size, 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&b);
    let x: Vec<f64> = (0..size).map(|i| x[(i, 0)]).collect();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(HbError::SingularJacobian { iteration });
    }
    Ok(x)
}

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

/// The Jacobian of `system` at `(t, x)` as a dense row-major `n x n` matrix.
pub(crate) fn dense_jacobian(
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

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use num_complex::Complex64;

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
