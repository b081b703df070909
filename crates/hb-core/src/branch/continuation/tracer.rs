//! The predictor-corrector loop and the machinery it drives: the extended system, Newton with
//! its LU analysed once per branch, the Hill set-up made once per branch, and the buffers.
//!
//! From a point `y_k = (X, [omega], lambda)` with unit tangent `t_k`, the predictor is
//! `y_k + ds t_k`; the corrector is Newton on [`ExtendedBalance`] with the arclength condition
//! `t_k . (y - y_pred) = 0`. The new tangent solves `[F_y; t_k] t = e_lambda`, normalised, its
//! sign following `t_k`.

use crate::branch::continuation::options::ContinuationOptions;
use crate::branch::continuation::predictor::{hermite_guess, interpolated_guess};
use crate::branch::continuation::steps::Steps;
use crate::branch::continuation::{Branch, BranchEnd, BranchPoint, OnPoint};
use crate::branch::floquet::Floquet;

/// The most unknowns for which the branch-point test (`Tracer::bordered_sign`) computes a
/// dense determinant.
pub const BORDERED_SIGN_LIMIT: usize = 600;
use crate::branch::stability::Stability;
use crate::error::{HbError, Stage};
use crate::problem::extended::{Closure, ExtendedBalance};
use crate::problem::packed::PackedLayout;
use crate::problem::HbProblem;
use crate::solver::newton::{Newton, NewtonOptions, NewtonSystem};
use crate::spectral::orbit::Orbit;

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalise(v: &mut [f64]) {
    let n = dot(v, v).sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

/// Two consecutive branch points `(y, t)` with their unit tangents: where an event between
/// them is located.
#[derive(Clone, Copy)]
pub(super) struct Segment<'s> {
    /// The earlier point and its tangent.
    pub start: (&'s [f64], &'s [f64]),
    /// The later point and its tangent.
    pub end: (&'s [f64], &'s [f64]),
}

impl Segment<'_> {
    /// The arclength `t0 . (y1 - y0)` of the later point along the earlier one's tangent.
    pub fn length(&self) -> f64 {
        let ((y0, t0), (y1, _)) = (self.start, self.end);
        t0.iter()
            .zip(y1.iter().zip(y0))
            .map(|(t, (a, b))| t * (a - b))
            .sum()
    }
}

/// The continuation machinery of one branch.
pub(super) struct Tracer<'p, 'a> {
    problem: &'p HbProblem<'a>,
    pub(super) sys: ExtendedBalance<'a>,
    /// Where `X`, `omega` and `lambda` (free parameter 0) lie in `y` and in tangents.
    pub(super) layout: PackedLayout,
    newton: Newton,
    values: Vec<f64>,
    /// The stability set-up, when stability is computed.
    hill: Option<Floquet<'a>>,
    /// The free parameter's index, in the system's order.
    parameter: usize,
    /// The sign of `det [dF/dy; t^T]` at the point of the last [`Tracer::tangent`], read from
    /// its factorisation (the same sign whichever nearby tangent borders it), when the linear
    /// solver gives it.
    tangent_sign: Option<f64>,
}

impl<'p, 'a> Tracer<'p, 'a> {
    /// The machinery for a branch of `start_problem` (the problem at `options.from`).
    pub fn new(
        start_problem: &'p HbProblem<'a>,
        options: &ContinuationOptions,
    ) -> Result<Self, HbError> {
        let sys = ExtendedBalance::new(start_problem, options.parameter)?;
        let newton_opts = NewtonOptions {
            max_iterations: options.max_corrector_iterations,
            chord: options.chord,
            ..start_problem.newton.clone()
        };
        let newton = Newton::for_system(&sys, newton_opts)?;
        let values = vec![0.0; sys.pattern().nnz()];
        // Hysteretic structures have no pointwise Jacobian: no stability.
        let hysteretic = start_problem
            .system()
            .mechanical()
            .is_some_and(|m| m.hysteretic());
        let hill = if options.stability && !hysteretic {
            Some(
                Floquet::new(
                    start_problem.system(),
                    start_problem.basis(),
                    options.stability_method,
                )?
                .with_check(options.check_stability),
            )
        } else {
            None
        };
        Ok(Self {
            problem: start_problem,
            layout: sys.layout(),
            sys,
            newton,
            values,
            hill,
            parameter: options.parameter,
            tangent_sign: None,
        })
    }

