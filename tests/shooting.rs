//! Shooting and monodromy matrices of the builtin Van der Pol and Duffing systems: the
//! literature period and amplitude, Liouville's formula for the multipliers, and the
//! autonomous input checks (moved from hb-core's shooting unit tests, which have only the
//! shared linear oscillator, so that the builtins are not written again there).

use std::f64::consts::PI;

use hb::systems::{Duffing, VanDerPol};
use hb::time::shooting::{shoot_autonomous, shoot_forced, ShootingOptions, ShootingResult};
use hb::{simulate, HbError, SimulationOptions, Stage};
use num_complex::Complex64;

/// Shoots Van der Pol at `mu` from a guess; returns the result and the amplitude from a fine
/// simulation of one period.
fn van_der_pol(mu: f64, guess: &[f64], period_guess: f64) -> (ShootingResult, f64) {
    let p = [mu];
    let result = shoot_autonomous(
        &VanDerPol,
        &p,
        guess,
        period_guess,
        0,
        &ShootingOptions::default(),
    )
    .unwrap();
    let dt = result.period / 200_000.0;
    let traj = simulate(
        &VanDerPol,
        &p,
        &result.x0,
        &[],
        0.0,
        result.period,
        dt,
        &SimulationOptions::default(),
    )
    .unwrap();
    // The extremum at t = 0 is x0 itself: take the other one, near T / 2, from the
    // samples strictly inside (T / 4, 3 T / 4), an independent check of the amplitude.
    let amplitude = traj
        .times
        .iter()
        .zip(traj.component(0))
        .filter(|(t, _)| **t > 0.25 * result.period && **t < 0.75 * result.period)
        .fold(0.0f64, |a, (_, x)| a.max(x.abs()));
    (result, amplitude)
}

#[test]
fn van_der_pol_period_and_amplitude_at_mu_1() {
    let (result, sampled_max) = van_der_pol(1.0, &[2.0, 0.0], 6.5);
    let t_ref = 6.6632868593;
    let a_ref = 2.0086198609;
    let amplitude = result.x0[0].abs();
    println!(
        "mu = 1: T = {:.12}, amplitude |x0| = {:.12}, max |x| near T/2 = {:.12}, {} iterations, \
         residual {:e}, multipliers {:?}",
        result.period,
        amplitude,
        sampled_max,
        result.iterations,
        result.residual,
        result.monodromy.multipliers
    );
    assert!(((result.period - t_ref) / t_ref).abs() < 1e-8);
    assert!((amplitude - a_ref).abs() < 1e-7);
    assert!((sampled_max - a_ref).abs() < 1e-7);
    assert!(result.x0[1].abs() < 1e-11);
    // The trivial multiplier of an autonomous orbit, and Liouville for the other one:
    // det M = exp(integral of mu (1 - x^2) dt).
    let mult = &result.monodromy.multipliers;
    assert!(
        (mult[0] - Complex64::new(1.0, 0.0)).norm() < 1e-8,
        "{mult:?}"
    );
    assert!(mult[1].norm() < 1.0);
}

