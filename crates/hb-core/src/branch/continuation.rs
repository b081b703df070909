//! Pseudo-arclength continuation of periodic solutions in any parameter, with Hill stability
//! at every point and located events (folds, period doubling, Neimark-Sacker, branch points).
//!
//! # Predictor and corrector
//! From a point `y_k = (X, [omega], lambda)` with unit tangent `t_k`, the predictor is
//! `y_k + ds t_k`; the corrector is Newton on the extended system of [`crate::problem::extended`] with
//! the arclength condition `t_k . (y - y_pred) = 0`, whose Jacobian is the HB Jacobian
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
//! where the number of multipliers outside the unit circle changes. Each is located by
//! bisection on the arclength between the two points (every trial point corrected), to
//! `1e-10` in arclength, and classified by the multiplier nearest the unit circle at the
//! located point: real positive at a fold (reported as the fold) or elsewhere (branch point),
//! real negative (period doubling), complex (Neimark-Sacker).

use num_complex::Complex64;

use crate::branch::stability::{hill_stability, Stability};
use crate::error::HbError;
use crate::problem::extended::{Closure, ExtendedBalance};
use crate::problem::HbProblem;
use crate::solver::newton::{Newton, NewtonOptions, NewtonSystem};
use crate::spectral::orbit::Orbit;

/// Options of a continuation run. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuationOptions {
    /// The free parameter.
    pub parameter: String,
    /// Where the branch starts.
    pub from: f64,
    /// Where it ends.
    pub to: f64,
    /// The initial arclength step. Default `|to - from| / 100`.
    pub step: Option<f64>,
    /// The smallest step before giving up. Default `1e-6 * step`.
    pub min_step: Option<f64>,
    /// The largest step. Default `10 * step`.
    pub max_step: Option<f64>,
    /// The point budget. Default 5000.
    pub max_points: usize,
    /// Whether to compute stability (and stability events) at every point. Default `true`.
    pub stability: bool,
    /// The corrector's iteration cap. Default 12.
    pub max_corrector_iterations: usize,
}

impl ContinuationOptions {
    /// Options for a branch in `parameter` from `from` to `to`, defaults elsewhere.
    pub fn new(parameter: &str, from: f64, to: f64) -> Self {
        Self {
            parameter: parameter.to_string(),
            from,
            to,
            step: None,
            min_step: None,
            max_step: None,
            max_points: 5000,
            stability: true,
            max_corrector_iterations: 12,
        }
    }
}

/// One point of a branch.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The base angular frequency.
    pub omega: f64,
    /// The HB coefficients.
    pub coefficients: Vec<f64>,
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
}

