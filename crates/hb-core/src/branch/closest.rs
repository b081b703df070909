//! `HbProblem::closest_reachable`: where a goal that Newton did not reach comes closest, by
//! following the forward problem across a range.
//!
//! The branch is followed by continuation (which passes folds) without stability. Then:
//!
//! - when the output crosses the goal between two points (or at a located fold), the goal is
//!   reachable after all: the inverse problem is solved again from the point next to the
//!   crossing, and its solution is returned with the closest value (the goal itself);
//! - otherwise the closest point is refined: at a fold (the output's extremum where the
//!   parameter turns) the fold located by the continuation is a candidate itself; between
//!   two points where the parameter is monotone, a golden-section search on the parameter
//!   (forward solves seeded from the nearest point) locates the extremum of the output to
//!   `1e-10` of the parameter interval.

use crate::branch::continuation::{continuation, BranchPoint, ContinuationOptions};
use crate::branch::target::TargetSolution;
use crate::error::{HbError, Stage};
use crate::model::output::Output;
use crate::problem::HbProblem;

/// Where an unreachable goal comes closest.
#[derive(Clone, Debug)]
pub struct Closest {
    /// The free parameter's value there.
    pub parameter: f64,
    /// The output's value there.
    pub value: f64,
    /// The range of the output seen along the branch (min, max).
    pub seen: (f64, f64),
    /// When the output crosses the goal along the branch: the inverse problem solved from
    /// the crossing (the goal was reachable, from a better start).
    pub reached: Option<TargetSolution>,
}

/// Golden-section steps of the refinement: `0.618^60` of the bracket is below `1e-12` of it.
const GOLDEN_STEPS: usize = 60;

impl HbProblem<'_> {
    /// Follows the forward problem in the parameter `free` (its index) across `range` (by
    /// continuation, which passes folds) and returns where `output` comes closest to `goal`
    /// (the module documentation says how it is refined): what to report when
    /// [`HbProblem::solve_target`] cannot reach the goal.
    pub fn closest_reachable(
        &self,
        free: usize,
        output: &Output,
        goal: f64,
        range: (f64, f64),
    ) -> Result<Closest, HbError> {
        let name = self.parameter_name(free)?.to_string();
        let mut opts = ContinuationOptions::new(free, range.0, range.1);
        opts.stability = false;
        let branch = continuation(self, &opts, None, &mut |_, _| true)?;
        let value = |pt: &BranchPoint| output.eval(self.system(), &pt.orbit, &pt.parameters);
        let values: Vec<f64> = branch.points.iter().map(value).collect();
        let mut seen = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in values.iter().filter(|v| v.is_finite()) {
            seen = (seen.0.min(v), seen.1.max(v));
        }
        // A crossing: solve the inverse problem from the point next to it.
        for (j, w) in values.windows(2).enumerate() {
            // (NaN values cross nothing.)
            let crossed = (w[0] - goal) * (w[1] - goal) <= 0.0;
            if !crossed {
                continue;
            }
            let near = if (w[0] - goal).abs() <= (w[1] - goal).abs() {
                j
            } else {
                j + 1
            };
            let pt = &branch.points[near];
            if let Ok(t) = self.target_from(pt, free, output, goal) {
                if t.converged() {
                    let reached = t.goals.first().map_or(goal, |g| g.2);
                    let parameter = t.free.first().map_or(pt.parameter, |f| f.1);
                    return Ok(Closest {
                        parameter,
                        value: reached,
                        seen,
                        reached: Some(t),
                    });
                }
            }
        }
        // The nearest point, then a fold located near it, then the refinement around it.
        let best = values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .min_by(|a, b| (a.1 - goal).abs().total_cmp(&(b.1 - goal).abs()))
            .map(|(i, _)| i)
            .ok_or_else(|| {
                HbError::numerical(
                    Stage::new("the search for the closest reachable value"),
                    format!(
                        "no periodic solution along {name} in [{}, {}]",
                        range.0, range.1
                    ),
                )
            })?;
        let mut closest = Closest {
            parameter: branch.points[best].parameter,
            value: values[best],
            seen,
            reached: None,
        };
        let consider = |parameter: f64, v: f64, closest: &mut Closest| {
            if v.is_finite() && (v - goal).abs() < (closest.value - goal).abs() {
                closest.parameter = parameter;
                closest.value = v;
                closest.seen = (closest.seen.0.min(v), closest.seen.1.max(v));
            }
        };
        for e in &branch.events {
            let v = output.eval(self.system(), &e.orbit, &e.parameters);
            consider(e.parameter, v, &mut closest);
        }
        if let Some((a, v)) = self.refine_near(&branch.points, best, free, output, goal) {
            consider(a, v, &mut closest);
        }
        Ok(closest)
    }

    /// The inverse problem for `goal` started at branch point `pt`.
    fn target_from(
        &self,
        pt: &BranchPoint,
        free: usize,
        output: &Output,
        goal: f64,
    ) -> Result<TargetSolution, HbError> {
        let mut at = self.clone().with_parameter_index(free, pt.parameter)?;
        if at.is_autonomous() {
            at = at.with_frequency_guess(pt.orbit.omega())?;
        }
        at.solve_target(
            &[free],
            &[(output.clone(), goal)],
            Some(pt.orbit.coefficients()),
        )
    }

    /// Golden-section search on the parameter between the neighbours of point `i`, when the
    /// parameter is monotone over them (no fold in between): the parameter and output value
    /// nearest `goal`, or `None` when there is no such bracket or a forward solve fails.
    fn refine_near(
        &self,
        points: &[BranchPoint],
        i: usize,
        free: usize,
        output: &Output,
        goal: f64,
    ) -> Option<(f64, f64)> {
        let (before, here, after) = (
            points.get(i.checked_sub(1)?)?,
            &points[i],
            points.get(i + 1)?,
        );
        let (a, b, c) = (before.parameter, here.parameter, after.parameter);
        if (b - a) * (c - b) <= 0.0 {
            return None;
        }
        let seed = here.orbit.coefficients();
        let distance = |parameter: f64| -> Option<(f64, f64)> {
            let mut at = self.clone().with_parameter_index(free, parameter).ok()?;
            if at.is_autonomous() {
                at = at.with_frequency_guess(here.orbit.omega()).ok()?;
            }
            let sol = at.with_fallback(false).solve(Some(seed)).ok()?;
            if !sol.converged() {
                return None;
            }
            let v = output.eval(self.system(), &sol.orbit, &sol.parameters);
            Some(((v - goal).abs(), v))
        };
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (a.min(c), a.max(c));
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let mut f1 = distance(x1)?;
        let mut f2 = distance(x2)?;
        for _ in 0..GOLDEN_STEPS {
            if f1.0 <= f2.0 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = distance(x1)?;
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = distance(x2)?;
            }
        }
        let (x, f) = if f1.0 <= f2.0 { (x1, f1) } else { (x2, f2) };
        Some((x, f.1))
    }
}
