//! As H grows, the HB solutions converge to the true periodic orbit, computed here by an
//! accurate time integration (DOP853 at 1e-12) from rest until the transient has died.

use hb::systems::{Duffing, Sleigh};
use hb::time::measure::last_period;
use hb::{simulate, Dynamics, HbProblem, SimulationOptions, Trajectory};

const SAMPLES: usize = 128;

/// Integrates `periods` forcing periods from rest, `SAMPLES` outputs per period.
fn settle(system: &dyn Dynamics, p: &[f64], omega: f64, periods: usize) -> Trajectory {
    let period = 2.0 * std::f64::consts::PI / omega;
    let n_aux = hb::model::simulation::auxiliary_names(system).len();
    simulate(
        system,
        p,
        &vec![0.0; system.info().dim()],
        &vec![0.0; n_aux],
        0.0,
        periods as f64 * period,
        period / SAMPLES as f64,
        &SimulationOptions::default(),
    )
    .unwrap()
}

/// Largest difference between HB coefficients and the simulated last period's, over the
/// states' means and harmonics 1..=4.
fn coefficient_error(sol: &hb::HbSolution, traj: &Trajectory) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..sol.orbit.dim() {
        let m = last_period(traj, i, SAMPLES, 4).unwrap();
        worst = worst.max((sol.orbit.mean(i) - m.mean).abs());
        for (k, c, s) in m.harmonics {
            let (hc, hs) = sol.orbit.harmonic(i, k).unwrap_or((0.0, 0.0));
            worst = worst.max((hc - c).abs()).max((hs - s).abs());
        }
    }
    worst
}

#[test]
fn sleigh_converges_to_the_simulated_limit_cycle() {
    let p: Vec<f64> = Sleigh
        .info()
        .parameters()
        .iter()
        .map(|p| p.default)
        .collect();
    // The slowest transient decays like exp(-m b u_c t / alpha) ~ exp(-0.25 t): 160 periods
    // leave nothing above 1e-100.
    let periods = 160;
    let traj = settle(&Sleigh, &p, 1.0, periods);
    let period = 2.0 * std::f64::consts::PI;
    let n = traj.values.len();
    let (last, prev) = (&traj.values[n - 1], &traj.values[n - 1 - SAMPLES]);
    // Auxiliary values follow the states: theta, x, y at indices 2, 3, 4.
    let v_sim = ((last[3] - prev[3]).powi(2) + (last[4] - prev[4]).powi(2)).sqrt() / period;

    let mut errors = Vec::new();
    for h in [2, 4, 6, 10] {
        let sol = HbProblem::new(&Sleigh, h).unwrap().solve(None).unwrap();
        assert!(sol.converged());
        let e = coefficient_error(&sol, &traj);
        let ev = (sol.output("v_net").unwrap() - v_sim).abs();
        errors.push((h, e, ev));
    }
    // The paper's ansatz (H = 2) is off by a few 1e-3; H = 10 agrees to 1e-8 (docs/method.md).
    let (_, e2, ev2) = errors[0];
    assert!(e2 > 1e-4 && ev2 > 1e-5, "{errors:?}");
    let (_, e10, ev10) = errors[3];
    assert!(e10 < 1e-8, "coefficients at H = 10: {errors:?}");
    assert!(ev10 < 1e-8, "v_net at H = 10: {errors:?}");
    // And the error falls monotonically.
    assert!(errors.windows(2).all(|w| w[1].1 < w[0].1), "{errors:?}");
}

#[test]
fn duffing_converges_to_the_simulated_response() {
    let p: Vec<f64> = Duffing
        .info()
        .parameters()
        .iter()
        .map(|p| p.default)
        .collect();
    // zeta = 0.05: transients decay like exp(-0.05 t); 120 periods leave ~1e-16.
    let traj = settle(&Duffing, &p, 1.0, 120);
    let mut errors = Vec::new();
    for h in [1, 3, 5, 9, 15] {
        let sol = HbProblem::new(&Duffing, h).unwrap().solve(None).unwrap();
        assert!(sol.converged(), "H = {h}: {:?}", sol.report);
        errors.push((h, coefficient_error(&sol, &traj)));
    }
    assert!(errors[0].1 > 1e-3, "{errors:?}");
    assert!(errors[4].1 < 1e-8, "{errors:?}");
}
