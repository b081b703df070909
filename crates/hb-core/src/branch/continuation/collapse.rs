//! A branch of cycles that shrinks onto an equilibrium: the Hopf end of an autonomous branch.
//!
//! Between two points the continuation turns back (the tangent's `lambda` component changes
//! sign) while the cycle's amplitude is small against the largest seen on the branch: that
//! is the vertex of the Hopf parabola (see [`crate::branch::hopf`]), not a fold of cycles.
//! The Hopf point is located on the equilibrium from the smaller cycle's mean, and accepted
//! only when it lies near the vertex of the parabola `lambda - lambda_H = c A^2` through the
//! two points and its equilibrium within a few amplitudes of that mean; a true fold of cycles
//! at small amplitude fails these checks and stays a fold.

use crate::branch::continuation::tracer::Tracer;
use crate::branch::continuation::{BranchPoint, Event, EventKind};
use crate::branch::hopf::{locate_hopf, MAX_HOPF_STATES};
use crate::spectral::orbit::Orbit;

/// The largest harmonic amplitude `sqrt(sum_k cos_k^2 + sin_k^2)` over the states of `orbit`.
pub(super) fn cycle_amplitude(orbit: &Orbit) -> f64 {
    (0..orbit.dim())
        .map(|i| {
            orbit
                .harmonics(i)
                .map(|(_, c, s)| c * c + s * s)
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

/// A turn at an amplitude below this fraction of the branch's largest is a Hopf candidate.
const SMALL_AMPLITUDE: f64 = 0.25;

impl Tracer<'_, '_> {
    /// The Hopf event between the last of `points` (the branch so far) and the new `point`
    /// when the branch turns back at a small amplitude there (against the largest amplitude
    /// of `points`, computed only at such a turn), located on the equilibrium; `None`
    /// otherwise.
    pub(super) fn hopf_between(
        &self,
        points: &[BranchPoint],
        point: &BranchPoint,
    ) -> Option<Event> {
        let problem = self.problem();
        let (k, prev) = (points.len().checked_sub(1)?, points.last()?);
        if !problem.is_autonomous()
            || problem.system().info().dim() > MAX_HOPF_STATES
            || prev.tangent_parameter * point.tangent_parameter >= 0.0
        {
            return None;
        }
        let largest = points
            .iter()
            .map(|q| cycle_amplitude(&q.orbit))
            .fold(0.0, f64::max);
        let (a_prev, a_new) = (cycle_amplitude(&prev.orbit), cycle_amplitude(&point.orbit));
        let small = if a_prev <= a_new { prev } else { point };
        let amplitude = a_prev.min(a_new);
        // (NaN amplitudes are not small.)
        if amplitude.is_nan() || amplitude >= SMALL_AMPLITUDE * largest {
            return None;
        }
        let mean: Vec<f64> = (0..small.orbit.dim())
            .map(|i| small.orbit.mean(i))
            .collect();
        let index = self.parameter_index();
        let hopf = locate_hopf(
            problem.system(),
            &small.parameters,
            index,
            &mean,
            small.orbit.omega(),
        )
        .ok()?;
        // Where the parabola lambda - lambda_H = c A^2 through the two points puts its vertex:
        // the Hopf point must lie there (within a quarter of the distance from the smaller
        // cycle, for the parabola's curvature), not anywhere.
        let (la, lb) = (prev.parameter, point.parameter);
        let d2 = a_prev * a_prev - a_new * a_new;
        let vertex = if d2 != 0.0 {
            small.parameter - (la - lb) / d2 * amplitude * amplitude
        } else {
            small.parameter
        };
        let slack = 0.25 * (small.parameter - vertex).abs() + 1e-9 * (1.0 + vertex.abs());
        let near = hopf
            .equilibrium
            .iter()
            .zip(&mean)
            .all(|(e, m)| (e - m).abs() <= 4.0 * amplitude + 1e-9);
        if (hopf.parameter - vertex).abs().is_nan()
            || (hopf.parameter - vertex).abs() > slack
            || !near
        {
            return None;
        }
        let basis = problem.shared_basis().clone();
        let mut coefficients = vec![0.0; basis.len()];
        for (i, sb) in basis.states().iter().enumerate() {
            if sb.has_mean {
                coefficients[sb.offset] = hopf.equilibrium[i];
            }
        }
        let mut parameters = small.parameters.clone();
        parameters[index] = hopf.parameter;
        Some(Event {
            kind: EventKind::Hopf,
            parameter: hopf.parameter,
            point: k,
            orbit: Orbit::new(basis, coefficients, hopf.eigenvalue.im),
            parameters,
            multiplier: None,
        })
    }
}