impl EventKind {
    /// The name used in JSON and CSV (`fold`, `period_doubling`, `neimark_sacker`, `branch_point`).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Fold => "fold",
            EventKind::PeriodDoubling => "period_doubling",
            EventKind::NeimarkSacker => "neimark_sacker",
            EventKind::BranchPoint => "branch_point",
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
    /// The base frequency there.
    pub omega: f64,
    /// The HB coefficients there.
    pub coefficients: Vec<f64>,
    /// The critical multiplier (the one nearest the unit circle at the located point), when
    /// stability is computed: +1 up to the location's accuracy at a fold.
    pub multiplier: Option<Complex64>,
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum BranchEnd {
    /// It reached the end of the interval (or left it).
    ReachedEnd,
    /// The point budget ran out.
    PointBudget,
    /// The step fell below its minimum at this parameter value.
    StepTooSmall(f64),
    /// The caller's callback asked to stop.
    Stopped,
}

/// A computed branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// The free parameter's name.
    pub parameter: String,
    /// The points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// The located events, in order.
    pub events: Vec<Event>,
    /// Why it ended.
    pub end: BranchEnd,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalise(v: &mut [f64]) {
    let n = dot(v, v).sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

/// A side test for bisection: which side of an event a corrected point `(y, t)` lies on.
type SideTest<'s, 'p, 'a> = &'s dyn Fn(&mut Tracer<'p, 'a>, &[f64], &[f64]) -> Option<bool>;

/// The continuation machinery: the extended system, Newton and buffers.
struct Tracer<'p, 'a> {
    problem: &'p HbProblem<'a>,
    sys: ExtendedBalance<'a>,
    newton: Newton,
    values: Vec<f64>,
    stability: bool,
}

impl<'p, 'a> Tracer<'p, 'a> {
    /// The machinery for a branch of `start_problem` (the problem at `options.from`).
    fn new(
        start_problem: &'p HbProblem<'a>,
        options: &ContinuationOptions,
    ) -> Result<Self, HbError> {
        let sys = ExtendedBalance::new(start_problem, &options.parameter)?;
        let newton_opts = NewtonOptions {
            max_iterations: options.max_corrector_iterations,
            ..start_problem.newton.clone()
        };
        let newton = Newton::new(sys.pattern(), newton_opts)?;
        let values = vec![0.0; sys.pattern().nnz()];
        Ok(Self {
            problem: start_problem,
            sys,
            newton,
            values,
            stability: options.stability,
        })
    }

    /// The branch point at the corrected `y` with unit tangent `t`.
    fn point(
        &self,
        y: &[f64],
        t: Vec<f64>,
        iterations: usize,
        next_step: f64,
    ) -> Result<BranchPoint, HbError> {
        let m = self.sys.coefficients();
        Ok(BranchPoint {
            parameter: y[y.len() - 1],
            omega: self.sys.omega_at(y),
            coefficients: y[..m].to_vec(),
            stability: self.stability_at(y)?,
            tangent_parameter: t[t.len() - 1],
            iterations,
            tangent: t,
            next_step,
        })
    }

    /// The events between the branch point `prev` (index `k`, at `y` with tangent `t`) and
    /// the next one, `point` at `y_new`: a fold where the tangent's `lambda` component
    /// changes sign, a stability event where the unstable count changes, each located by
    /// bisection on the arclength.
    fn events_between(
        &mut self,
        prev: &BranchPoint,
        k: usize,
        y: &[f64],
        t: &[f64],
        y_new: &[f64],
        point: &BranchPoint,
    ) -> Result<Vec<Event>, HbError> {
        let m = self.sys.coefficients();
        let n = y.len();
        let mut events = Vec::new();
        let step: Vec<f64> = y_new.iter().zip(y).map(|(a, b)| a - b).collect();
        let sigma_b = dot(t, &step);
        let mut fold_here = false;
        // The stability at the located fold, to tell whether the fold alone explains a
        // change of the unstable count in this step.
        let mut at_fold: Option<Stability> = None;
        if prev.tangent_parameter * point.tangent_parameter < 0.0 {
            let side_a = prev.tangent_parameter > 0.0;
            if let Some((yf, _)) = self.locate(y, t, sigma_b, side_a, &|_, _, tt| {
                Some(tt[tt.len() - 1] > 0.0)
            }) {
                // The multiplier nearest the unit circle there, computed (not assumed) when
                // stability is on: +1 up to the location's accuracy.
                at_fold = self.stability_at(&yf).ok().flatten();
                let multiplier = at_fold.as_ref().and_then(critical);
                events.push(Event {
                    kind: EventKind::Fold,
                    parameter: yf[n - 1],
                    point: k,
                    omega: self.sys.omega_at(&yf),
                    coefficients: yf[..m].to_vec(),
                    multiplier,
                });
                fold_here = true;
            }
        }
        if let (Some(sa), Some(sb)) = (&prev.stability, &point.stability) {
            // A fold moves one real multiplier through +1: when the count changes by one and
            // the fold's own multiplier is that real one, with the other multipliers counted
            // as on the stable side of the change, the fold is the stability change, and the
            // bisection (one Hill eigenproblem per trial) would only find it again.
            let fold_explains = at_fold.as_ref().is_some_and(|st| {
                let real_one = critical(st)
                    .is_some_and(|mu| mu.re > 0.0 && mu.im.abs() <= 1e-6 * (1.0 + mu.norm()));
                real_one
                    && sa.unstable.abs_diff(sb.unstable) == 1
                    && st.unstable == sa.unstable.min(sb.unstable)
            });
            if sa.unstable != sb.unstable && !fold_explains {
                let count_a = sa.unstable;
                let located = self.locate(y, t, sigma_b, true, &|tr, yy, _| {
                    tr.stability_at(yy)
                        .ok()
                        .flatten()
                        .map(|s| s.unstable == count_a)
                });
                if let Some((ye, _)) = located {
                    let st = self.stability_at(&ye)?;
                    let mu = st.as_ref().and_then(critical);
                    let kind = match mu {
                        Some(mu) if mu.im.abs() > 1e-6 * (1.0 + mu.norm()) => {
                            EventKind::NeimarkSacker
                        }
                        Some(mu) if mu.re < 0.0 => EventKind::PeriodDoubling,
                        _ if fold_here => EventKind::Fold,
                        _ => EventKind::BranchPoint,
                    };
                    if kind != EventKind::Fold {
                        events.push(Event {
                            kind,
                            parameter: ye[n - 1],
                            point: k,
                            omega: self.sys.omega_at(&ye),
                            coefficients: ye[..m].to_vec(),
                            multiplier: mu,
                        });
                    }
                }
            }
        }
        Ok(events)
    }

    fn orbit(&self, y: &[f64]) -> Orbit {
        let m = self.sys.coefficients();
        Orbit::new(
            self.problem.basis().clone(),
            y[..m].to_vec(),
            self.sys.omega_at(y),
        )
    }

    fn stability_at(&self, y: &[f64]) -> Result<Option<Stability>, HbError> {
        if !self.stability {
            return Ok(None);
        }
        let p = self.sys.parameters_at(y);
        hill_stability(self.problem.system(), &self.orbit(y), &p).map(Some)
    }

    /// Corrects `y` (in place) with the current closure; returns iterations if converged.
    fn correct(&mut self, y: &mut [f64]) -> Option<usize> {
        match self.newton.solve(&mut self.sys, y) {
            Ok(rep) if rep.converged => Some(rep.iterations),
            _ => None,
        }
    }

    /// The unit tangent at `y`, oriented along `previous`.
    fn tangent(&mut self, y: &[f64], previous: &[f64]) -> Result<Vec<f64>, HbError> {
        let saved = std::mem::replace(
            &mut self.sys.closure,
            Closure::Arclength {
                tangent: previous.to_vec(),
                predicted: y.to_vec(),
            },
        );
        let res = self.sys.jacobian(y, &mut self.values);
        self.sys.closure = saved;
        res?;
        let n = y.len();
        let mut z = vec![0.0; n];
        z[n - 1] = 1.0;
        self.newton.solve_linear(&self.values, &mut z)?;
        normalise(&mut z);
        if dot(&z, previous) < 0.0 {
            z.iter_mut().for_each(|v| *v = -*v);
        }
        Ok(z)
    }

    /// The point at arclength `sigma` from `(y0, t0)`, corrected, with its tangent.
    fn point_at(&mut self, y0: &[f64], t0: &[f64], sigma: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let predicted: Vec<f64> = y0.iter().zip(t0).map(|(a, t)| a + sigma * t).collect();
        self.sys.closure = Closure::Arclength {
            tangent: t0.to_vec(),
            predicted: predicted.clone(),
        };
        let mut y = predicted;
        self.correct(&mut y)?;
        let t = self.tangent(&y, t0).ok()?;
        Some((y, t))
    }

    /// Bisection on `sigma` in `[0, sigma_b]` for a change of `test` (`test(0)` is `side_a`).
    fn locate(
        &mut self,
        y0: &[f64],
        t0: &[f64],
        sigma_b: f64,
        side_a: bool,
        test: SideTest<'_, 'p, 'a>,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let (mut lo, mut hi) = (0.0, sigma_b);
        let mut best = None;
        for _ in 0..60 {
            if (hi - lo).abs() <= 1e-10 * (1.0 + sigma_b.abs()) {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let (y, t) = self.point_at(y0, t0, mid)?;
            let side = test(self, &y, &t)?;
            if side == side_a {
                lo = mid;
            } else {
                hi = mid;
            }
            best = Some((y, t));
        }
        best.or_else(|| self.point_at(y0, t0, 0.5 * (lo + hi)))
    }
}

/// The multiplier nearest the unit circle (excluding the trivial one).
fn critical(st: &Stability) -> Option<Complex64> {
    st.multipliers
        .iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != st.trivial)
        .min_by(|a, b| {
            (a.1.norm() - 1.0)
                .abs()
                .total_cmp(&(b.1.norm() - 1.0).abs())
        })
        .map(|(_, m)| *m)
}

/// The three step sizes of a run, checked.
#[derive(Clone, Copy, Debug)]
struct Steps {
    step: f64,
    min: f64,
    max: f64,
}

impl Steps {
    fn of(options: &ContinuationOptions) -> Result<Self, HbError> {
        let span = options.to - options.from;
        if !(span.is_finite() && span != 0.0 && options.from.is_finite()) {
            return Err(HbError::InvalidInput(format!(
                "continuation interval [{}, {}] is empty or not finite",
                options.from, options.to
            )));
        }
        let step = options.step.unwrap_or(span.abs() / 100.0).abs();
        let min = options.min_step.unwrap_or(1e-6 * step).abs();
        let max = options.max_step.unwrap_or(10.0 * step).abs().max(step);
        if !(step > 0.0 && step.is_finite() && min > 0.0 && min <= step) {
            return Err(HbError::InvalidInput(format!(
                "continuation steps must satisfy 0 < min_step <= step <= max_step (got {min}, {step}, {max})"
            )));
        }
        Ok(Self { step, min, max })
    }

    /// The step after a corrector that took `iterations` (grow after an easy one, shrink
    /// after a hard one).
    fn after(self, ds: f64, iterations: usize) -> f64 {
        if iterations <= 3 {
            (ds * 1.5).min(self.max)
        } else if iterations > 6 {
            (ds * 0.6).max(self.min)
        } else {
            ds
        }
    }
}

/// What a continuation callback sees: each new point with the events located between the
/// previous point and it. Returning `false` stops the run (the branch so far is returned).
pub type OnPoint<'c> = dyn FnMut(&BranchPoint, &[Event]) -> bool + 'c;

/// Follows the branch of `problem` in `options.parameter` from `options.from` to
/// `options.to`, starting from the solution at `from` (solved from `start`, or as
/// [`HbProblem::solve`] would). `on_point` sees every point as it is computed, with the
/// events located just before it, and may stop the run by returning `false`; the branch so
/// far is always returned.
///
/// ```
/// # use hb_core::{continuation, ContinuationOptions, Dynamics, HbProblem};
/// # fn demo(duffing: &dyn Dynamics) -> Result<(), hb_core::HbError> {
/// let problem = HbProblem::new(duffing, 7)?;
/// let options = ContinuationOptions::new("Omega", 0.5, 2.5);
/// let branch = continuation(&problem, &options, None, &mut |point, events| {
///     for e in events {
///         println!("{} at Omega = {}", e.kind.name(), e.parameter);
///     }
///     point.parameter.is_finite() // `false` would stop the run here
/// })?;
/// println!("{} points, ended by {:?}", branch.points.len(), branch.end);
/// # Ok(()) }
/// ```
pub fn continuation(
    problem: &HbProblem<'_>,
    options: &ContinuationOptions,
    start: Option<&[f64]>,
    on_point: &mut OnPoint<'_>,
) -> Result<Branch, HbError> {
    let steps = Steps::of(options)?;
    let start_problem = problem
        .clone()
        .with_parameter(&options.parameter, options.from)?;
    let first = start_problem.solve(start)?;
    if !first.converged() {
        return Err(HbError::no_convergence(
            crate::error::Stage::newton("the first point of the branch", first.report.iterations),
            format!(
                "no periodic solution found at {} = {} to start the branch from ({})",
                options.parameter,
                options.from,
                first.report.reason.describe()
            ),
        ));
    }
    let mut tr = Tracer::new(&start_problem, options)?;
    let mut y: Vec<f64> = first.orbit.coefficients().to_vec();
    if tr.sys.autonomous() {
        y.push(first.orbit.omega());
        tr.sys.set_phase_reference(first.orbit.coefficients())?;
    }
    y.push(options.from);
    let n = y.len();
    let mut e_lambda = vec![0.0; n];
    e_lambda[n - 1] = (options.to - options.from).signum();
    let t = tr.tangent(&y, &e_lambda)?;
    let p0 = tr.point(&y, t, first.report.iterations, steps.step)?;
    let mut branch = Branch {
        parameter: options.parameter.clone(),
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
    follow(&mut tr, options, steps, branch, on_point)
}

/// Goes on with a branch that an earlier run of [`continuation`] with the same `problem` and
/// `options` computed up to some point and stopped (interrupted, or asked to stop): from its
/// last point, with that point's tangent and next step, exactly as the uninterrupted run
/// would have gone on. The points and events of `history` are kept in front of the new ones;
/// a history that already reached the end of its interval is returned as it is.
///
/// ```
/// # use hb_core::{continuation, resume_continuation, ContinuationOptions, Dynamics, HbProblem};
/// # fn demo(duffing: &dyn Dynamics) -> Result<(), hb_core::HbError> {
/// let problem = HbProblem::new(duffing, 7)?;
/// let options = ContinuationOptions::new("Omega", 0.5, 2.5);
/// // A run stopped at its first point (as an interrupted one would be)...
/// let part = continuation(&problem, &options, None, &mut |_, _| false)?;
/// // ...goes on from its last point to the end of the interval.
/// let whole = resume_continuation(&problem, &options, part, &mut |_, _| true)?;
/// # Ok(()) }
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
            history.parameter, options.parameter
        )));
    }
    let start_problem = problem
        .clone()
        .with_parameter(&options.parameter, options.from)?;
    let mut tr = Tracer::new(&start_problem, options)?;
    let m = tr.sys.coefficients();
    let autonomous = tr.sys.autonomous();
    let n = m + usize::from(autonomous) + 1;
    let Some(last) = history.points.last() else {
        return Err(HbError::InvalidInput(
            "cannot resume a branch without points".into(),
        ));
    };
    if last.coefficients.len() != m || last.tangent.len() != n {
        return Err(HbError::InvalidInput(format!(
            "cannot resume: the last point has {} coefficients and a tangent of {} entries, \
             the problem has {m} coefficients and {n} unknowns",
            last.coefficients.len(),
            last.tangent.len()
        )));
    }
    let finite = last
        .coefficients
        .iter()
        .chain(&last.tangent)
        .all(|v| v.is_finite())
        && last.parameter.is_finite()
        && last.omega.is_finite();
    if !(finite && last.next_step > 0.0 && last.next_step.is_finite()) {
        return Err(HbError::InvalidInput(
            "cannot resume: the last point has non-finite values or no valid next step".into(),
        ));
    }
    if autonomous {
        tr.sys.set_phase_reference(&last.coefficients)?;
    }
    follow(&mut tr, options, steps, history, on_point)
}

