//! Pseudo-arclength continuation of periodic solutions in any parameter, with Hill stability
//! at every point and located events (folds, period doubling, Neimark-Sacker, branch points).
//!
//! The method reads in four files: [`options`] (what to follow), [`tracer`] (the
//! predictor-corrector loop), [`steps`] (step control) and [`events`] (detection and location).
//!
//! # Predictor and corrector
//! From a point `y_k = (X, [omega], lambda)` with unit tangent `t_k`, the predictor is
//! `y_k + ds t_k`; the corrector is Newton on the extended system of [`crate::problem::extended`] with
//! the arclength condition `t_k . (y - y_pred) = 0`. Newton starts on that hyperplane from the
//! cubic Hermite extrapolation of the last two points ([`predictor`]; from the predictor itself
//! at a branch's first step or if that fails) and takes chord steps near the root
//! ([`crate::solver::newton`]): the point is the same, found with about one factorisation
//! instead of two. The corrector's Jacobian is the HB Jacobian
//! bordered by `dR/dlambda` (and `dR/domega`, phase row) and `t_k`, factored by the same
//! sparse/dense LU (analysed once per branch). The new tangent solves `[F_y; t_k] t = e_last`,
//! normalised; its sign follows `t_k`, so folds are passed without trouble.
//!
//! # Step control
//! The step grows by 1.5 after a corrector that took at most 3 iterations, shrinks by 0.6
//! after one that took more than 6, halves and retries after a failure, within
//! `[min_step, max_step]`; below `min_step` the branch stops and is kept.
//!
//! # Events
//! A fold is where the tangent's `lambda` component changes sign; a stability change is
//! where the number of multipliers outside the unit circle changes. Each is located on the
//! arclength between the two points (every trial point corrected): a fold as the zero of the
//! tangent's `lambda` component by the secant method, a stability change by bisection on the
//! count and then the secant method on `|mu| - 1` (see [`events`]); each is classified by the multiplier nearest the unit circle at the
//! located point: real positive at a fold (reported as the fold) or elsewhere (branch point),
//! real negative (period doubling), complex (Neimark-Sacker).

pub mod adaptive;
mod collapse;
pub mod events;
pub mod options;
pub mod predictor;
pub mod steps;
pub mod tracer;

use crate::branch::stability::Stability;
use crate::error::HbError;
use crate::problem::solution::HbSolution;
use crate::problem::HbProblem;
use crate::spectral::orbit::Orbit;
use num_complex::Complex64;

pub use adaptive::continuation_resolved;
pub use options::{ContinuationOptions, DEFAULT_MAX_POINTS};
use steps::Steps;
use tracer::Tracer;

/// One point of a branch.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchPoint {
    /// The free parameter's value.
    pub parameter: f64,
    /// The periodic orbit here (coefficients, base frequency, the problem's shared basis).
    pub orbit: Orbit,
    /// The whole parameter vector here, in the system's order (the free one at
    /// [`Self::parameter`]).
    pub parameters: Vec<f64>,
    /// Hill stability, when computed.
    pub stability: Option<Stability>,
    /// The `lambda` component of the unit tangent (changes sign at folds).
    pub tangent_parameter: f64,
    /// Corrector iterations taken.
    pub iterations: usize,
    /// The whole unit tangent `(X, [omega], lambda)` at this point: with [`Self::next_step`],
    /// what [`resume_continuation`] needs to go on from here.
    pub tangent: Vec<f64>,
    /// The arclength step the continuation takes next from this point (after step control).
    pub next_step: f64,
}

/// The kind of an event along a branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// A turning point in the parameter (a multiplier crosses +1 there).
    Fold,
    /// A real multiplier crosses -1.
    PeriodDoubling,
    /// A complex pair of multipliers crosses the unit circle.
    NeimarkSacker,
    /// A real multiplier crosses +1 away from a fold.
    BranchPoint,
    /// An autonomous branch's cycle shrinks onto an equilibrium: the parameter where its
    /// amplitude vanishes, located on the equilibrium (a pair of eigenvalues `+- i omega` of
    /// `df/dx`). The branch ends there ([`BranchEnd::Hopf`]).
    Hopf,
}

