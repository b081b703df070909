//! Events between two branch points: detection and location.
//!
//! A fold is where the tangent's `lambda` component changes sign; a stability change is where
//! the number of multipliers outside the unit circle changes. Each is located by bisection on
//! the arclength between the two points (every trial point corrected), to `1e-10` in
//! arclength, and classified by the multiplier nearest the unit circle at the located point:
//! real positive at a fold (reported as the fold) or elsewhere (branch point), real negative
//! (period doubling), complex (Neimark-Sacker).

use num_complex::Complex64;

use crate::branch::continuation::tracer::{dot, Tracer};
use crate::branch::continuation::{BranchPoint, Event, EventKind};
use crate::branch::stability::Stability;
use crate::error::HbError;

/// A side test for bisection: which side of an event a corrected point `(y, t)` lies on.
pub(super) type SideTest<'s, 'p, 'a> =
    &'s dyn Fn(&mut Tracer<'p, 'a>, &[f64], &[f64]) -> Option<bool>;

/// Bisection on `sigma` in `[0, sigma_b]` for a change of `test` (`test(0)` is `side_a`):
/// `point_at(sigma)` gives the corrected point at arclength `sigma` with its tangent. Returns
/// the last trial point (nearest the change), or the midpoint when no trial was made.
pub(super) fn bisect<T, Y>(
    state: &mut T,
    sigma_b: f64,
    side_a: bool,
    point_at: &dyn Fn(&mut T, f64) -> Option<Y>,
    test: &dyn Fn(&mut T, &Y) -> Option<bool>,
) -> Option<Y> {
    let (mut lo, mut hi) = (0.0, sigma_b);
    let mut best = None;
    for _ in 0..60 {
        if (hi - lo).abs() <= 1e-10 * (1.0 + sigma_b.abs()) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let trial = point_at(state, mid)?;
        let side = test(state, &trial)?;
        if side == side_a {
            lo = mid;
        } else {
            hi = mid;
        }
        best = Some(trial);
    }
    best.or_else(|| point_at(state, 0.5 * (lo + hi)))
}