/// The predictor-corrector loop from the last point of `branch`, with its tangent and next
/// step.
fn follow(
    tr: &mut Tracer<'_, '_>,
    options: &ContinuationOptions,
    steps: Steps,
    mut branch: Branch,
    on_point: &mut OnPoint<'_>,
) -> Result<Branch, HbError> {
    let Some(last) = branch.points.last() else {
        return Err(HbError::InvalidInput("a branch without points".into()));
    };
    let m = tr.sys.coefficients();
    let mut y = last.coefficients.clone();
    if tr.sys.autonomous() {
        y.push(last.omega);
    }
    y.push(last.parameter);
    let n = y.len();
    let mut t = last.tangent.clone();
    let mut ds = last.next_step;
    let span = options.to - options.from;
    let dir = span.signum();
    let (lo, hi) = if dir > 0.0 {
        (options.from, options.to)
    } else {
        (options.to, options.from)
    };
    let margin = 1e-9 * (1.0 + span.abs());
    while branch.points.len() < options.max_points {
        // Predict and correct, shrinking the step on failure.
        let (y_new, it) = loop {
            let predicted: Vec<f64> = y.iter().zip(&t).map(|(a, b)| a + ds * b).collect();
            tr.sys.closure = Closure::Arclength {
                tangent: t.clone(),
                predicted: predicted.clone(),
            };
            let mut trial = predicted;
            if let Some(it) = tr.correct(&mut trial) {
                break (Some(trial), it);
            }
            ds *= 0.5;
            if ds < steps.min {
                break (None, 0);
            }
        };
        let Some(mut y_new) = y_new else {
            branch.end = BranchEnd::StepTooSmall(y[n - 1]);
            return Ok(branch);
        };
        let mut it = it;
        let lam = y_new[n - 1];
        let passed_end = (lam - options.to) * dir > 0.0;
        let left = lam < lo - margin || lam > hi + margin;
        if passed_end {
            // Land exactly on the end of the interval.
            let s = (options.to - y[n - 1]) / (lam - y[n - 1]);
            let mut yy: Vec<f64> = y.iter().zip(&y_new).map(|(a, b)| a + s * (b - a)).collect();
            tr.sys.closure = Closure::Fixed(options.to);
            if let Some(k) = tr.correct(&mut yy) {
                y_new = yy;
                it = k;
            }
        }
        let t_new = tr.tangent(&y_new, &t)?;
        if tr.sys.autonomous() {
            tr.sys.set_phase_reference(&y_new[..m])?;
        }
        ds = steps.after(ds, it);
        let point = tr.point(&y_new, t_new.clone(), it, ds)?;
        let k = branch.points.len() - 1;
        let found = tr.events_between(&branch.points[k], k, &y, &t, &y_new, &point)?;
        let keep_going = on_point(&point, &found);
        branch.events.extend(found);
        branch.points.push(point);
        y = y_new;
        t = t_new;
        if !keep_going {
            branch.end = BranchEnd::Stopped;
            return Ok(branch);
        }
        if passed_end || left {
            branch.end = BranchEnd::ReachedEnd;
            return Ok(branch);
        }
    }
    branch.end = BranchEnd::PointBudget;
    Ok(branch)
}
