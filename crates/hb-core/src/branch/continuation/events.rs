//! Events between two branch points: detection and location.
//!
//! A fold is where the tangent's `lambda` component changes sign, located as the zero of that
//! component on the arclength between the two points (every trial point corrected) by the
//! secant method, to round-off. A
//! stability change is where the number of multipliers outside the unit circle changes: the
//! count brackets it, and the continuous test function `|mu| - 1` of the crossing multiplier
//! locates it on the circle by the secant method (see `Tracer::locate_crossing`). Each is
//! classified by the multiplier nearest the unit circle at the located point: real positive
//! at a fold (reported as the fold) or elsewhere (branch point), real negative (period
//! doubling), complex (Neimark-Sacker).

use num_complex::Complex64;

use crate::branch::continuation::tracer::{Segment, Tracer};
use crate::branch::continuation::{BranchPoint, Event, EventKind};
use crate::branch::stability::{Stability, UNIT_CIRCLE_TOLERANCE};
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
    bisect_to(state, sigma_b, side_a, 1e-10, point_at, test).and_then(|(_, _, y)| y)
}

/// [`bisect`] to the relative width `width` of the bracket, returning the bracket `(lo, hi)`
/// (`test` is `side_a` at `lo`, not at `hi`) with the last trial point, or the midpoint when
/// no trial was made.
#[allow(clippy::type_complexity)]
fn bisect_to<T, Y>(
    state: &mut T,
    sigma_b: f64,
    side_a: bool,
    width: f64,
    point_at: &dyn Fn(&mut T, f64) -> Option<Y>,
    test: &dyn Fn(&mut T, &Y) -> Option<bool>,
) -> Option<(f64, f64, Option<Y>)> {
    let (mut lo, mut hi) = (0.0, sigma_b);
    let mut best = None;
    for _ in 0..60 {
        if (hi - lo).abs() <= width * (1.0 + sigma_b.abs()) {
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
    let best = best.or_else(|| point_at(state, 0.5 * (lo + hi)));
    Some((lo, hi, best))
}

/// The zero of a smooth test function `g(sigma)` near the bracket `(a, b)` by the secant
/// method, kept within `[0, sigma_b]`: regula falsi while `g` changes sign on the bracket
/// (Illinois' halving of the stale end keeps it superlinear), secant steps otherwise (the
/// count-based bracket of a stability change ends where `|mu| = 1 + 1e-6`, so the zero of
/// `|mu| - 1` usually lies just outside it). `g` returns `None` where a trial point fails.
/// Ends when `|g|` is at round-off or the step below `1e-14` of the arclength; returns the
/// last `(sigma, g)`.
pub(super) fn secant_root<T>(
    state: &mut T,
    (a, b): (f64, f64),
    sigma_b: f64,
    g: &dyn Fn(&mut T, f64) -> Option<f64>,
) -> Option<(f64, f64)> {
    let (ga, gb) = (g(state, a)?, g(state, b)?);
    secant_root_from(state, (a, ga), (b, gb), sigma_b, g)
}

/// [`secant_root`] from two points `(sigma, g)` whose values are known.
fn secant_root_from<T>(
    state: &mut T,
    (mut s0, mut g0): (f64, f64),
    (mut s1, mut g1): (f64, f64),
    sigma_b: f64,
    g: &dyn Fn(&mut T, f64) -> Option<f64>,
) -> Option<(f64, f64)> {
    let scale = 1.0 + sigma_b.abs();
    for _ in 0..30 {
        if g1 == 0.0 || g0 == g1 {
            break;
        }
        let bracketed = g0 * g1 < 0.0;
        let next = (s1 - g1 * (s1 - s0) / (g1 - g0)).clamp(0.0, sigma_b);
        if (next - s1).abs() <= 1e-14 * scale {
            break;
        }
        let gn = g(state, next)?;
        if bracketed && gn * g1 > 0.0 {
            // `next` replaces `s1`'s side: keep `s0`, halve its value (Illinois).
            g0 *= 0.5;
        } else {
            (s0, g0) = (s1, g1);
        }
        (s1, g1) = (next, gn);
        if g1.abs() <= 1e-13 {
            break;
        }
    }
    Some((s1, g1))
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

/// The non-trivial multipliers of `s` outside the unit circle: `(real, complex)` counts.
fn outside_by_kind(s: &Stability) -> (usize, usize) {
    let out = s
        .multipliers
        .iter()
        .enumerate()
        .filter(|(i, mu)| Some(*i) != s.trivial && mu.norm() > 1.0 + UNIT_CIRCLE_TOLERANCE);
    out.fold(
        (0, 0),
        |(r, c), (_, mu)| {
            if is_real(*mu) {
                (r + 1, c)
            } else {
                (r, c + 1)
            }
        },
    )
}

/// Whether going from verdict `a` to verdict `b` is a change one codimension-one bifurcation
/// makes: one real multiplier crossing (a fold, branch point or period doubling) or one complex
/// pair (Neimark-Sacker), the others staying on their side. Anything else (a complex pair
/// inside turning into a real multiplier outside, two real ones at once) means the sorting of
/// a Hill spectrum changed families between the points: the verdicts cannot both be trusted,
/// and no event is made from them.
pub fn consistent_change(a: &Stability, b: &Stability) -> bool {
    let (ra, ca) = outside_by_kind(a);
    let (rb, cb) = outside_by_kind(b);
    (ra.abs_diff(rb) == 1 && ca == cb) || (ra == rb && ca.abs_diff(cb) == 2)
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

    /// Bisection on the arclength along `segment` (from its start to its end's `sigma_b =`
    /// [`Segment::length`]) for a change of `test`.
    fn locate(
        &mut self,
        segment: Segment<'_>,
        side_a: bool,
        test: SideTest<'_, 'p, 'a>,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        bisect(
            self,
            segment.length(),
            side_a,
            &|tr: &mut Self, sigma| tr.point_at(segment, sigma),
            &|tr: &mut Self, (y, t): &(Vec<f64>, Vec<f64>)| test(tr, y, t),
        )
    }

    /// The fold on `segment` between its start (tangent `lambda` component `ga`) and its end
    /// at arclength `sigma_b =` [`Segment::length`] (component `gb`, of the other sign): the zero of the tangent's `lambda`
    /// component `g(sigma)`, a smooth test function with a simple zero at a fold, by the
    /// secant method ([`secant_root`], a handful of corrected trials where bisection to
    /// `1e-10` in arclength took about 30); bisection on its sign when a trial fails.
    fn locate_fold(
        &mut self,
        segment: Segment<'_>,
        (ga, gb): (f64, f64),
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let sigma_b = segment.length();
        let last: std::cell::RefCell<Option<(Vec<f64>, Vec<f64>)>> = std::cell::RefCell::new(None);
        let g = |tr: &mut Self, sigma: f64| -> Option<f64> {
            let (yy, tt) = tr.point_at(segment, sigma)?;
            let component = tr.lambda(&tt);
            *last.borrow_mut() = Some((yy, tt));
            Some(component)
        };
        if secant_root_from(self, (0.0, ga), (sigma_b, gb), sigma_b, &g).is_some() {
            if let Some(found) = last.into_inner() {
                return Some(found);
            }
        }
        self.locate(segment, ga > 0.0, &|tr, _, tt| Some(tr.lambda(tt) > 0.0))
    }

    /// A change of the unstable count from `count_a` within `[0, sigma_b]` along `segment`,
    /// located where it happens: on the unit circle, not at the counting threshold.
    ///
    /// The unstable count (multipliers with `|mu| > 1 + 1e-6`) is a step function; bisection
    /// on it brackets the change to `1e-4` of the step, where the critical multiplier `mu_c`
    /// (nearest the circle) is the one crossing. Then the continuous test function
    /// `g(sigma) = |mu(sigma)| - 1`, with `mu(sigma)` the multiplier nearest the previous
    /// trial's (followed by continuity), is solved by the secant method ([`secant_root`]) to
    /// round-off: `|mu| = 1` to about `1e-13`, so the event's parameter is exact to the
    /// corrector's and the eigensolver's accuracy. Returns the located point and its critical
    /// multiplier, or the bracket's point when the refinement fails.
    fn locate_crossing(
        &mut self,
        segment: Segment<'_>,
        count_a: usize,
    ) -> Option<(Vec<f64>, Option<Complex64>)> {
        let sigma_b = segment.length();
        let (lo, hi, coarse) = bisect_to(
            self,
            sigma_b,
            true,
            1e-4,
            &|tr: &mut Self, sigma| tr.point_at(segment, sigma),
            &|tr: &mut Self, (yy, _): &(Vec<f64>, Vec<f64>)| {
                tr.stability_at(yy)
                    .ok()
                    .flatten()
                    .map(|s| s.unstable == count_a)
            },
        )?;
        let (ye, _) = coarse?;
        let reference = self
            .stability_at(&ye)
            .ok()
            .flatten()
            .as_ref()
            .and_then(critical);
        let Some(reference) = reference else {
            return Some((ye, None));
        };
        // The multiplier followed from trial to trial, and the last trial's point.
        let followed = std::cell::Cell::new(reference);
        let last: std::cell::RefCell<Option<Vec<f64>>> = std::cell::RefCell::new(None);
        let g = |tr: &mut Self, sigma: f64| -> Option<f64> {
            let (yy, _) = tr.point_at(segment, sigma)?;
            let st = tr.stability_at(&yy).ok().flatten()?;
            let prev = followed.get();
            let mu = st
                .multipliers
                .iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != st.trivial)
                .map(|(_, m)| *m)
                .min_by(|a, b| (a - prev).norm().total_cmp(&(b - prev).norm()))?;
            followed.set(mu);
            *last.borrow_mut() = Some(yy);
            Some(mu.norm() - 1.0)
        };
        match secant_root(self, (lo, hi), sigma_b, &g) {
            Some(_) => match last.into_inner() {
                Some(yy) => Some((yy, Some(followed.get()))),
                None => Some((ye, Some(reference))),
            },
            None => Some((ye, Some(reference))),
        }
    }

    /// The events between the branch point `prev` (index `k`, at `y` with tangent `t`) and
    /// the next one, `point` at `y_new`: a fold where the tangent's `lambda` component
    /// changes sign, a stability event where the unstable count changes, each located on the
    /// arclength. `signs` are the branch-point test function ([`Tracer::bordered_sign`]) at
    /// the two points when already known.
    pub(super) fn events_between(
        &mut self,
        prev: &BranchPoint,
        k: usize,
        (y, t): (&[f64], &[f64]),
        (y_new, point): (&[f64], &BranchPoint),
        signs: (Option<f64>, Option<f64>),
    ) -> Result<Vec<Event>, HbError> {
        let mut events = Vec::new();
        let segment = Segment {
            start: (y, t),
            end: (y_new, &point.tangent),
        };
        let mut fold_here = false;
        // The stability at the located fold, to tell whether the fold alone explains a
        // change of the unstable count in this step.
        let mut at_fold: Option<Stability> = None;
        if prev.tangent_parameter * point.tangent_parameter < 0.0 {
            let ends = (prev.tangent_parameter, point.tangent_parameter);
            if let Some((yf, _)) = self.locate_fold(segment, ends) {
                // The multiplier nearest the unit circle there, computed (not assumed) when
                // stability is on: +1 up to the location's accuracy.
                at_fold = self.stability_at(&yf).ok().flatten();
                let multiplier = at_fold.as_ref().and_then(critical);
                events.push(self.event(EventKind::Fold, &yf, k, multiplier));
                fold_here = true;
            }
        }
        // A verdict the monodromy check contradicted does not make events.
        let trusted = |s: &&Stability| s.trusted != Some(false);
        if let (Some(sa), Some(sb)) = (
            prev.stability.as_ref().filter(trusted),
            point.stability.as_ref().filter(trusted),
        ) {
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
            if sa.unstable != sb.unstable && !fold_explains && consistent_change(sa, sb) {
                let count_a = sa.unstable;
                // A real multiplier crossing is located at a real one, a pair at a complex
                // one: a located multiplier of the other kind is a sorting that changed
                // families during the bisection, not an event.
                let pair = outside_by_kind(sa).1 != outside_by_kind(sb).1;
                let located = self
                    .locate_crossing(segment, count_a)
                    .filter(|(_, mu)| mu.is_none_or(|mu| is_real(mu) != pair));
                if let Some((ye, mu)) = located {
                    let kind = match mu {
                        Some(mu) if !is_real(mu) => EventKind::NeimarkSacker,
                        Some(mu) if mu.re < 0.0 => EventKind::PeriodDoubling,
                        _ if fold_here => EventKind::Fold,
                        _ => EventKind::BranchPoint,
                    };
                    // A real multiplier through +1 without a fold is a branch point only where
                    // the harmonic-balance branch itself has one (its bordered determinant
                    // changes sign): at low H the multipliers of the linearisation about an
                    // orbit that is not yet resolved cross +1 beside the discretised fold.
                    let confirmed = kind != EventKind::BranchPoint
                        || match (
                            signs.0.or_else(|| self.bordered_sign(y, t)),
                            signs
                                .1
                                .or_else(|| self.bordered_sign(y_new, &point.tangent)),
                        ) {
                            (Some(a), Some(b)) => a != b,
                            _ => true,
                        };
                    if kind != EventKind::Fold && confirmed {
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
    fn the_secant_finds_a_smooth_zero_inside_or_just_outside_the_bracket() {
        // g = sigma^2 - 0.3: a bracket around the zero, and one beside it (as the counting
        // threshold leaves it), both to round-off; every trial counted.
        let root = 0.3f64.sqrt();
        for bracket in [(0.5, 0.6), (0.56, 0.57), (0.548, 0.5478)] {
            let mut trials = 0usize;
            let (s, g) = secant_root(&mut trials, bracket, 1.0, &|n: &mut usize, s| {
                *n += 1;
                Some(s * s - 0.3)
            })
            .unwrap_or((f64::NAN, f64::NAN));
            assert!((s - root).abs() < 1e-14, "{s} vs {root} from {bracket:?}");
            assert!(g.abs() < 1e-13 && trials <= 12, "{g}, {trials} trials");
        }
        // A failed trial abandons the refinement.
        assert_eq!(
            secant_root(&mut (), (0.5, 0.6), 1.0, &|_, s| (s > 0.55).then_some(s)),
            None
        );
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
            trusted: None,
            steps: None,
        };
        assert_eq!(critical(&st), Some(Complex64::new(-1.02, 0.0)));
        assert!(is_real(Complex64::new(-1.02, 1e-9)));
        assert!(!is_real(Complex64::new(0.6, 0.8)));
    }
}