    /// `lambda`, the free parameter, in `y` (or its component in a tangent).
    pub fn lambda(&self, y: &[f64]) -> f64 {
        self.layout.parameter(y, 0)
    }

    /// The orbit at `y`, on the problem's shared basis.
    pub fn orbit(&self, y: &[f64]) -> Orbit {
        Orbit::new(
            self.problem.shared_basis().clone(),
            self.layout.coefficients(y).to_vec(),
            self.sys.omega_at(y),
        )
    }

    /// The problem the branch belongs to.
    pub fn problem(&self) -> &'p HbProblem<'a> {
        self.problem
    }

    /// The free parameter's index, in the system's order.
    pub fn parameter_index(&self) -> usize {
        self.parameter
    }

    /// The stability of `orbit` at parameters `p`, when computed; `parity` is the sign of
    /// `det(-dR/dX)` there when known ([`Floquet::stability_with_parity`]).
    pub fn stability_of(
        &mut self,
        orbit: &Orbit,
        p: &[f64],
        parity: Option<f64>,
    ) -> Result<Option<Stability>, HbError> {
        match &mut self.hill {
            Some(hill) => hill.stability_with_parity(orbit, p, parity).map(Some),
            None => Ok(None),
        }
    }

    /// The sign of `det(-dR/dX)` at the point of the last [`Tracer::tangent`], `t` its
    /// tangent, for a forced system in first-order form: with `M` coefficients and
    /// `det [dF/dy; t^T] = det(dR/dX) / t_lambda` (the Schur complement of the bordered matrix
    /// with `dR/dX t_X = -dR/dlambda t_lambda` and `|t| = 1`), it is
    /// `(-1)^M sign(det [dF/dy; t^T]) sign(t_lambda)`. `None` when unknown.
    fn jacobian_parity(&self, t: &[f64]) -> Option<f64> {
        if self.layout.autonomous() || !self.sys.first_order() {
            return None;
        }
        let bordered = self.tangent_sign?;
        let t_lambda = self.lambda(t);
        if t_lambda == 0.0 {
            return None;
        }
        let flips = if self.sys.coefficients() % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        Some(flips * bordered * t_lambda.signum())
    }

    /// The stability at the trial point `y` (between branch points), when computed: a
    /// [`Floquet::probe`], which leaves the branch points' integrations as they were.
    pub fn stability_at(&mut self, y: &[f64]) -> Result<Option<Stability>, HbError> {
        if self.hill.is_none() {
            return Ok(None);
        }
        let orbit = self.orbit(y);
        let p = self.sys.parameters_at(y);
        match &mut self.hill {
            Some(hill) => hill.probe(&orbit, &p).map(Some),
            None => Ok(None),
        }
    }

    /// Restores the stability set-up to its state right after branch point `point` (the last
    /// of an interrupted branch; [`Floquet::resume`]).
    pub fn resume_stability(&mut self, point: &BranchPoint) -> Result<(), HbError> {
        match (&mut self.hill, &point.stability) {
            (Some(hill), Some(done)) => hill.resume(&point.orbit, &point.parameters, done),
            _ => Ok(()),
        }
    }

    /// The branch point at the corrected `y` with unit tangent `t`, which the last
    /// [`Tracer::tangent`] computed (its factorisation's determinant sign is used).
    pub fn point(
        &mut self,
        y: &[f64],
        t: Vec<f64>,
        iterations: usize,
        next_step: f64,
    ) -> Result<BranchPoint, HbError> {
        let orbit = self.orbit(y);
        let parameters = self.sys.parameters_at(y);
        let parity = self.jacobian_parity(&t);
        let stability = self.stability_of(&orbit, &parameters, parity)?;
        Ok(BranchPoint {
            parameter: self.lambda(y),
            orbit,
            parameters,
            stability,
            tangent_parameter: self.lambda(&t),
            iterations,
            tangent: t,
            next_step,
        })
    }

