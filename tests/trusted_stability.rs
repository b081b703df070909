//! Trusted stability: every Hill verdict of a small system is checked against the monodromy
//! matrix from the orbit's initial state; a contradicted verdict is marked untrusted, replaced
//! by the monodromy's, and makes no bifurcation event; a stability change whose multipliers
//! change kind between the points (a sorting that changed families) makes none either.
//!
//! Reference: the forced Duffing oscillator at hb's builtin defaults (zeta = 0.05, gamma = 0.1,
//! F = 0.5) has, on its frequency-response curve over Omega in [0.5, 2.5], exactly two folds
//! and no other bifurcation, with the middle branch between the folds unstable (a saddle) and
//! the rest stable: the folds and the middle branch are checked by shooting in
//! tests/continuation.rs (`duffing_response_curve_passes_both_folds`), and shooting with
//! monodromy is repeated here on the points.

use hb::systems::Duffing;
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{continuation, Branch, ContinuationOptions, EventKind, HbProblem};

fn branch(h: usize) -> Branch {
    let problem = HbProblem::new(&Duffing, h)
        .unwrap()
        .with_parameter("Omega", 0.5)
        .unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    continuation(
        &problem,
        &ContinuationOptions::new(omega, 0.5, 2.5),
        None,
        &mut |_, _| true,
    )
    .unwrap()
}

#[test]
fn at_h_1_the_curve_has_only_its_two_folds_and_says_which_verdicts_it_doubts() {
    let b = branch(1);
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
    let b = branch(7);
    let folds: Vec<usize> = b.events.iter().map(|e| e.point).collect();
    assert_eq!(b.events.len(), 2, "{:?}", b.events);
    assert!(b.events.iter().all(|e| e.kind == EventKind::Fold));
    for (i, p) in b.points.iter().enumerate() {
        let s = p.stability.as_ref().unwrap();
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
    // Every tenth point against shooting (Newton on the period map from the HB state): the
    // same verdict from the converged orbit's monodromy matrix, away from the folds where
    // the verdict is borderline.
    for p in b.points.iter().step_by(10) {
        let x0 = [p.orbit.eval(0, 0.0, 0), p.orbit.eval(1, 0.0, 0)];
        let shot = shoot_forced(
            &Duffing,
            &p.parameters,
            &x0,
            p.orbit.period(),
            &ShootingOptions::default(),
        )
        .unwrap();
        let largest = shot.monodromy.multipliers[0].norm();
        if (largest - 1.0).abs() > 1e-3 {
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
