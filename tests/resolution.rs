//! Resolution: the spectral tail of an orbit, `solve_resolved` raising H until the orbit is
//! resolved, and the fall-back start of a forced solve, against shooting computed here.

use hb::problem::resolve::Resolution;
use hb::systems::equations::EquationSystem;
use hb::time::shooting::{shoot_autonomous, shoot_forced, ShootingOptions};
use hb::{simulate, Dynamics, FallbackMethod, HbProblem, SimulationOptions};

/// The Brusselator x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y at a = 1 and `b`.
fn brusselator(b: f64) -> EquationSystem {
    EquationSystem::builder("brusselator")
        .state("x", "a - (b + 1)*x + x^2*y")
        .state("y", "b*x - x^2*y")
        .parameter("a", 1.0)
        .parameter("b", b)
        .autonomous()
        .build()
        .unwrap()
}

/// The largest value of state 0 along the orbit from `x0` over `period`: the best of 4000
/// samples, refined by golden-section search on a short integration from the sample before
/// it (DOP853 at 1e-12), to about 1e-12.
fn orbit_max(system: &dyn Dynamics, p: &[f64], x0: &[f64], period: f64) -> f64 {
    let opts = SimulationOptions::default();
    let n = 4000;
    let dt = period / n as f64;
    let traj = simulate(system, p, x0, &[], 0.0, period, dt, &opts).unwrap();
    let best = (0..traj.values.len())
        .max_by(|&a, &b| traj.values[a][0].total_cmp(&traj.values[b][0]))
        .unwrap();
    let from = best.saturating_sub(1);
    let start = traj.values[from].clone();
    let at = |s: f64| -> f64 {
        if s <= 0.0 {
            return start[0];
        }
        let t = simulate(system, p, &start, &[], 0.0, s, s, &opts).unwrap();
        t.values.last().unwrap()[0]
    };
    let (mut lo, mut hi) = (0.0, 2.0 * dt);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if at(a) < at(b) {
            lo = a;
        } else {
            hi = b;
        }
    }
    at(0.5 * (lo + hi))
}

#[test]
fn a_brusselator_that_converges_at_h_60_is_not_resolved_and_auto_resolves_it() {
    let system = brusselator(3.0);
    let p = [1.0, 3.0];
    // The reference: the cycle by shooting (from a rough HB orbit's state), its period and
    // the maximum of x over it.
    let rough = HbProblem::new(&system, 20).unwrap().solve(None).unwrap();
    let x0: Vec<f64> = (0..2).map(|i| rough.orbit.eval(i, 0.0, 0)).collect();
    let shot = shoot_autonomous(
        &system,
        &p,
        &x0,
        rough.orbit.period(),
        0,
        &ShootingOptions::default(),
    )
    .unwrap();
    let max_ref = orbit_max(&system, &p, &shot.x0, shot.period);

    // At H = 60 Newton converges to round-off (asked for: from the warm start one iteration
    // already meets the default tolerance 1e-10), but the orbit's maximum is 1e-5 off, and
    // the tail says so.
    let to_round_off = hb::NewtonOptions {
        tolerance: 1e-13,
        ..hb::NewtonOptions::default()
    };
    let fixed = HbProblem::new(&system, 60)
        .unwrap()
        .with_newton(to_round_off)
        .solve(None)
        .unwrap();
    assert!(fixed.converged() && fixed.report.residual_norm < 1e-12);
    let off = (fixed.orbit.extremes(0).1 - max_ref).abs();
    assert!(off > 1e-6, "H = 60 is {off:.1e} off");
    assert!(fixed.orbit.tail() > 1e-6, "tail {:.1e}", fixed.orbit.tail());

    // Automatic resolution from H = 20 meets the tolerance, and the answer is right to it.
    let r = HbProblem::new(&system, 20)
        .unwrap()
        .solve_resolved(None, &Resolution::default(), |_| vec![])
        .unwrap();
    assert!(r.resolved, "history {:?}", r.history);
    assert!(r.tail <= 1e-8, "tail {:.1e}", r.tail);
    let h = r.problem.basis().harmonics();
    assert!(h > 60, "resolved at H = {h}");
    let max = r.solution.orbit.extremes(0).1;
    assert!(
        (max - max_ref).abs() < 1e-8 * max_ref,
        "max x {max} at H = {h}, shooting {max_ref}"
    );
    let t = r.solution.orbit.period();
    assert!(
        (t - shot.period).abs() < 1e-9 * shot.period,
        "T {t}, shooting {}",
        shot.period
    );
    // The history climbs in H and ends where it stopped.
    assert!(r.history.windows(2).all(|w| w[1].0 > w[0].0));
    assert_eq!(r.history.last().map(|&(h, _)| h), Some(h));
}

#[test]
fn the_resolution_stops_at_its_cap_and_says_so() {
    let system = brusselator(3.0);
    let cap = Resolution {
        max_harmonics: 40,
        ..Resolution::default()
    };
    let r = HbProblem::new(&system, 20)
        .unwrap()
        .solve_resolved(None, &cap, |_| vec![])
        .unwrap();
    assert!(!r.resolved);
    assert_eq!(r.problem.basis().harmonics(), 40);
    assert!(r.tail > 1e-8);
}