    /// Corrects `y` (in place) with the current closure; returns iterations if converged.
    pub fn correct(&mut self, y: &mut [f64]) -> Option<usize> {
        match self.newton.solve(&mut self.sys, y) {
            Ok(rep) if rep.converged => Some(rep.iterations),
            _ => None,
        }
    }

    /// Corrects `trial` with the arclength closure: from `trial` itself when it is a guess on
    /// the closure's hyperplane (`guessed`), and, should that fail or there be none, from the
    /// closure's predicted point. Returns the iterations if converged (the point in `trial`).
    fn correct_from(&mut self, guessed: bool, trial: &mut [f64]) -> Option<usize> {
        if guessed {
            if let Some(it) = self.correct(trial) {
                return Some(it);
            }
        }
        if let Closure::Arclength { predicted, .. } = &self.sys.closure {
            trial.copy_from_slice(predicted);
        }
        self.correct(trial)
    }

    /// The corrector's Jacobian `[dF/dy; t^T]` at `y`, bordered by `t`, into `self.values`;
    /// the closure Newton corrects with is left as it was.
    fn bordered_jacobian(&mut self, y: &[f64], t: &[f64]) -> Result<(), HbError> {
        self.sys.jacobian_bordered_by(y, t, &mut self.values)
    }

    /// The unit tangent at `y`, oriented along `previous`.
    pub fn tangent(&mut self, y: &[f64], previous: &[f64]) -> Result<Vec<f64>, HbError> {
        self.tangent_sign = None;
        self.bordered_jacobian(y, previous)?;
        let mut z = self.layout.parameter_direction(0, 1.0);
        self.newton.solve_linear(&self.values, &mut z)?;
        self.tangent_sign = self.newton.determinant_sign();
        normalise(&mut z);
        if dot(&z, previous) < 0.0 {
            z.iter_mut().for_each(|v| *v = -*v);
        }
        Ok(z)
    }

    /// The sign of the determinant of the corrector's Jacobian `[dF/dy; t^T]` at `y` with
    /// tangent `t`: the test function of branch points, which changes sign where two branches
    /// cross and not at folds. (Along the branch it is read from each point's tangent solve;
    /// this evaluates it afresh.) `None` when it cannot be told (a system of more than
    /// [`BORDERED_SIGN_LIMIT`] unknowns, a Jacobian that fails, a determinant that is zero or
    /// not finite).
    pub fn bordered_sign(&mut self, y: &[f64], t: &[f64]) -> Option<f64> {
        let size = self.sys.pattern().dim();
        if size > BORDERED_SIGN_LIMIT {
            return None;
        }
        self.bordered_jacobian(y, t).ok()?;
        let dense = self.sys.pattern().to_dense(&self.values);
        let det = faer::Mat::<f64>::from_fn(size, size, |i, j| dense[i * size + j]).determinant();
        (det.is_finite() && det != 0.0).then(|| det.signum())
    }

    /// Closes the corrector by the arclength condition through `y + ds t` normal to `t`
    /// (reusing the closure's vectors when it is one already); returns the predicted point.
    fn set_arclength(&mut self, y: &[f64], t: &[f64], ds: f64) -> &[f64] {
        let fits = matches!(
            &self.sys.closure,
            Closure::Arclength { tangent, predicted }
                if tangent.len() == t.len() && predicted.len() == y.len()
        );
        if !fits {
            self.sys.closure = Closure::Arclength {
                tangent: vec![0.0; t.len()],
                predicted: vec![0.0; y.len()],
            };
        }
        match &mut self.sys.closure {
            Closure::Arclength { tangent, predicted } => {
                tangent.copy_from_slice(t);
                for ((p, a), b) in predicted.iter_mut().zip(y).zip(t) {
                    *p = a + ds * b;
                }
                predicted
            }
            Closure::Fixed(_) => &[],
        }
    }

