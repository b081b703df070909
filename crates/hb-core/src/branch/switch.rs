//! Branch switching: the start of the other branch at a period doubling or a branch point.
//!
//! **Period doubling.** The branch born there has twice the period. Written with half the
//! base frequency and `2H` harmonics, the old orbit is a solution whose odd harmonics are
//! zero, and the period doubling is a symmetry-breaking branch point: the Jacobian's block on
//! the odd harmonics (which decouples from the even one on such an orbit) is singular there,
//! its null vector the doubled-period mode. For a forced system the half frequency is the
//! forcing's divided by 2 (or 4 on a branch that doubled already:
//! [`HbProblem::with_subharmonic`]). For an autonomous one it is the cycle's own `omega / 2`,
//! an unknown like any autonomous frequency: the unknowns are `(X, omega)` on the doubled
//! basis with the phase condition relative to the start there. The odd block still
//! decouples: `dR/domega = D X` and the phase row `D X_ref` of an orbit with even harmonics
//! only have no odd entries.
//!
//! **Branch point.** The Jacobian `dR/dX` of the orbit (bordered by the `omega` column and
//! the phase row for an autonomous system) is singular; its null vector is the direction of
//! the other branch (a pitchfork of a symmetric structure, a transcritical crossing).
//!
//! In both cases the null vector comes from inverse iteration (three sparse or dense LU solves
//! with the Jacobian at the event), and the start is a Newton solve from the event's orbit
//! plus a multiple of it, a small step in the parameter to either side, accepted when it
//! converges away from the old branch. The branch is then followed from that start by
//! [`continuation_from`](crate::continuation_from) like any other.

use crate::branch::continuation::{Event, EventKind};
use crate::error::{HbError, Stage};
use crate::problem::autonomous::AutonomousBalance;
use crate::problem::forced::ForcedBalance;
use crate::problem::solution::HbSolution;
use crate::problem::HbProblem;
use crate::solver::linear::{LinearSolver, LinearSolverKind};
use crate::solver::newton::NewtonSystem;
use crate::solver::null_vector::{inverse_iteration, NullVectorError};
use crate::spectral::basis::{Coefficient, SpectralBasis};

/// The start of a switched branch: its problem (for a period doubling, the doubled-period
/// one) and its first solution.
pub struct SwitchStart<'a> {
    /// The problem the new branch is followed in.
    pub problem: HbProblem<'a>,
    /// The first solution of the new branch, near the event.
    pub solution: HbSolution,
}

/// The stage of a failed switch.
const SWITCH: &str = "the branch switch";

/// Relative parameter steps tried away from the event, smallest first.
const STEPS: [f64; 4] = [1e-4, 1e-3, 1e-2, 3e-2];

/// Amplitudes of the null vector tried, relative to the orbit's coefficient norm.
const AMPLITUDES: [f64; 4] = [1e-2, 3e-2, 1e-1, 3e-1];

/// The start of the other branch at `event` (a period doubling or a branch point) of a branch
/// of `problem` in the parameter with index `parameter`, forced or autonomous.
///
/// Errors: [`HbError::InvalidInput`] for another kind of event;
/// [`HbError::Numerical`] when no start away from the old branch converges.
pub fn switch_start<'a>(
    problem: &HbProblem<'a>,
    event: &Event,
    parameter: usize,
) -> Result<SwitchStart<'a>, HbError> {
    let doubled = match event.kind {
        EventKind::PeriodDoubling => true,
        EventKind::BranchPoint => false,
        other => {
            return Err(HbError::InvalidInput(format!(
                "a branch can be switched at a period_doubling or a branch_point, not at a {}",
                other.name()
            )))
        }
    };
    let mut at = problem.clone();
    for (i, &v) in event.parameters.iter().enumerate() {
        at = at.with_parameter_index(i, v)?;
    }
    let factor = if doubled { 2 } else { 1 };
    let autonomous = at.is_autonomous();
    if doubled {
        let (h, order) = (at.basis().harmonics(), at.subharmonic());
        if !autonomous {
            at = at.with_subharmonic(2 * order)?;
        }
        at = at.with_harmonics(2 * h)?;
    }
    let mut x0 = vec![0.0; at.basis().len()];
    event.orbit.write_on_multiple(at.basis(), factor, &mut x0);
    // The base frequency on the new basis (an autonomous start's; a forced problem's own).
    let omega0 = event.orbit.omega() / factor as f64;
    // Only the odd harmonics of the doubled basis carry the new mode.
    let carries = |c: Coefficient| match c {
        Coefficient::Mean => !doubled,
        Coefficient::Cos(k) | Coefficient::Sin(k) => !doubled || k % 2 == 1,
    };
    let null = null_vector(&at, &x0, omega0, &carries)?;
    let m = x0.len();
    let norm = x0.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-12);
    let lambda = event.parameter;
    for &step in &STEPS {
        for side in [1.0, -1.0] {
            let value = lambda + side * step * lambda.abs().max(1e-3);
            let Ok(there) = at.clone().with_parameter_index(parameter, value) else {
                continue;
            };
            // The old branch there, to tell the new one from it.
            let old = there.solve_from(&x0, omega0).ok();
            for &a in &AMPLITUDES {
                for sign in [1.0, -1.0] {
                    let start: Vec<f64> = x0
                        .iter()
                        .zip(&null)
                        .map(|(x, v)| x + sign * a * norm * v)
                        .collect();
                    // The null vector's omega component (autonomous, branch point only).
                    let omega = omega0 + null.get(m).map_or(0.0, |v| sign * a * norm * v);
                    let Ok(sol) = there.solve_from(&start, omega) else {
                        continue;
                    };
                    if sol.converged() && away(&sol, old.as_ref(), at.basis(), &carries, norm) {
                        return Ok(SwitchStart {
                            problem: there,
                            solution: sol,
                        });
                    }
                }
            }
        }
    }
    Err(HbError::numerical(
        Stage::new(SWITCH),
        format!(
            "no solution of the other branch was found near the {} at {lambda}: Newton from the \
             event's orbit plus its critical mode came back to the old branch at every \
             step and amplitude tried",
            event.kind.name()
        ),
    ))
}

