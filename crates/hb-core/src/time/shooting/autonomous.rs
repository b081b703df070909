//! Shooting for a periodic orbit of an autonomous system: the period is an unknown, closed by a
//! phase condition.

use super::monodromy::monodromy;
use super::not_converged;
use super::{check_shooting_options, check_system, dense_jacobian, dense_solve, max_norm};
use super::{ShootingOptions, ShootingResult};
use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;

/// The stage of [`shoot_autonomous`]'s Newton iteration.
const AUTONOMOUS: &str = "the autonomous shooting equations";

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
/// Errors: [`HbError::InvalidInput`] for wrong inputs, a forced system (use [`shoot_forced`](super::shoot_forced))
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