    /// The point at arclength `sigma` from the start of `segment` (on the hyperplane through
    /// `y0 + sigma t0` normal to `t0`), corrected, with its tangent. Newton starts from the
    /// cubic through the segment's two points ([`interpolated_guess`]) when `sigma` lies
    /// between them, else from `y0 + sigma t0`; should the first fail, from the other.
    pub fn point_at(&mut self, segment: Segment<'_>, sigma: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let (y0, t0) = segment.start;
        let mut y = vec![0.0; y0.len()];
        let predicted = self.set_arclength(y0, t0, sigma);
        let guessed = interpolated_guess(
            segment.start,
            segment.end,
            (sigma, segment.length()),
            predicted,
            &mut y,
        );
        self.correct_from(guessed, &mut y)?;
        let t = self.tangent(&y, t0).ok()?;
        Some((y, t))
    }

    /// Moves the phase condition's reference to the coefficients of `y` (autonomous only).
    pub fn set_phase_reference(&mut self, y: &[f64]) -> Result<(), HbError> {
        if self.layout.autonomous() {
            self.sys.set_phase_reference(self.layout.coefficients(y))?;
        }
        Ok(())
    }

    /// [`Tracer::set_phase_reference`] at a point that Newton found: a point that does not
    /// oscillate means the branch collapsed onto an equilibrium, a numerical failure at
    /// `stage`, not bad input.
    pub fn set_found_phase_reference(&mut self, y: &[f64], stage: &str) -> Result<(), HbError> {
        self.set_phase_reference(y).map_err(|e| match e {
            HbError::InvalidInput(detail) => HbError::numerical(Stage::new(stage), detail),
            other => other,
        })
    }

    /// The packed unknowns of branch point `p`.
    pub fn unknowns(&self, p: &BranchPoint) -> Vec<f64> {
        self.layout
            .pack(p.orbit.coefficients(), p.orbit.omega(), &[p.parameter])
    }