impl EventKind {
    /// The name used in JSON and CSV (`fold`, `period_doubling`, `neimark_sacker`,
    /// `branch_point`, `hopf`).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Fold => "fold",
            EventKind::PeriodDoubling => "period_doubling",
            EventKind::NeimarkSacker => "neimark_sacker",
            EventKind::BranchPoint => "branch_point",
            EventKind::Hopf => "hopf",
        }
    }
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// What happens.
    pub kind: EventKind,
    /// The parameter value where it happens.
    pub parameter: f64,
    /// The index of the branch point just before it.
    pub point: usize,
    /// The periodic orbit there.
    pub orbit: Orbit,
    /// The whole parameter vector there, in the system's order.
    pub parameters: Vec<f64>,
    /// The critical multiplier (the one nearest the unit circle at the located point), when
    /// stability is computed: +1 up to the location's accuracy at a fold.
    pub multiplier: Option<Complex64>,
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum BranchEnd {
    /// It reached the end of the interval `to`.
    ReachedEnd,
    /// It turned back and left the interval through its start `from`.
    LeftThroughStart,
    /// Its cycle shrank onto an equilibrium at a Hopf point (the last event), at this
    /// parameter value.
    Hopf(f64),
    /// The point budget ran out.
    PointBudget,
    /// The step fell below its minimum at this parameter value.
    StepTooSmall(f64),
    /// The caller's callback asked to stop.
    Stopped,
}

impl BranchEnd {
    /// Whether the branch ended where it naturally ends ([`BranchEnd::ReachedEnd`],
    /// [`BranchEnd::LeftThroughStart`], [`BranchEnd::Hopf`]), not on a budget, a failure or a
    /// request.
    pub fn is_complete(&self) -> bool {
        matches!(
            self,
            BranchEnd::ReachedEnd | BranchEnd::LeftThroughStart | BranchEnd::Hopf(_)
        )
    }
}

/// A computed branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// The free parameter's index, in the system's order.
    pub parameter: usize,
    /// The points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// The located events, in order.
    pub events: Vec<Event>,
    /// Why it ended.
    pub end: BranchEnd,
}

/// What a continuation callback sees: each new point with the events located between the
/// previous point and it. Returning `false` stops the run (the branch so far is returned).
pub type OnPoint<'c> = dyn FnMut(&BranchPoint, &[Event]) -> bool + 'c;

/// Follows the branch of `problem` in `options.parameter` from `options.from` to
/// `options.to`, starting from the solution at `from` (solved from `start`, or as
/// [`HbProblem::solve`] would). `on_point` sees every point as it is computed, with the
/// events located just before it, and may stop the run by returning `false`; the branch so
/// far is always returned. With a first point already solved, [`continuation_from`] starts
/// from it instead.
///
/// ```
/// use hb_core::test_models::LinearOscillator;
/// use hb_core::{continuation, BranchEnd, ContinuationOptions, HbProblem};
///
/// // x'' + 0.2 x' + x = cos(Omega t) from Omega = 0.5 to 2.5, through its resonance.
/// let problem = HbProblem::new(&LinearOscillator, 3)?;
/// let options = ContinuationOptions::new(problem.parameter_index("Omega")?, 0.5, 2.5);
/// let mut events = 0;
/// let branch = continuation(&problem, &options, None, &mut |point, located| {
///     events += located.len();
///     point.parameter.is_finite() // `false` would stop the run here
/// })?;
/// assert_eq!(branch.end, BranchEnd::ReachedEnd);
/// assert_eq!(events, 0); // a linear oscillator has no fold or bifurcation
/// let last = &branch.points[branch.points.len() - 1];
/// assert!((last.parameter - 2.5).abs() < 1e-12);
/// // Its amplitude there: F / sqrt((1 - Omega^2)^2 + (2 zeta Omega)^2).
/// let (a, b) = last.orbit.harmonic(0, 1).expect("k = 1 is kept");
/// assert!((a.hypot(b) - 1.0 / (5.25f64.powi(2) + 0.25).sqrt()).abs() < 1e-12);
/// # Ok::<(), hb_core::HbError>(())
/// ```
pub fn continuation(
    problem: &HbProblem<'_>,
    options: &ContinuationOptions,
    start: Option<&[f64]>,
    on_point: &mut OnPoint<'_>,
) -> Result<Branch, HbError> {
    Steps::of(options)?;
    let first = problem
        .clone()
        .with_parameter_index(options.parameter, options.from)?
        .solve(start)?;
    continuation_from(problem, &first, options, on_point)
}