/// The forced pendulum x'' + 0.1 x' + sin x = 0.3 cos(Omega t).
fn pendulum() -> EquationSystem {
    EquationSystem::builder("pendulum")
        .state("x", "v")
        .state("v", "-0.1*v - sin(x) + 0.3*cos(Omega*t)")
        .parameter("Omega", 0.8)
        .forced_by("Omega")
        .build()
        .unwrap()
}

#[test]
fn a_forced_pendulum_that_newton_cannot_reach_from_rest_falls_back_to_a_steady_state() {
    let system = pendulum();
    let problem = HbProblem::new(&system, 24).unwrap();
    // Newton alone, from the zero orbit, stalls.
    let alone = problem.clone().with_fallback(false).solve(None).unwrap();
    assert!(!alone.converged(), "{:?}", alone.report);
    // With the fall-back (the default) it converges, and says how.
    let sol = problem.solve(None).unwrap();
    assert!(sol.converged(), "{:?}", sol.report);
    let fallback = sol
        .fallback
        .as_ref()
        .expect("the start came from the fall-back");
    assert!(matches!(
        fallback.method,
        FallbackMethod::SteadyState { periods } if periods > 0
    ));
    assert!(fallback.to_string().contains("steady state"), "{fallback}");
    // The orbit is the periodic response: shooting (Newton on the period map, monodromy
    // Jacobian) from the HB state at t = 0 lands within the truncation error of H = 24.
    let x0: Vec<f64> = (0..2).map(|i| sol.orbit.eval(i, 0.0, 0)).collect();
    let period = 2.0 * std::f64::consts::PI / 0.8;
    let shot = shoot_forced(&system, &[0.8], &x0, period, &ShootingOptions::default()).unwrap();
    for (i, (hb, reference)) in x0.iter().zip(&shot.x0).enumerate() {
        assert!(
            (hb - reference).abs() < 1e-10,
            "state {i}: HB {hb} shooting {reference}"
        );
    }
    // and the orbit is the stable one that the motion from rest reaches.
    assert!(shot.monodromy.multipliers.iter().all(|m| m.norm() < 1.0));
}

#[test]
fn an_autonomous_solve_whose_complete_guess_fails_says_the_integration_found_its_start() {
    use hb::systems::van_der_pol::{VanDerPol, PERIOD_MU1};
    // A complete but wrong guess: a tiny circle at five times the frequency. Newton cannot
    // get from there to the cycle; the warm start by integration does.
    let problem = HbProblem::new(&VanDerPol, 25)
        .unwrap()
        .with_frequency_guess(5.0)
        .unwrap();
    let mut guess = vec![0.0; problem.basis().len()];
    guess[problem.basis().state(0).offset] = 1e-3;
    let sol = problem.solve(Some(&guess)).unwrap();
    assert!(sol.converged());
    assert!((sol.orbit.period() / PERIOD_MU1 - 1.0).abs() < 1e-6);
    let fallback = sol
        .fallback
        .as_ref()
        .expect("the start came from the integration");
    assert_eq!(fallback.method, FallbackMethod::Simulation);
    // A guess that works needs no fall-back.
    let good = problem.solve(Some(sol.orbit.coefficients())).unwrap();
    assert!(good.converged() && good.fallback.is_none());
}

#[test]
fn a_branch_raises_h_where_its_orbits_need_it() {
    use hb::systems::van_der_pol::VanDerPol;
    use hb::{continuation_resolved, ContinuationOptions};
    // Van der Pol from mu = 1 to mu = 3 starting at H = 15: the cycle sharpens as mu grows,
    // and H is raised along the way.
    let problem = HbProblem::new(&VanDerPol, 15)
        .unwrap()
        .with_parameter("mu", 1.0)
        .unwrap();
    let mu = problem.parameter_index("mu").unwrap();
    let resolution = Resolution::default();
    let first = problem
        .solve_resolved(None, &resolution, |_| vec![])
        .unwrap();
    let start = first
        .problem
        .clone()
        .with_frequency_guess(first.solution.orbit.omega())
        .unwrap();
    let (branch, raises) = continuation_resolved(
        &start,
        &first.solution,
        &ContinuationOptions::new(mu, 1.0, 3.0),
        &resolution,
        &mut |_, _| true,
    )
    .unwrap();
    assert_eq!(branch.end, hb::BranchEnd::ReachedEnd);
    assert!(!raises.is_empty(), "H was never raised");
    assert!(raises.windows(2).all(|w| w[1].0 > w[0].0));
    let limit = hb::branch::continuation::adaptive::RAISE_FACTOR * resolution.tolerance;
    for p in &branch.points {
        assert!(
            p.orbit.tail() <= limit,
            "tail {:.1e} at mu = {}",
            p.orbit.tail(),
            p.parameter
        );
    }
    // The last point, at mu = 3: the literature's period 8.85909.
    let last = branch.points.last().unwrap();
    assert!((last.parameter - 3.0).abs() < 1e-9);
    assert!(
        (last.orbit.period() - 8.85909).abs() < 2e-5,
        "T = {}",
        last.orbit.period()
    );
    assert!(last.orbit.basis().harmonics() > branch.points[0].orbit.basis().harmonics());
}