    /// The predictor-corrector loop from the last point of `branch`, with its tangent and
    /// next step.
    pub fn follow(
        &mut self,
        options: &ContinuationOptions,
        steps: Steps,
        mut branch: Branch,
        on_point: &mut OnPoint<'_>,
    ) -> Result<Branch, HbError> {
        let Some(last) = branch.points.last() else {
            return Err(HbError::InvalidInput("a branch without points".into()));
        };
        let mut y = self.unknowns(last);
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
        // The branch-point test function at the last point (unknown at the start).
        let mut sign = None;
        // The point before the last, with its tangent, for the corrector's starting guess.
        let mut before = branch.points.len().checked_sub(2).map(|k| {
            (
                self.unknowns(&branch.points[k]),
                branch.points[k].tangent.clone(),
            )
        });
        let mut trial = vec![0.0; y.len()];
        while branch.points.len() < options.max_points {
            // Predict and correct (from the Hermite guess on the hyperplane, or from the
            // predictor itself), shrinking the step on failure.
            let (y_new, it) = loop {
                let predicted = self.set_arclength(&y, &t, ds);
                let guessed = before.as_ref().is_some_and(|(yb, tb)| {
                    hermite_guess((yb, tb), (&y, &t), ds, predicted, &mut trial)
                });
                if let Some(it) = self.correct_from(guessed, &mut trial) {
                    break (Some(trial.clone()), it);
                }
                ds *= 0.5;
                if ds < steps.min {
                    break (None, 0);
                }
            };
            let Some(mut y_new) = y_new else {
                branch.end = BranchEnd::StepTooSmall(self.lambda(&y));
                return Ok(branch);
            };
            let mut it = it;
            let (lam_old, lam) = (self.lambda(&y), self.lambda(&y_new));
            let passed_end = (lam - options.to) * dir > 0.0;
            let left = lam < lo - margin || lam > hi + margin;
            if passed_end {
                // Land exactly on the end of the interval.
                let s = (options.to - lam_old) / (lam - lam_old);
                let mut yy: Vec<f64> = y.iter().zip(&y_new).map(|(a, b)| a + s * (b - a)).collect();
                self.sys.closure = Closure::Fixed(options.to);
                if let Some(k) = self.correct(&mut yy) {
                    y_new = yy;
                    it = k;
                }
            }
            let t_new = self.tangent(&y_new, &t)?;
            let sign_new = self.tangent_sign;
            self.set_found_phase_reference(&y_new, "the corrected branch point")?;
            ds = steps.after(ds, it);
            let point = self.point(&y_new, t_new.clone(), it, ds)?;
            let k = branch.points.len() - 1;
            if let Some(hopf) = self.hopf_between(&branch.points, &point) {
                // Past the vertex the same cycles come back: the branch ends at the Hopf point.
                branch.end = BranchEnd::Hopf(hopf.parameter);
                branch.events.push(hopf);
                return Ok(branch);
            }
            let signs = (sign, sign_new);
            let found =
                self.events_between(&branch.points[k], k, (&y, &t), (&y_new, &point), signs)?;
            sign = sign_new;
            let keep_going = on_point(&point, &found);
            branch.events.extend(found);
            branch.points.push(point);
            before = Some((
                std::mem::replace(&mut y, y_new),
                std::mem::replace(&mut t, t_new),
            ));
            if !keep_going {
                branch.end = BranchEnd::Stopped;
                return Ok(branch);
            }
            if passed_end || left {
                let through_start = !passed_end && (lam - options.from) * dir < 0.0;
                branch.end = if through_start {
                    BranchEnd::LeftThroughStart
                } else {
                    BranchEnd::ReachedEnd
                };
                return Ok(branch);
            }
        }
        branch.end = BranchEnd::PointBudget;
        Ok(branch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::residual::Balance;
    use crate::model::test_models::SaddleNode;

    #[test]
    fn the_parity_read_from_the_tangent_is_the_determinant_of_minus_dr_dx() {
        // x' = lambda - x^2 through its fold at lambda = 0: det(-dR/dX) changes sign there
        // (the upper branch is stable, the lower one a saddle), and the sign read from each
        // tangent's bordered factorisation must follow the direct determinant on both sides.
        let problem = HbProblem::new(&SaddleNode, 2).unwrap();
        let lambda = problem.parameter_index("lambda").unwrap();
        let mut options = ContinuationOptions::new(lambda, 1.0, -1.0);
        options.stability = false;
        let mut guess = vec![0.0; problem.basis().len()];
        guess[0] = 0.9;
        let branch = crate::branch::continuation::continuation(
            &problem,
            &options,
            Some(&guess),
            &mut |_, _| true,
        )
        .unwrap();
        let mut tracer = Tracer::new(&problem, &options).unwrap();
        let mut balance = Balance::new(&SaddleNode, problem.basis().clone()).unwrap();
        let mut values = vec![0.0; balance.pattern().nnz()];
        let (mut positive, mut negative) = (0, 0);
        for p in &branch.points {
            let y = tracer.unknowns(p);
            let t = tracer.tangent(&y, &p.tangent).unwrap();
            let read = tracer.jacobian_parity(&t).unwrap();
            balance
                .jacobian(
                    p.orbit.coefficients(),
                    p.orbit.omega(),
                    &p.parameters,
                    &mut values,
                )
                .unwrap();
            let m = balance.len();
            let dense = balance.pattern().to_dense(&values);
            let det = faer::Mat::<f64>::from_fn(m, m, |i, j| -dense[i * m + j]).determinant();
            assert_eq!(read, det.signum(), "lambda = {}", p.parameter);
            if det > 0.0 {
                positive += 1;
            } else {
                negative += 1;
            }
        }
        assert!(positive > 0 && negative > 0, "{positive} / {negative}");
    }
}