/// [`continuation`] from `first`, the solution at `options.from` already solved (e.g. by
/// [`HbProblem::solve`] on `problem` with the parameter set to `from`): it is the branch's
/// first point, not solved again. A `first` that did not converge is
/// [`HbError::NoConvergence`].
///
/// ```
/// use hb_core::test_models::LinearOscillator;
/// use hb_core::{continuation_from, ContinuationOptions, HbProblem};
///
/// let problem = HbProblem::new(&LinearOscillator, 3)?;
/// let omega = problem.parameter_index("Omega")?;
/// let first = problem.clone().with_parameter_index(omega, 0.5)?.solve(None)?;
/// let options = ContinuationOptions::new(omega, 0.5, 2.5);
/// let branch = continuation_from(&problem, &first, &options, &mut |_, _| true)?;
/// assert_eq!(branch.points[0].orbit.coefficients(), first.orbit.coefficients());
/// # Ok::<(), hb_core::HbError>(())
/// ```
pub fn continuation_from(
    problem: &HbProblem<'_>,
    first: &HbSolution,
    options: &ContinuationOptions,
    on_point: &mut OnPoint<'_>,
) -> Result<Branch, HbError> {
    let steps = Steps::of(options)?;
    let start_problem = problem
        .clone()
        .with_parameter_index(options.parameter, options.from)?;
    let name = start_problem.parameter_name(options.parameter)?;
    if !first.converged() {
        return Err(HbError::no_convergence(
            crate::error::Stage::newton("the first point of the branch", first.report.iterations),
            format!(
                "no periodic solution found at {name} = {} to start the branch from ({})",
                crate::error::number(options.from),
                first.report.reason.describe()
            ),
        ));
    }
    let at = first.parameters.get(options.parameter).copied();
    if first.orbit.coefficients().len() != start_problem.basis().len() || at != Some(options.from) {
        return Err(HbError::InvalidInput(format!(
            "the first point of a branch from {name} = {} must be a solution of the problem \
             there (it has {} coefficients at {name} = {}, the problem {})",
            options.from,
            first.orbit.coefficients().len(),
            at.unwrap_or(f64::NAN),
            start_problem.basis().len()
        )));
    }
    let mut tr = Tracer::new(&start_problem, options)?;
    let y = tr.layout.pack(
        first.orbit.coefficients(),
        first.orbit.omega(),
        &[options.from],
    );
    tr.set_found_phase_reference(&y, "the first point of the branch")?;
    let towards = tr
        .layout
        .parameter_direction(0, (options.to - options.from).signum());
    let t = tr.tangent(&y, &towards)?;
    let p0 = tr.point(&y, t, first.report.iterations, steps.step)?;
    let mut branch = Branch {
        parameter: options.parameter,
        points: Vec::new(),
        events: Vec::new(),
        end: BranchEnd::PointBudget,
    };
    let keep_going = on_point(&p0, &[]);
    branch.points.push(p0);
    if !keep_going {
        branch.end = BranchEnd::Stopped;
        return Ok(branch);
    }
    tr.follow(options, steps, branch, on_point)
}