/// Whether `sol` lies off the old branch: for a period doubling, its odd harmonics are not
/// negligible; for a branch point, it differs from the old branch's solution `old` there.
fn away(
    sol: &HbSolution,
    old: Option<&HbSolution>,
    basis: &SpectralBasis,
    carries: &dyn Fn(Coefficient) -> bool,
    norm: f64,
) -> bool {
    let x = sol.orbit.coefficients();
    let mode: f64 = basis
        .states()
        .iter()
        .flat_map(|sb| (0..sb.len()).map(move |a| (sb.offset + a, sb.describe(a))))
        .filter(|&(_, c)| carries(c))
        .map(|(i, _)| x[i] * x[i])
        .sum::<f64>()
        .sqrt();
    match old {
        // A branch point: every coefficient carries the mode; compare with the old branch.
        Some(o)
            if basis
                .states()
                .iter()
                .all(|sb| (0..sb.len()).all(|a| carries(sb.describe(a)))) =>
        {
            let d: f64 = x
                .iter()
                .zip(o.orbit.coefficients())
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            !o.converged() || d > 1e-4 * norm
        }
        _ => mode > 1e-6 * norm,
    }
}

/// The null vector of the Jacobian of `problem` at `x` (and `omega`, for an autonomous
/// system: the Jacobian in `(X, omega)` with the phase row, whose null vector has `M + 1`
/// components) restricted to the coefficients that `carries` (zero elsewhere; the `omega`
/// component is kept when every coefficient is), normalised: inverse iteration, three solves.
fn null_vector(
    problem: &HbProblem<'_>,
    x: &[f64],
    omega: f64,
    carries: &dyn Fn(Coefficient) -> bool,
) -> Result<Vec<f64>, HbError> {
    if problem.is_autonomous() {
        let mut sys = AutonomousBalance::new(problem, x)?;
        let y = sys.layout().pack(x, omega, &[]);
        null_vector_of(&mut sys, &y, problem.basis(), carries)
    } else {
        let mut sys = ForcedBalance::new(problem)?;
        null_vector_of(&mut sys, x, problem.basis(), carries)
    }
}

/// The restricted null vector of `sys`'s Jacobian at `y`, whose first unknowns are the
/// coefficients of `basis` (any further one, `omega`, kept when every coefficient is).
fn null_vector_of(
    sys: &mut dyn NewtonSystem,
    y: &[f64],
    basis: &SpectralBasis,
    carries: &dyn Fn(Coefficient) -> bool,
) -> Result<Vec<f64>, HbError> {
    let mut values = vec![0.0; sys.pattern().nnz()];
    sys.jacobian(y, &mut values)?;
    let mut lu = LinearSolver::new(sys.pattern(), LinearSolverKind::Auto)
        .map_err(|e| HbError::InvalidInput(e.to_string()))?;
    let singular = |_| HbError::numerical(Stage::new(SWITCH), "the Jacobian at the event");
    // An exactly singular Jacobian cannot be factored: shift the diagonal slightly.
    if lu.factor(&values).is_err() {
        let pattern = sys.pattern();
        for (slot, (r, c)) in pattern.positions().enumerate() {
            if r == c {
                values[slot] += 1e-10;
            }
        }
        lu.factor(&values).map_err(singular)?;
    }
    let mut mask: Vec<bool> = basis
        .states()
        .iter()
        .flat_map(|sb| (0..sb.len()).map(move |a| carries(sb.describe(a))))
        .collect();
    let all = mask.iter().all(|&k| k);
    mask.resize(y.len(), all);
    inverse_iteration(&mut lu, mask.len(), Some(&mask)).map_err(|e| match e {
        NullVectorError::Solve(e) => singular(e),
        NullVectorError::Vanished => HbError::numerical(
            Stage::new(SWITCH),
            "the critical mode at the event vanished",
        ),
    })
}
