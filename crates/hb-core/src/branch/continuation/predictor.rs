//! The corrector's starting guess: the cubic Hermite extrapolation of the last two points of
//! the branch, put on the arclength hyperplane (and, for the trial points that locate an
//! event between two points, the cubic's interpolation).
//!
//! The predictor `y_k + ds t_k` fixes the hyperplane `t_k . (y - y_k - ds t_k) = 0` that the
//! next point lies on; where Newton starts on it is free. The cubic through `y_{k-1}` and `y_k`
//! with the unit tangents `t_{k-1}`, `t_k` as derivatives (chord-length parameter `h =
//! |y_k - y_{k-1}|`), evaluated at `h + ds` and projected onto the hyperplane, follows the
//! branch's curvature: on the Duffing curve at `H = 7` (`ds = 0.2`) it starts `1e-5` from the
//! corrected point where the tangent predictor starts `7e-3` away, and one Newton step and one
//! chord step ([`crate::solver::newton`]) then converge. The point found is the same: only
//! the start on the hyperplane moves.

use crate::branch::continuation::tracer::dot;

/// The most `ds / h` the guess extrapolates to (beyond, the cubic's growth outruns its
/// accuracy and the tangent predictor is used).
pub const MAX_REACH: f64 = 2.0;

/// A plane `normal . (y - point) = 0` (`normal` a unit vector).
type Plane<'s> = (&'s [f64], &'s [f64]);

/// The cubic's two ends `(y, t)` and their distance `h` (its chord-length parameter).
type Ends<'s> = ((&'s [f64], &'s [f64]), (&'s [f64], &'s [f64]), f64);

/// Writes into `guess` the corrector's start on the hyperplane through `predicted` (`= y +
/// ds t`) normal to `t`, extrapolated from the previous point `(y_prev, t_prev)` and the last
/// `(y, t)` (unit tangents, oriented alike). Returns `false` and leaves `guess` as `predicted`
/// when the points coincide or `ds` reaches beyond [`MAX_REACH`] times their distance.
pub fn hermite_guess(
    previous: (&[f64], &[f64]),
    last: (&[f64], &[f64]),
    ds: f64,
    predicted: &[f64],
    guess: &mut [f64],
) -> bool {
    guess.copy_from_slice(predicted);
    let h = distance(previous.0, last.0);
    if !(h > 0.0 && ds.abs() <= MAX_REACH * h) {
        return false;
    }
    cubic_on_plane(
        (previous, last, h),
        (1.0 + ds / h, false),
        (predicted, last.1),
        guess,
    )
}

