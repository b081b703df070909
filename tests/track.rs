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

#[test]
fn a_period_doubling_curve_keeps_a_multiplier_at_minus_one() {
    use hb::time::shooting::{shoot_forced, ShootingOptions};
    // The two-well Duffing x'' + 0.3 x' - x + x^3 = F cos(Omega t), right well: its branch in
    // F period-doubles near F = 0.2656 at Omega = 1.2; the curve of period doublings in
    // (F, Omega).
    let problem = HbProblem::new(&Duffing, 15)
        .unwrap()
        .with_parameter("alpha", -1.0)
        .unwrap()
        .with_parameter("gamma", 1.0)
        .unwrap()
        .with_parameter("zeta", 0.15)
        .unwrap()
        .with_parameter("Omega", 1.2)
        .unwrap();
    let f = problem.parameter_index("F").unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let mut guess = vec![0.0; problem.basis().len()];
    guess[0] = 1.0;
    let options = ContinuationOptions {
        step: Some(0.005),
        ..ContinuationOptions::new(f, 0.05, 0.45)
    };
    let branch = continuation(&problem, &options, Some(&guess), &mut |_, _| true).unwrap();
    let pd = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::PeriodDoubling)
        .expect("a period doubling");
    let curve = track_fold(
        &problem,
        pd,
        &TrackOptions {
            step: Some(0.01),
            max_points: 40,
            ..TrackOptions::new(f, (0.05, 0.45), omega, (1.1, 1.3))
        },
    )
    .unwrap();
    assert!(curve.points.len() > 10, "{} points", curve.points.len());
    assert!(curve.cusps.is_empty());
    let span = curve
        .points
        .iter()
        .map(|p| p.second)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
            (a.min(w), b.max(w))
        });
    assert!(span.1 - span.0 > 0.1, "Omega spans {span:?}");
    // Shooting (its own Newton on the period map) from the HB state at each fifth point: a
    // multiplier of its monodromy matrix at -1.
    for p in curve.points.iter().step_by(5) {
        let x0 = [p.orbit.eval(0, 0.0, 0), p.orbit.eval(1, 0.0, 0)];
        let shot = shoot_forced(
            &Duffing,
            &p.parameters,
            &x0,
            p.orbit.period(),
            &ShootingOptions::default(),
        )
        .unwrap();
        let nearest = shot
            .monodromy
            .multipliers
            .iter()
            .map(|m| (m + 1.0).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-6,
            "(F, Omega) = ({}, {}): nearest multiplier is {nearest:.1e} from -1",
            p.parameter,
            p.second
        );
    }
}

#[test]
fn a_neimark_sacker_curve_keeps_a_pair_of_multipliers_on_the_unit_circle() {
    use hb::systems::equations::EquationSystem;
    use hb::time::shooting::{shoot_forced, ShootingOptions};
    // The forced Van der Pol oscillator x'' - 0.2 (1 - x^2) x' + x = F cos(Omega t): followed
    // down in F at Omega = 1.15, its forced response loses stability at a Neimark-Sacker point
    // near F = 0.4858 (tests/continuation.rs); the curve of such points in (F, Omega).
    let vdp = EquationSystem::builder("forced-vdp")
        .state("x", "v")
        .state("v", "mu*(1 - x^2)*v - x + F*cos(Omega*t)")
        .parameter("mu", 0.2)
        .parameter("F", 1.0)
        .parameter("Omega", 1.15)
        .forced_by("Omega")
        .build()
        .unwrap();
    let problem = HbProblem::new(&vdp, 15).unwrap();
    let (f, omega) = (1, 2);
    let options = ContinuationOptions {
        step: Some(0.02),
        ..ContinuationOptions::new(f, 1.0, 0.2)
    };
    let branch = continuation(&problem, &options, None, &mut |_, _| true).unwrap();
    let ns = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::NeimarkSacker)
        .expect("a Neimark-Sacker point");
    let curve = track_fold(
        &problem,
        ns,
        &TrackOptions {
            step: Some(0.01),
            max_points: 30,
            ..TrackOptions::new(f, (0.2, 1.0), omega, (1.05, 1.25))
        },
    )
    .unwrap();
    assert!(curve.points.len() > 10, "{} points", curve.points.len());
    for p in curve.points.iter().step_by(5) {
        let x0 = [p.orbit.eval(0, 0.0, 0), p.orbit.eval(1, 0.0, 0)];
        let shot = shoot_forced(
            &vdp,
            &p.parameters,
            &x0,
            p.orbit.period(),
            &ShootingOptions::default(),
        )
        .unwrap();
        let m = &shot.monodromy.multipliers;
        assert!(
            m.iter()
                .all(|mu| ((mu.norm() - 1.0).abs() < 1e-6) && mu.im.abs() > 1e-3),
            "(F, Omega) = ({}, {}): multipliers {m:?}",
            p.parameter,
            p.second
        );
    }
}