#[test]
fn van_der_pol_periods_at_larger_mu() {
    // Continuation in mu from the mu = 1 orbit, steps of 0.25 with a secant predictor
    // (full Newton steps from the previous orbit alone overshoot by mu = 2), against the
    // literature period at mu = 2, T = 7.629874 (Buonomo, "The periodic solution of van der
    // Pol's equation", SIAM J. Appl. Math. 59 (1998)), and at mu = 5 against harmonic balance
    // (H = 101, an independent method: Fourier collocation, no time stepping), whose period
    // there moves by 3e-11 from H = 101 to 151.
    let hb_period = |mu: f64| {
        let sol = hb::HbProblem::new(&VanDerPol, 101)
            .unwrap()
            .with_parameter("mu", mu)
            .unwrap()
            .solve(None)
            .unwrap();
        assert!(sol.converged(), "HB at mu = {mu}: {:?}", sol.report);
        sol.orbit.period()
    };
    // (step, period, tolerance: the literature's six decimals, HB's convergence)
    let literature = [(4, 7.629874, 2e-6), (16, hb_period(5.0), 1e-8)];
    let mut previous: Option<(f64, f64)> = None;
    let mut current = (2.0, 6.5);
    let mut checked = 0;
    for k in 0..=16 {
        let mu = 1.0 + 0.25 * k as f64;
        let guess = match previous {
            Some(prev) => (2.0 * current.0 - prev.0, 2.0 * current.1 - prev.1),
            None => current,
        };
        let (result, sampled_max) = van_der_pol(mu, &[guess.0, 0.0], guess.1);
        assert!(
            result.residual < 1e-9,
            "mu = {mu}: residual {}",
            result.residual
        );
        // The orbit closes with a trivial multiplier 1 (the phase along the orbit).
        assert!(
            result
                .monodromy
                .multipliers
                .iter()
                .any(|m| (m - 1.0).norm() < 1e-6),
            "mu = {mu}: {:?}",
            result.monodromy.multipliers
        );
        for &(at, period, tolerance) in &literature {
            if k == at {
                assert!(
                    (result.period - period).abs() < tolerance,
                    "mu = {mu}: T = {}, literature {period}",
                    result.period
                );
                // The amplitude |x0| (x0 is on x' = 0) against the extremum near T / 2 of a
                // fine simulation of the orbit.
                assert!(
                    (sampled_max - result.x0[0].abs()).abs() < 1e-5,
                    "mu = {mu}: {sampled_max} vs {}",
                    result.x0[0]
                );
                checked += 1;
            }
        }
        if k > 0 {
            previous = Some(current);
        }
        current = (result.x0[0], result.period);
    }
    assert_eq!(checked, literature.len());
}

#[test]
fn duffing_shooting_converges_and_satisfies_liouville() {
    let sys = Duffing;
    // zeta, gamma, F, Omega and the linear stiffness alpha = 1.
    let p = [0.05, 0.1, 0.5, 1.0, 1.0];
    let t = 2.0 * PI;
    let opts = SimulationOptions::default();
    let transient = simulate(&sys, &p, &[0.0, 0.0], &[], 0.0, 40.0 * t, t, &opts).unwrap();
    let guess = transient.last().unwrap().to_vec();
    let result = shoot_forced(&sys, &p, &guess, t, &ShootingOptions::default()).unwrap();
    let m = &result.monodromy;
    let product = m
        .multipliers
        .iter()
        .fold(Complex64::new(1.0, 0.0), |a, b| a * b);
    let det = m.entry(0, 0) * m.entry(1, 1) - m.entry(0, 1) * m.entry(1, 0);
    let liouville = (-2.0 * p[0] * t).exp();
    println!(
        "Duffing: guess {guess:?}, x0 = {:?}, {} iterations, residual {:e}, multipliers {:?}, \
         product {product}, det {det}, exp(-2 zeta T) = {liouville}, error {:e}",
        result.x0,
        result.iterations,
        result.residual,
        m.multipliers,
        (product - liouville).norm()
    );
    assert!(result.residual <= 1e-11);
    assert!((product - liouville).norm() < 1e-9);
    assert!((det - liouville).abs() < 1e-9);
    // The orbit is stable and the guess was close to it.
    assert!(m.multipliers[0].norm() < 1.0);
    assert!((result.x0[0] - guess[0]).abs() < 1e-3);
}

#[test]
fn autonomous_bad_inputs_are_errors() {
    let shoot = ShootingOptions::default();
    assert!(matches!(
        shoot_autonomous(&VanDerPol, &[1.0], &[2.0, 0.0], 6.6, 2, &shoot),
        Err(HbError::InvalidInput(_))
    ));
    assert!(matches!(
        shoot_forced(&VanDerPol, &[1.0], &[2.0, 0.0], 6.6, &shoot),
        Err(HbError::InvalidInput(_))
    ));
}

#[test]
fn running_out_of_newton_steps_is_no_convergence_not_bad_input() {
    let opts = ShootingOptions {
        max_iterations: 1,
        ..ShootingOptions::default()
    };
    let e = shoot_autonomous(&VanDerPol, &[1.0], &[2.0, 0.0], 6.6, 0, &opts).unwrap_err();
    let HbError::NoConvergence { stage, message } = &e else {
        panic!("expected no convergence, got {e:?}");
    };
    assert_eq!(
        stage,
        &Stage::newton("the autonomous shooting equations", 1)
    );
    assert!(message.starts_with("shooting did not converge in 1 Newton steps"));
    assert!(!e.is_input());
}