/// The multiplier nearest the unit circle (excluding the trivial one).
pub(super) fn critical(st: &Stability) -> Option<Complex64> {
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

/// Whether `mu` is real up to the classification's tolerance.
fn is_real(mu: Complex64) -> bool {
    mu.im.abs() <= 1e-6 * (1.0 + mu.norm())
}

impl<'p, 'a> Tracer<'p, 'a> {
    /// The event of `kind` at the corrected `y`, after branch point `point`.
    fn event(
        &self,
        kind: EventKind,
        y: &[f64],
        point: usize,
        multiplier: Option<Complex64>,
    ) -> Event {
        Event {
            kind,
            parameter: self.lambda(y),
            point,
            orbit: self.orbit(y),
            parameters: self.sys.parameters_at(y),
            multiplier,
        }
    }

    /// Bisection on the arclength in `[0, sigma_b]` from `(y0, t0)` for a change of `test`.
    fn locate(
        &mut self,
        y0: &[f64],
        t0: &[f64],
        sigma_b: f64,
        side_a: bool,
        test: SideTest<'_, 'p, 'a>,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        bisect(
            self,
            sigma_b,
            side_a,
            &|tr: &mut Self, sigma| tr.point_at(y0, t0, sigma),
            &|tr: &mut Self, (y, t): &(Vec<f64>, Vec<f64>)| test(tr, y, t),
        )
    }

    /// The events between the branch point `prev` (index `k`, at `y` with tangent `t`) and
    /// the next one, `point` at `y_new`: a fold where the tangent's `lambda` component
    /// changes sign, a stability event where the unstable count changes, each located by
    /// bisection on the arclength.
    pub(super) fn events_between(
        &mut self,
        prev: &BranchPoint,
        k: usize,
        y: &[f64],
        t: &[f64],
        y_new: &[f64],
        point: &BranchPoint,
    ) -> Result<Vec<Event>, HbError> {
        let mut events = Vec::new();
        let step: Vec<f64> = y_new.iter().zip(y).map(|(a, b)| a - b).collect();
        let sigma_b = dot(t, &step);
        let mut fold_here = false;
        // The stability at the located fold, to tell whether the fold alone explains a
        // change of the unstable count in this step.
        let mut at_fold: Option<Stability> = None;
        if prev.tangent_parameter * point.tangent_parameter < 0.0 {
            let side_a = prev.tangent_parameter > 0.0;
            if let Some((yf, _)) = self.locate(y, t, sigma_b, side_a, &|tr, _, tt| {
                Some(tr.lambda(tt) > 0.0)
            }) {
                // The multiplier nearest the unit circle there, computed (not assumed) when
                // stability is on: +1 up to the location's accuracy.
                at_fold = self.stability_at(&yf).ok().flatten();
                let multiplier = at_fold.as_ref().and_then(critical);
                events.push(self.event(EventKind::Fold, &yf, k, multiplier));
                fold_here = true;
            }
        }
        if let (Some(sa), Some(sb)) = (&prev.stability, &point.stability) {
            // A fold moves one real multiplier through +1: when the count changes by one and
            // the fold's own multiplier is that real one, with the other multipliers counted
            // as on the stable side of the change, the fold is the stability change, and the
            // bisection (one Hill eigenproblem per trial) would only find it again.
            let fold_explains = at_fold.as_ref().is_some_and(|st| {
                let real_one = critical(st).is_some_and(|mu| mu.re > 0.0 && is_real(mu));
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
                        Some(mu) if !is_real(mu) => EventKind::NeimarkSacker,
                        Some(mu) if mu.re < 0.0 => EventKind::PeriodDoubling,
                        _ if fold_here => EventKind::Fold,
                        _ => EventKind::BranchPoint,
                    };
                    if kind != EventKind::Fold {
                        events.push(self.event(kind, &ye, k, mu));
                    }
                }
            }
        }
        Ok(events)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bisection on a closed-form side test: `sigma` crosses `root`, every trial counted.
    fn locate_root(root: f64, sigma_b: f64) -> (f64, usize) {
        let mut trials = 0usize;
        let found = bisect(
            &mut trials,
            sigma_b,
            true,
            &|n: &mut usize, s| {
                *n += 1;
                Some(s)
            },
            &|_, &s| Some(s < root),
        );
        (found.unwrap_or(f64::NAN), trials)
    }

    #[test]
    fn bisection_locates_a_sign_change_to_the_arclength_tolerance() {
        for (root, sigma_b) in [(0.3, 1.0), (0.0123, 0.05), (0.999, 1.0)] {
            let (s, trials) = locate_root(root, sigma_b);
            assert!((s - root).abs() <= 2e-10 * (1.0 + sigma_b), "{s} vs {root}");
            assert!(trials <= 60);
        }
    }

    #[test]
    fn a_failed_trial_abandons_the_location() {
        let found = bisect(
            &mut (),
            1.0,
            true,
            &|_, s| (s > 0.4).then_some(s),
            &|_, &s| Some(s < 0.45),
        );
        assert_eq!(found, None);
    }

    #[test]
    fn the_critical_multiplier_is_nearest_the_circle_and_not_trivial() {
        let st = Stability {
            stable: false,
            multipliers: vec![
                Complex64::new(1.0, 0.0),
                Complex64::new(-1.02, 0.0),
                Complex64::new(0.2, 0.1),
            ],
            exponents: vec![Complex64::new(0.0, 0.0); 3],
            trivial: Some(0),
            unstable: 1,
        };
        assert_eq!(critical(&st), Some(Complex64::new(-1.02, 0.0)));
        assert!(is_real(Complex64::new(-1.02, 1e-9)));
        assert!(!is_real(Complex64::new(0.6, 0.8)));
    }
}
