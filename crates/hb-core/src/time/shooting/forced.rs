//! Shooting for the periodic orbit of a forced system: Newton on `phi_T(x0) - x0 = 0`.

use super::monodromy::monodromy;
use super::{check_shooting_options, check_system, dense_solve, max_norm, not_converged};
use super::{ShootingOptions, ShootingResult};
use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;

/// The stage of [`shoot_forced`]'s Newton iteration.
const FORCED: &str = "the shooting equations";

/// Finds the periodic orbit of period `period` of a forced system by shooting from `t = 0`:
/// Newton's method on `F(x0) = phi_T(x0) - x0 = 0` with the exact Jacobian `M - I`, `M` the
/// monodromy matrix from [`monodromy`](super::monodromy).
///
/// `period` is normally `2 pi / Omega`; a multiple of it finds a subharmonic orbit. Full Newton
/// steps are taken (no damping): the guess should be near the orbit, e.g. the end of a
/// transient simulation.
///
/// Errors: [`HbError::InvalidInput`] for wrong inputs or an autonomous system (use
/// [`shoot_autonomous`](super::shoot_autonomous)); [`HbError::NoConvergence`] without convergence within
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