/// Writes into `guess` the start, on the hyperplane through `predicted` (`= y0 + sigma t0`)
/// normal to `t0`, of a trial point between the branch points `(y0, t0)` and `(y1, t1)`, with
/// `sigma_b = t0 . (y1 - y0)`: the cubic through both, interpolated. Returns `false` (and
/// `guess` as `predicted`) when the points coincide or `sigma` is not within `[0, sigma_b]`.
pub fn interpolated_guess(
    start: (&[f64], &[f64]),
    end: (&[f64], &[f64]),
    (sigma, sigma_b): (f64, f64),
    predicted: &[f64],
    guess: &mut [f64],
) -> bool {
    guess.copy_from_slice(predicted);
    let (u, h) = (sigma / sigma_b, distance(start.0, end.0));
    if !(h > 0.0 && (0.0..=1.0).contains(&u)) {
        return false;
    }
    cubic_on_plane((start, end, h), (u, true), (predicted, start.1), guess)
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The cubic Hermite curve from `(y0, t0)` (at `u = 0`) to `(y1, t1)` (at `u = 1`), unit
/// tangents scaled by the chord length `h` (their distance, which the callers have), at `u`, projected onto `plane`, into `guess`. With
/// `cross`, `u` is first moved to where the cubic crosses the plane (Newton's method on the
/// scalar cubic `normal . (p(u) - point)`, the four products with the normal taken once):
/// better between the two points, worse beyond them, where the cubic's own parameter is the
/// better guess of the arclength (on the Duffing curve `1.1e-5` against `2.7e-5`). `false`
/// (and `guess` as the plane's point) when the result is not finite.
fn cubic_on_plane(
    ((y0, t0), (y1, t1), h): Ends<'_>,
    (mut u, cross): (f64, bool),
    (point, normal): Plane<'_>,
    guess: &mut [f64],
) -> bool {
    let basis = |u: f64| {
        let (u2, u3) = (u * u, u * u * u);
        [
            2.0 * u3 - 3.0 * u2 + 1.0,
            (u3 - 2.0 * u2 + u) * h,
            -2.0 * u3 + 3.0 * u2,
            (u3 - u2) * h,
        ]
    };
    let slope = |u: f64| {
        let u2 = u * u;
        [
            6.0 * u2 - 6.0 * u,
            (3.0 * u2 - 4.0 * u + 1.0) * h,
            -6.0 * u2 + 6.0 * u,
            (3.0 * u2 - 2.0 * u) * h,
        ]
    };
    let along = [
        dot(normal, y0),
        dot(normal, t0),
        dot(normal, y1),
        dot(normal, t1),
    ];
    let target = dot(normal, point);
    let on = |w: [f64; 4]| w.iter().zip(&along).map(|(a, b)| a * b).sum::<f64>();
    for _ in 0..if cross { 3 } else { 0 } {
        let d = on(slope(u));
        if d == 0.0 || !d.is_finite() {
            break;
        }
        u -= (on(basis(u)) - target) / d;
    }
    let w = basis(u);
    for (i, g) in guess.iter_mut().enumerate() {
        *g = w[0] * y0[i] + w[1] * t0[i] + w[2] * y1[i] + w[3] * t1[i];
    }
    // Onto the plane: remove the component along its normal of the offset from its point.
    let off: f64 = guess
        .iter()
        .zip(point)
        .zip(normal)
        .map(|((g, p), n)| (g - p) * n)
        .sum();
    let norm = dot(normal, normal);
    if !(off.is_finite() && norm > 0.0) {
        guess.copy_from_slice(point);
        return false;
    }
    for (g, n) in guess.iter_mut().zip(normal) {
        *g -= off / norm * n;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_a_circle_the_guess_is_within_the_cubic_error_and_on_the_hyperplane() {
        // The unit circle, points at arclength 0 and 0.2, the next hyperplane 0.2 further on:
        // the exact next point is the circle's intersection with it.
        let at = |s: f64| [s.cos(), s.sin()];
        let tan = |s: f64| [-s.sin(), s.cos()];
        let (s0, s1, ds) = (0.0, 0.2, 0.2);
        let (y0, t0, y1, t1) = (at(s0), tan(s0), at(s1), tan(s1));
        let predicted = [y1[0] + ds * t1[0], y1[1] + ds * t1[1]];
        let mut guess = [0.0; 2];
        assert!(hermite_guess(
            (&y0, &t0),
            (&y1, &t1),
            ds,
            &predicted,
            &mut guess
        ));
        // On the hyperplane.
        let along = (guess[0] - predicted[0]) * t1[0] + (guess[1] - predicted[1]) * t1[1];
        assert!(along.abs() < 1e-15, "{along}");
        // The hyperplane t1 . (y - y1) = ds meets the circle where sin of the angle from s1
        // is ds.
        let exact = at(s1 + ds.asin());
        let err = ((guess[0] - exact[0]).powi(2) + (guess[1] - exact[1]).powi(2)).sqrt();
        let tangent_err =
            ((predicted[0] - exact[0]).powi(2) + (predicted[1] - exact[1]).powi(2)).sqrt();
        // The tangent predictor is off by about ds^2 / 2 = 2e-2; the cubic by far less.
        assert!(tangent_err > 1e-2, "{tangent_err}");
        assert!(err < 2e-4, "{err}");
    }

    #[test]
    fn between_two_points_of_a_circle_the_guess_is_near_the_circle() {
        let at = |s: f64| [s.cos(), s.sin()];
        let tan = |s: f64| [-s.sin(), s.cos()];
        let (y0, t0, y1, t1) = (at(0.0), tan(0.0), at(0.3), tan(0.3));
        let sigma_b = t0[0] * (y1[0] - y0[0]) + t0[1] * (y1[1] - y0[1]);
        let sigma = 0.4 * sigma_b;
        let predicted = [y0[0] + sigma * t0[0], y0[1] + sigma * t0[1]];
        let mut guess = [0.0; 2];
        assert!(interpolated_guess(
            (&y0, &t0),
            (&y1, &t1),
            (sigma, sigma_b),
            &predicted,
            &mut guess
        ));
        // The plane t0 . (y - y0) = sigma is x = sin... here t0 = (0, 1): y = sigma.
        assert!((guess[1] - sigma).abs() < 1e-15);
        let exact = at(sigma.asin());
        let err = ((guess[0] - exact[0]).powi(2) + (guess[1] - exact[1]).powi(2)).sqrt();
        assert!(err < 1e-4, "{err}");
        // Outside the segment: the predictor.
        assert!(!interpolated_guess(
            (&y0, &t0),
            (&y1, &t1),
            (1.5 * sigma_b, sigma_b),
            &predicted,
            &mut guess
        ));
        assert_eq!(guess, predicted);
    }

    #[test]
    fn too_far_a_reach_falls_back_to_the_predictor() {
        let (y0, t0, y1, t1) = ([0.0, 0.0], [1.0, 0.0], [0.1, 0.0], [1.0, 0.0]);
        let predicted = [0.5, 0.0];
        let mut guess = [9.0; 2];
        assert!(!hermite_guess(
            (&y0, &t0),
            (&y1, &t1),
            0.4,
            &predicted,
            &mut guess
        ));
        assert_eq!(guess, predicted);
    }
}
