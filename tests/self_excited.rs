//! Van der Pol limit cycles by HB against the literature (mu = 1) and against shooting
//! computed here (mu = 2, 5), and the H each needs for 1e-6 relative accuracy.

use hb::systems::van_der_pol::{VanDerPol, AMPLITUDE_MU1, PERIOD_MU1};
use hb::time::shooting::{shoot_autonomous, ShootingOptions};
use hb::{hill_stability, HbProblem};

fn hb_period_amplitude(mu: f64, h: usize) -> (f64, f64) {
    let sol = HbProblem::new(&VanDerPol, h)
        .unwrap()
        .with_parameter("mu", mu)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!(sol.converged(), "mu = {mu}, H = {h}: {:?}", sol.report);
    (sol.orbit.period(), sol.orbit.extremes(0).1)
}

#[test]
fn mu_1_matches_the_literature() {
    // H = 25 (odd harmonics up to 25, 26 unknowns + omega).
    let (t, a) = hb_period_amplitude(1.0, 25);
    assert!((t / PERIOD_MU1 - 1.0).abs() < 1e-6, "T = {t}");
    assert!((a / AMPLITUDE_MU1 - 1.0).abs() < 1e-6, "amplitude = {a}");
}

/// Shooting from a rough guess, stepping mu up from 1 with a secant predictor.
fn shooting_reference(mu_end: f64) -> (f64, f64) {
    let opts = ShootingOptions::default();
    let mut x = vec![2.0086, 0.0];
    let mut t = 6.6633;
    let (mut prev_x, mut prev_t) = (x.clone(), t);
    let mut mu = 1.0;
    let mut first = true;
    while mu < mu_end + 1e-9 {
        let (gx, gt) = if first {
            (x.clone(), t)
        } else {
            (
                x.iter().zip(&prev_x).map(|(a, b)| 2.0 * a - b).collect(),
                2.0 * t - prev_t,
            )
        };
        let r = shoot_autonomous(&VanDerPol, &[mu], &gx, gt, 0, &opts).unwrap();
        prev_x = std::mem::replace(&mut x, r.x0);
        prev_t = std::mem::replace(&mut t, r.period);
        first = false;
        mu += 0.25;
    }
    // Phase state 0: x' = v = 0 at t = 0, so x0 is the extremum of x, the amplitude.
    (t, x[0].abs())
}

#[test]
fn mu_2_and_5_match_shooting() {
    for (mu, h) in [(2.0, 41), (5.0, 121)] {
        let (ts, as_) = shooting_reference(mu);
        let (t, a) = hb_period_amplitude(mu, h);
        assert!(
            (t / ts - 1.0).abs() < 1e-6,
            "mu = {mu}: HB T = {t}, shooting {ts}"
        );
        assert!(
            (a / as_ - 1.0).abs() < 1e-6,
            "mu = {mu}: HB amplitude {a}, shooting {as_}"
        );
    }
}

#[test]
fn the_trivial_multiplier_is_recognised() {
    let sol = HbProblem::new(&VanDerPol, 25).unwrap().solve(None).unwrap();
    let st = hill_stability(&VanDerPol, &sol.orbit, &sol.parameters).unwrap();
    let i = st.trivial.unwrap();
    assert!((st.multipliers[i] - 1.0).norm() < 1e-8, "{st:?}");
    assert!(st.stable);
    assert_eq!(st.unstable, 0);
}

#[test]
fn mu_10_solves_from_the_spec_alone() {
    // No guess at all: the solve starts from a short time integration.
    let sol = HbProblem::new(&VanDerPol, 151)
        .unwrap()
        .with_parameter("mu", 10.0)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!(sol.converged(), "{:?}", sol.report);
    // Literature (e.g. Strogatz 7.5; relaxation asymptotics): T(10) = 19.08.
    assert!(
        (sol.orbit.period() - 19.08).abs() < 0.01,
        "T = {}",
        sol.orbit.period()
    );
}

/// The Brusselator x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y has its Hopf bifurcation at
/// b = 1 + a^2 (exact): below it the equilibrium (a, b / a) attracts everything and there is no
/// cycle; above it a stable cycle is born.
fn brusselator() -> hb::systems::equations::EquationSystem {
    hb::systems::equations::EquationSystem::builder("brusselator")
        .state("x", "a - (b + 1)*x + x^2*y")
        .state("y", "b*x - x^2*y")
        .parameter("a", 1.0)
        .parameter("b", 1.5)
        .autonomous()
        .build()
        .unwrap()
}

#[test]
fn an_equilibrium_is_not_reported_as_a_limit_cycle() {
    let system = brusselator();
    // Below the Hopf point (b = 1.5 < 2), from a guess near the equilibrium with a small
    // oscillation: Newton collapses the harmonics, which is a failure, not a cycle.
    let problem = HbProblem::new(&system, 5)
        .unwrap()
        .with_frequency_guess(1.0)
        .unwrap();
    let mut guess = vec![0.0; problem.basis().len()];
    let (x, y) = (
        problem.basis().state(0).offset,
        problem.basis().state(1).offset,
    );
    guess[x] = 1.0;
    guess[x + 1] = 0.3;
    guess[y] = 1.5;
    guess[y + 2] = 0.3;
    let err = problem.solve(Some(&guess)).unwrap_err();
    assert!(!err.is_input(), "{err}");
    assert!(err.to_string().contains("equilibrium"), "{err}");
    // Without a guess, the warm start's integration comes to rest: said so, as a failure.
    let err = problem.solve(None).unwrap_err();
    assert!(!err.is_input(), "{err}");
    assert!(
        err.to_string().contains("settled on an equilibrium"),
        "{err}"
    );
    // Above it (b = 2.5), the same start finds the cycle.
    let sol = problem
        .with_parameter("b", 2.5)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!(sol.converged());
    let (lo, hi) = sol.orbit.extremes(0);
    assert!(hi - lo > 0.5, "x spans [{lo}, {hi}]");
}

/// Followed down in b, the Brusselator's cycle (a = 1) shrinks onto the equilibrium at the
/// exact Hopf point b = 1 + a^2 = 2, where the equilibrium's eigenvalues are +- i a: a `hopf`
/// event there, and the branch ends (past the vertex the same cycles would come back).
#[test]
fn a_branch_that_shrinks_onto_an_equilibrium_ends_at_the_hopf_point() {
    use hb::{continuation, BranchEnd, ContinuationOptions, EventKind};
    let system = brusselator();
    let problem = HbProblem::new(&system, 10)
        .unwrap()
        .with_parameter("b", 3.0)
        .unwrap();
    let opts = ContinuationOptions {
        step: Some(0.05),
        ..ContinuationOptions::new(1, 3.0, 1.5)
    };
    let branch = continuation(&problem, &opts, None, &mut |_, _| true).unwrap();
    let last = branch.events.last().expect("an event");
    assert_eq!(last.kind, EventKind::Hopf, "{:?}", branch.events);
    assert!(
        (last.parameter - 2.0).abs() < 1e-9,
        "b_H = {}",
        last.parameter
    );
    assert!(
        (last.orbit.omega() - 1.0).abs() < 1e-9,
        "omega_H = {}",
        last.orbit.omega()
    );
    assert!((last.orbit.mean(0) - 1.0).abs() < 1e-9 && (last.orbit.mean(1) - 2.0).abs() < 1e-9);
    assert_eq!(branch.end, BranchEnd::Hopf(last.parameter));
    // Every point before it is a cycle on the b > 2 side.
    assert!(branch.points.iter().all(|p| p.parameter > 2.0));
}