/// Goes on with a branch that an earlier run of [`continuation`] with the same `problem` and
/// `options` computed up to some point and stopped (interrupted, or asked to stop): from its
/// last point, with that point's tangent and next step, exactly as the uninterrupted run
/// would have gone on. The points and events of `history` are kept in front of the new ones;
/// a history that already reached the end of its interval is returned as it is.
///
/// ```
/// use hb_core::test_models::LinearOscillator;
/// use hb_core::{continuation, resume_continuation, BranchEnd, ContinuationOptions, HbProblem};
///
/// let problem = HbProblem::new(&LinearOscillator, 3)?;
/// let options = ContinuationOptions::new(problem.parameter_index("Omega")?, 0.5, 2.5);
/// // A run stopped at its first point (as an interrupted one would be)...
/// let part = continuation(&problem, &options, None, &mut |_, _| false)?;
/// assert_eq!((part.end.clone(), part.points.len()), (BranchEnd::Stopped, 1));
/// // ...goes on from its last point to the end of the interval, as the whole run would.
/// let whole = resume_continuation(&problem, &options, part, &mut |_, _| true)?;
/// let direct = continuation(&problem, &options, None, &mut |_, _| true)?;
/// assert_eq!(whole.end, BranchEnd::ReachedEnd);
/// assert_eq!(whole.points, direct.points);
/// # Ok::<(), hb_core::HbError>(())
/// ```
pub fn resume_continuation(
    problem: &HbProblem<'_>,
    options: &ContinuationOptions,
    history: Branch,
    on_point: &mut OnPoint<'_>,
) -> Result<Branch, HbError> {
    let steps = Steps::of(options)?;
    if history.end == BranchEnd::ReachedEnd {
        return Ok(history);
    }
    if history.parameter != options.parameter {
        return Err(HbError::InvalidInput(format!(
            "cannot resume a branch in `{}` as a branch in `{}`",
            problem.parameter_name(history.parameter)?,
            problem.parameter_name(options.parameter)?
        )));
    }
    let start_problem = problem
        .clone()
        .with_parameter_index(options.parameter, options.from)?;
    let mut tr = Tracer::new(&start_problem, options)?;
    let (m, n) = (tr.layout.coefficient_count(), tr.layout.len());
    let Some(last) = history.points.last() else {
        return Err(HbError::InvalidInput(
            "cannot resume a branch without points".into(),
        ));
    };
    let coefficients = last.orbit.coefficients();
    if coefficients.len() != m || last.tangent.len() != n {
        return Err(HbError::InvalidInput(format!(
            "cannot resume: the last point has {} coefficients and a tangent of {} entries, \
             the problem has {m} coefficients and {n} unknowns",
            coefficients.len(),
            last.tangent.len()
        )));
    }
    let finite = coefficients
        .iter()
        .chain(&last.tangent)
        .all(|v| v.is_finite())
        && last.parameter.is_finite()
        && last.orbit.omega().is_finite();
    if !(finite && last.next_step > 0.0 && last.next_step.is_finite()) {
        return Err(HbError::InvalidInput(
            "cannot resume: the last point has non-finite values or no valid next step".into(),
        ));
    }
    let y = tr.unknowns(last);
    tr.set_phase_reference(&y)?;
    tr.resume_stability(last)?;
    tr.follow(options, steps, history, on_point)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_models::SaddleNode;

    fn options(problem: &HbProblem<'_>) -> ContinuationOptions {
        let lambda = problem.parameter_index("lambda").unwrap();
        ContinuationOptions::new(lambda, 1.0, -1.0)
    }

    fn start(problem: &HbProblem<'_>) -> Vec<f64> {
        let mut guess = vec![0.0; problem.basis().len()];
        guess[0] = 0.9;
        guess
    }

    #[test]
    fn the_fold_of_a_saddle_node_is_located_where_the_formula_puts_it() {
        let problem = HbProblem::new(&SaddleNode, 1).unwrap();
        let opts = options(&problem);
        let branch =
            continuation(&problem, &opts, Some(&start(&problem)), &mut |_, _| true).unwrap();
        // The branch turns at the fold (lambda = 0) and comes back to lambda = 1 on the
        // unstable side: it leaves through `from`, never reaching `to = -1`.
        assert_eq!(branch.end, BranchEnd::LeftThroughStart);
        assert!(branch.end.is_complete());
        assert_eq!(branch.parameter, opts.parameter);
        // One event: the fold, which also explains the stability change.
        assert_eq!(branch.events.len(), 1, "{:?}", branch.events);
        let fold = &branch.events[0];
        assert_eq!(fold.kind, EventKind::Fold);
        assert!(
            fold.parameter.abs() < 1e-9,
            "fold at lambda = {}",
            fold.parameter
        );
        assert!(
            fold.orbit.mean(0).abs() < 1e-4,
            "x = {}",
            fold.orbit.mean(0)
        );
        assert_eq!(fold.parameters[opts.parameter], fold.parameter);
        let mu = fold.multiplier.unwrap();
        assert!((mu - 1.0).norm() < 1e-6, "multiplier {mu}");
        // Every point is an equilibrium x^2 = lambda, stable exactly on the upper half.
        for p in &branch.points {
            let x = p.orbit.mean(0);
            assert!(
                (x * x - p.parameter).abs() < 1e-10,
                "x = {x} at {}",
                p.parameter
            );
            assert_eq!(p.parameters[opts.parameter], p.parameter);
            let stable = p.stability.as_ref().unwrap().stable;
            if x.abs() > 1e-3 {
                assert_eq!(stable, x > 0.0, "x = {x}");
            }
        }
        // Points share the problem's basis instead of each holding a copy.
        assert!(branch
            .points
            .iter()
            .all(|p| std::sync::Arc::ptr_eq(p.orbit.shared_basis(), problem.shared_basis())));
    }

    #[test]
    fn a_branch_from_a_solved_first_point_does_not_solve_it_again() {
        let problem = HbProblem::new(&SaddleNode, 1).unwrap();
        let opts = options(&problem);
        let first = problem.solve(Some(&start(&problem))).unwrap();
        let from = continuation_from(&problem, &first, &opts, &mut |_, _| true).unwrap();
        assert_eq!(from.points[0].orbit, first.orbit);
        assert_eq!(from.points[0].iterations, first.report.iterations);
        let solved =
            continuation(&problem, &opts, Some(&start(&problem)), &mut |_, _| true).unwrap();
        assert_eq!(from, solved);
        // A first point at another parameter value is refused.
        let elsewhere = problem
            .clone()
            .with_parameter("lambda", 0.5)
            .unwrap()
            .solve(None)
            .unwrap();
        assert!(continuation_from(&problem, &elsewhere, &opts, &mut |_, _| true).is_err());
    }

    #[test]
    fn a_resumed_branch_is_the_uninterrupted_one() {
        let problem = HbProblem::new(&SaddleNode, 1).unwrap();
        let opts = options(&problem);
        let guess = start(&problem);
        let whole = continuation(&problem, &opts, Some(&guess), &mut |_, _| true).unwrap();
        // Stopped after 5 points, and again just past the fold, then to the end.
        let (n, fold_after) = (whole.points.len(), whole.events[0].point);
        let past_fold = fold_after + 2;
        assert!(
            fold_after > 5 && past_fold < n,
            "{n} points, fold after {fold_after}"
        );
        let mut count = 0;
        let mut part = continuation(&problem, &opts, Some(&guess), &mut |_, _| {
            count += 1;
            count < 5
        })
        .unwrap();
        assert_eq!(part.end, BranchEnd::Stopped);
        assert_eq!(part.points.len(), 5);
        let mut count = part.points.len();
        part = resume_continuation(&problem, &opts, part, &mut |_, _| {
            count += 1;
            count < past_fold
        })
        .unwrap();
        assert_eq!(part.points.len(), past_fold);
        let resumed = resume_continuation(&problem, &opts, part, &mut |_, _| true).unwrap();
        assert_eq!(resumed, whole);
        // A stopped branch in one parameter is not resumed as a branch in another.
        let stopped = Branch {
            end: BranchEnd::Stopped,
            ..resumed
        };
        let other = ContinuationOptions::new(1, 1.0, 2.0);
        assert!(resume_continuation(&problem, &other, stopped, &mut |_, _| true).is_err());
    }
}
