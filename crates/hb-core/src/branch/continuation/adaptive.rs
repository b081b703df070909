//! Continuation that adapts `H` along the branch: [`continuation_resolved`].
//!
//! The branch is followed at its first point's `H`. When a point's spectral tail
//! ([`Orbit::tail`](crate::Orbit::tail)) exceeds [`RAISE_FACTOR`] times the resolution's
//! tolerance, the run stops there, that point is solved again at a larger `H` by
//! [`HbProblem::solve_resolved`] (from its own orbit), its tangent is written on the new basis,
//! and the branch goes on from it with [`resume_continuation`] exactly as a resumed branch
//! does. The factor keeps `H` from being raised at every point once the tail hovers near the
//! tolerance. `H` only grows along a branch.

use crate::branch::continuation::{
    continuation_from, resume_continuation, Branch, BranchEnd, BranchPoint, ContinuationOptions,
    Event, OnPoint,
};
use crate::error::HbError;
use crate::problem::resolve::Resolution;
use crate::problem::solution::HbSolution;
use crate::problem::HbProblem;

/// A point whose tail exceeds this many times the tolerance raises `H`.
pub const RAISE_FACTOR: f64 = 10.0;

/// Follows the branch of `problem` from `first` as [`continuation_from`] does, raising `H`
/// where a point's tail exceeds [`RAISE_FACTOR`] times `resolution.tolerance` (the module
/// documentation says how). `on_point` sees every point kept (a point that raised `H` is
/// seen once, at the new `H`). Returns the branch (its points on bases of growing `H`) and
/// the `(H, parameter)` of every raise.
pub fn continuation_resolved(
    problem: &HbProblem<'_>,
    first: &HbSolution,
    options: &ContinuationOptions,
    resolution: &Resolution,
    on_point: &mut OnPoint<'_>,
) -> Result<(Branch, Vec<(usize, f64)>), HbError> {
    let limit = RAISE_FACTOR * resolution.tolerance;
    let mut raises = Vec::new();
    let mut points: Vec<BranchPoint> = Vec::new();
    let mut events: Vec<Event> = Vec::new();
    let mut problem = problem.clone();
    let mut history: Option<Branch> = None;
    loop {
        // Stop at (and do not show) the first point whose tail is over the limit.
        let mut over = false;
        let mut watch = |p: &BranchPoint, e: &[Event]| {
            if p.orbit.tail() > limit && problem.basis().harmonics() < resolution.max_harmonics {
                over = true;
                return false;
            }
            on_point(p, e)
        };
        let segment = match history.take() {
            None => continuation_from(&problem, first, options, &mut watch)?,
            Some(h) => resume_continuation(&problem, options, h, &mut watch)?,
        };
        let offset = points.len();
        let mut seg_points = segment.points;
        let last = if over { seg_points.pop() } else { None };
        events.extend(segment.events.into_iter().map(|mut e| {
            e.point += offset;
            e
        }));
        points.extend(seg_points);
        let Some(last) = last.filter(|_| over) else {
            return Ok((
                Branch {
                    parameter: segment.parameter,
                    points,
                    events,
                    end: segment.end,
                },
                raises,
            ));
        };
        // The point at a larger H, with its tangent on the new basis.
        let at = problem
            .clone()
            .with_parameter_index(options.parameter, last.parameter)?;
        let at = if at.is_autonomous() {
            at.with_frequency_guess(last.orbit.omega())?
        } else {
            at
        };
        let raised =
            at.solve_resolved(Some(last.orbit.coefficients()), resolution, |_| Vec::new())?;
        if !raised.solution.converged() {
            return Ok((
                Branch {
                    parameter: segment.parameter,
                    points,
                    events,
                    end: BranchEnd::StepTooSmall(last.parameter),
                },
                raises,
            ));
        }
        let basis = raised.problem.basis();
        let m_old = last.orbit.coefficients().len();
        let direction = crate::spectral::orbit::Orbit::new(
            last.orbit.shared_basis().clone(),
            last.tangent[..m_old].to_vec(),
            last.orbit.omega(),
        );
        let mut tangent = direction.coefficients_on(basis);
        tangent.extend_from_slice(&last.tangent[m_old..]);
        let norm = tangent.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 {
            tangent.iter_mut().for_each(|v| *v /= norm);
        }
        let point = BranchPoint {
            orbit: raised.solution.orbit.clone(),
            parameters: raised.solution.parameters.clone(),
            tangent,
            ..last
        };
        raises.push((basis.harmonics(), point.parameter));
        if !on_point(&point, &[]) {
            points.push(point);
            return Ok((
                Branch {
                    parameter: segment.parameter,
                    points,
                    events,
                    end: BranchEnd::Stopped,
                },
                raises,
            ));
        }
        problem = raised.problem.clone();
        if problem.is_autonomous() {
            problem = problem.with_frequency_guess(point.orbit.omega())?;
        }
        history = Some(Branch {
            parameter: segment.parameter,
            points: vec![point],
            events: Vec::new(),
            end: BranchEnd::Stopped,
        });
        // The resumed segment starts with the raised point (its history), so it is counted
        // once, at the new H.
    }
}
