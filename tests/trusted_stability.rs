//! Trusted stability. By default a small system's verdicts come from the monodromy matrix of
//! the linearisation about each orbit (no sorting of a truncated spectrum), trusted; with Hill's
//! method (`StabilityMethod::Hill`) every verdict of a small system is checked against the
//! monodromy matrix from the orbit's initial state, and a contradicted verdict is marked
//! untrusted, replaced by the monodromy's, and makes no bifurcation event; a stability change
//! whose multipliers change kind between the points (a sorting that changed families) makes
//! none either.
//!
//! Reference: the forced Duffing oscillator at hb's builtin defaults (zeta = 0.05, gamma = 0.1,
//! F = 0.5) has, on its frequency-response curve over Omega in [0.5, 2.5], exactly two folds
//! and no other bifurcation, with the middle branch between the folds unstable (a saddle) and
//! the rest stable: the folds and the middle branch are checked by shooting in
//! tests/continuation.rs (`duffing_response_curve_passes_both_folds`), and shooting with
//! monodromy is repeated here on the points.

use hb::systems::Duffing;
use hb::time::shooting::ShootingResult;
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{
    continuation, Branch, BranchPoint, ContinuationOptions, EventKind, HbProblem, StabilityMethod,
};

fn branch(h: usize, method: StabilityMethod) -> Branch {
    let problem = HbProblem::new(&Duffing, h)
        .unwrap()
        .with_parameter("Omega", 0.5)
        .unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let mut options = ContinuationOptions::new(omega, 0.5, 2.5);
    options.stability_method = method;
    continuation(&problem, &options, None, &mut |_, _| true).unwrap()
}

#[test]
fn at_h_1_hill_has_only_the_two_folds_and_says_which_verdicts_it_doubts() {
    let b = branch(1, StabilityMethod::Hill);
    let kinds: Vec<EventKind> = b.events.iter().map(|e| e.kind).collect();
    // Without the checks, H = 1 reported a Neimark-Sacker event here, which the Duffing
    // curve does not have.
    assert_eq!(kinds, [EventKind::Fold, EventKind::Fold], "{:?}", b.events);
    let untrusted = b
        .points
        .iter()
        .filter(|p| p.stability.as_ref().unwrap().trusted == Some(false))
        .count();
    assert!(untrusted > 0, "H = 1 misjudges part of the middle branch");
    // Every point was checked (two states).
    assert!(b
        .points
        .iter()
        .all(|p| p.stability.as_ref().unwrap().trusted.is_some()));
}

#[test]
fn at_h_7_every_verdict_is_trusted_and_matches_shooting() {
    for method in [StabilityMethod::Auto, StabilityMethod::Hill] {
        every_verdict_is_trusted_and_matches_shooting(&branch(7, method), 1e-3);
    }
}

#[test]
fn at_h_1_the_default_flags_what_the_crude_orbits_cannot_tell() {
    // Hill's sorting called 23 of the 34 unstable points of this middle branch stable. The
    // monodromy of the linearisation about each H = 1 orbit sorts nothing, but those orbits
    // are not exact: their multipliers reach +1 about 0.025 in Omega beside the H = 1 fold.
    // The points in between fail the parity check against det(-dR/dX) and are flagged; every
    // other verdict is right, and no branch point is made of the offset crossing. The margin
    // is wider: shooting converges to the exact orbit, not to the crude one.
    let b = branch(1, StabilityMethod::Auto);
    let doubted = b
        .points
        .iter()
        .filter(|p| p.stability.as_ref().unwrap().trusted == Some(false))
        .count();
    assert!(doubted > 0 && doubted < 20, "{doubted} doubted verdicts");
    verdicts_match_shooting(&b, 3e-2, false);
}

/// `b` has exactly two events, both folds, every verdict trusted, the points strictly between
/// the folds unstable and the others stable, and every fifth point's verdict equal to
/// shooting's where shooting's largest multiplier is `margin` or more away from the unit
/// circle.
fn every_verdict_is_trusted_and_matches_shooting(b: &Branch, margin: f64) {
    verdicts_match_shooting(b, margin, true)
}

