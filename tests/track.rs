//! Two-parameter continuation of a fold: the fold curve of the Duffing frequency response in
//! (Omega, F) and its cusp, against the closed form of the one-harmonic amplitude equation.
//!
//! At H = 1 with the alias-free sample count, harmonic balance of
//! x'' + 2 zeta x' + x + gamma x^3 = F cos(Omega t) is exactly the classical amplitude equation
//! A [(1 - Omega^2 + c A)^2 + 4 zeta^2 Omega^2] = F^2 (A the squared amplitude, c = 3 gamma / 4).
//! Its folds are double roots in A; the cusp, where the two fold curves meet, a triple root:
//! Omega_c = sqrt(3) zeta + sqrt(3 zeta^2 + 1), c A_c = 4 zeta Omega_c / sqrt(3),
//! u = -c A_c / 2, F_c^2 = A_c (u^2 + 4 zeta^2 Omega_c^2).

use hb::branch::track::{track_fold, TrackOptions};
use hb::systems::Duffing;
use hb::{continuation, ContinuationOptions, EventKind, HbProblem};

fn cusp_closed_form(zeta: f64, gamma: f64) -> (f64, f64) {
    let c = 0.75 * gamma;
    let s3 = 3f64.sqrt();
    let omega = s3 * zeta + (3.0 * zeta * zeta + 1.0).sqrt();
    let a = 4.0 * zeta * omega / (s3 * c);
    let u = -c * a / 2.0;
    let f = (a * (u * u + 4.0 * zeta * zeta * omega * omega)).sqrt();
    (omega, f)
}

/// The squared amplitude A's cubic at (Omega, F): its discriminant-free fold test, the value
/// of dG/dA at a double root (zero on the fold curve).
fn on_fold_curve(zeta: f64, gamma: f64, omega: f64, f: f64) -> f64 {
    // The folds of G(A) = A (u^2 + q) - F^2 are the A with G = 0 and G' = 0: G' = 0 is
    // quadratic in A; the fold curve is where one of its roots also solves G = 0.
    let c = 0.75 * gamma;
    let w = 1.0 - omega * omega;
    let q = 4.0 * zeta * zeta * omega * omega;
    // G'(A) = 3 c^2 A^2 + 4 c w A + w^2 + q.
    let disc = (4.0 * c * w).powi(2) - 12.0 * c * c * (w * w + q);
    if disc < 0.0 {
        return f64::INFINITY;
    }
    [1.0, -1.0]
        .iter()
        .map(|s| {
            let a = (-4.0 * c * w + s * disc.sqrt()) / (6.0 * c * c);
            let g = a * ((w + c * a).powi(2) + q) - f * f;
            g.abs() / (f * f)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_duffing_fold_curve_ends_in_the_closed_form_cusp() {
    let (zeta, gamma) = (0.05, 0.1);
    let problem = HbProblem::new(&Duffing, 1)
        .unwrap()
        .with_parameter("Omega", 0.5)
        .unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let f = problem.parameter_index("F").unwrap();
    let branch = continuation(
        &problem,
        &ContinuationOptions::new(omega, 0.5, 2.5),
        None,
        &mut |_, _| true,
    )
    .unwrap();
    let fold = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::Fold)
        .expect("the curve folds");
    let curve = track_fold(
        &problem,
        fold,
        &TrackOptions::new(omega, (0.5, 2.5), f, (0.05, 1.0)),
    )
    .unwrap();
    assert!(curve.points.len() > 20, "{} points", curve.points.len());
    // Every point lies on the closed-form fold curve.
    for p in &curve.points {
        let off = on_fold_curve(zeta, gamma, p.parameter, p.second);
        assert!(
            off < 1e-8,
            "(Omega, F) = ({}, {}) is {off:.1e} off",
            p.parameter,
            p.second
        );
    }
    // One cusp, where the closed form puts it.
    let (omega_c, f_c) = cusp_closed_form(zeta, gamma);
    assert_eq!(
        curve.cusps.len(),
        1,
        "{:?}",
        curve
            .cusps
            .iter()
            .map(|c| (c.parameter, c.second))
            .collect::<Vec<_>>()
    );
    let cusp = &curve.cusps[0];
    assert!(
        (cusp.parameter - omega_c).abs() < 1e-9 && (cusp.second - f_c).abs() < 1e-9,
        "cusp at ({}, {}), closed form ({omega_c}, {f_c})",
        cusp.parameter,
        cusp.second
    );
}