/// As [`every_verdict_is_trusted_and_matches_shooting`], with the untrusted verdicts skipped
/// when `all_trusted` is false.
fn verdicts_match_shooting(b: &Branch, margin: f64, all_trusted: bool) {
    let folds: Vec<usize> = b.events.iter().map(|e| e.point).collect();
    assert_eq!(b.events.len(), 2, "{:?}", b.events);
    assert!(b.events.iter().all(|e| e.kind == EventKind::Fold));
    for (i, p) in b.points.iter().enumerate() {
        let s = p.stability.as_ref().unwrap();
        if !all_trusted && s.trusted == Some(false) {
            continue;
        }
        assert_eq!(
            s.trusted,
            Some(true),
            "point {i} at Omega = {}",
            p.parameter
        );
        // The middle branch lies between the two folds.
        let middle = i > folds[0] && i <= folds[1];
        assert_eq!(s.stable, !middle, "point {i} at Omega = {}", p.parameter);
    }
    // Every fifth point against shooting (Newton on the period map from the HB state): the
    // same verdict from the converged orbit's monodromy matrix, away from the folds where
    // the verdict is borderline.
    for p in b.points.iter().step_by(5) {
        let shot = shoot_from(p);
        let largest = shot.monodromy.multipliers[0].norm();
        let doubted = p.stability.as_ref().unwrap().trusted == Some(false);
        if (largest - 1.0).abs() > margin && !doubted {
            let hb_stable = p.stability.as_ref().unwrap().stable;
            assert_eq!(
                hb_stable,
                largest < 1.0,
                "Omega = {}: |mu| = {largest}",
                p.parameter
            );
        }
    }
}

#[test]
fn at_h_15_the_default_multipliers_are_shootings_to_1e_8() {
    // The orbits at H = 15 are converged to about 1e-12, so the monodromy of the linearisation
    // about them is shooting's monodromy (tight DOP853 from the converged state), multiplier by
    // multiplier, sorted by modulus and then by imaginary part.
    let b = branch(15, StabilityMethod::Auto);
    let mut worst = 0.0_f64;
    for p in b.points.iter().step_by(4) {
        let shot = shoot_from(p);
        let key = |m: &num_complex::Complex64| (-m.norm(), m.im);
        let mut a = p.stability.as_ref().unwrap().multipliers.clone();
        let mut r = shot.monodromy.multipliers.clone();
        a.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        r.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        assert_eq!(a.len(), r.len());
        for (x, y) in a.iter().zip(&r) {
            worst = worst.max((x - y).norm());
            assert!(
                (x - y).norm() < 1e-8,
                "Omega = {}: {a:?} against {r:?}",
                p.parameter
            );
        }
    }
    eprintln!("largest multiplier difference {worst:e}");
}

/// Shooting (Newton on the period map, tight DOP853) from the HB state of `p` at `t = 0`.
fn shoot_from(p: &BranchPoint) -> ShootingResult {
    let x0 = [p.orbit.eval(0, 0.0, 0), p.orbit.eval(1, 0.0, 0)];
    shoot_forced(
        &Duffing,
        &p.parameters,
        &x0,
        p.orbit.period(),
        &ShootingOptions::default(),
    )
    .unwrap()
}

/// The sleigh's default basis keeps the even harmonics of `u` and the odd ones of `w`: the
/// harmonic-balance Jacobian then lives on the half-wave symmetric subspace, and the sign of
/// its determinant is the parity of the half-period map `S Phi(T/2)` (whose squared
/// eigenvalues are the multipliers; for the sleigh one of them is negative), not of the
/// monodromy matrix. Its verdicts are trusted at every H, as on the full basis, and at the
/// least resolved H that has a converged orbit the multipliers are shooting's.
#[test]
fn the_sleighs_one_parity_basis_checks_its_verdicts_on_the_half_period_map() {
    use hb::systems::Sleigh;
    use hb::HarmonicSelection;
    for h in [2, 4, 6] {
        let reduced = HbProblem::new(&Sleigh, h).unwrap();
        let full = HbProblem::new(&Sleigh, h)
            .unwrap()
            .with_selection("u", HarmonicSelection::All)
            .unwrap()
            .with_selection("w", HarmonicSelection::All)
            .unwrap();
        for (name, problem) in [("one parity", reduced), ("all harmonics", full)] {
            let sol = problem.solve(None).unwrap();
            assert!(sol.orbit.tail() > 1e-6, "the parity check must run");
            let s = hb::floquet_stability(&Sleigh, &sol.orbit, &sol.parameters).unwrap();
            assert_eq!(s.trusted, Some(true), "{name} basis at H = {h}");
            assert!(s.stable);
            if h == 6 {
                // The H = 6 orbit is within about 1e-6 of the exact one.
                let x0 = [sol.orbit.eval(0, 0.0, 0), sol.orbit.eval(1, 0.0, 0)];
                let shot = shoot_forced(
                    &Sleigh,
                    &sol.parameters,
                    &x0,
                    sol.orbit.period(),
                    &ShootingOptions::default(),
                )
                .unwrap();
                for (a, b) in s.multipliers.iter().zip(&shot.monodromy.multipliers) {
                    assert!((a - b).norm() < 1e-5, "{name}: {a} against shooting's {b}");
                }
            }
        }
    }
}
