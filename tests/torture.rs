//! The torture suite (issue 8): what a demanding user would try. Each case either succeeds,
//! checked against an independent reference computed here (shooting, time integration, a
//! brute-force scan, closed-form sums), or fails with the right typed error.
//!
//! Every call into hb runs on its own thread under a hang watchdog ([`guarded`]): a case that
//! panics or does not return within [`WATCHDOG`] fails the test. The assertions run on the
//! test's thread, so an assertion failure is never mistaken for a panic of the code.

use std::f64::consts::PI;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::time::Duration;

use hb::systems::equations::EquationSystem;
use hb::systems::{Duffing, VanDerPol};
use hb::test_models::Drift;
use hb::time::shooting::{shoot_autonomous, shoot_forced, ShootingOptions, ShootingResult};
use hb::{
    continuation, simulate, ContinuationOptions, Dynamics, EventKind, FrequencyKind, HbError,
    HbProblem, NewtonOptions, Orbit, Output, SimulationOptions, StopReason, Workload,
};

/// Generous: every case does a few seconds of work at the test profile's opt-level 1.
const WATCHDOG: Duration = Duration::from_secs(120);

/// Runs `f` on its own thread and returns its result; a panic or no result within
/// [`WATCHDOG`] fails the test with `name`.
fn guarded<T: Send + 'static>(name: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = channel();
    let spawned = std::thread::Builder::new()
        .name(name.to_string())
        .spawn(move || {
            let _ = tx.send(catch_unwind(AssertUnwindSafe(f)));
        });
    let Ok(handle) = spawned else {
        panic!("{name}: the case's thread could not start");
    };
    match rx.recv_timeout(WATCHDOG) {
        Ok(Ok(value)) => {
            let _ = handle.join();
            value
        }
        Ok(Err(payload)) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{name}: hb panicked: {msg}");
        }
        Err(RecvTimeoutError::Timeout) => panic!("{name}: no result within {WATCHDOG:?}"),
        Err(RecvTimeoutError::Disconnected) => panic!("{name}: the case's thread vanished"),
    }
}

/// `det(M - I)` of a 2 x 2 monodromy matrix: `(mu_1 - 1)(mu_2 - 1)`, which changes sign
/// where a multiplier crosses +1 (a fold).
fn det_m_minus_i(r: &ShootingResult) -> f64 {
    let m = &r.monodromy;
    (m.entry(0, 0) - 1.0) * (m.entry(1, 1) - 1.0) - m.entry(0, 1) * m.entry(1, 0)
}

/// The maxima of `v` crossing zero downwards (`x` at a maximum) in a trajectory of a
/// two-state system: `(time, x)` by linear interpolation.
fn maxima_of_x(times: &[f64], values: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for k in 1..values.len() {
        let (a, b) = (values[k - 1][1], values[k][1]);
        if a > 0.0 && b <= 0.0 {
            let s = a / (a - b);
            let t = times[k - 1] + s * (times[k] - times[k - 1]);
            let x = values[k - 1][0] + s * (values[k][0] - values[k - 1][0]);
            out.push((t, x));
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// 1. Van der Pol at mu = 20: a relaxation oscillation, solved from its spec alone.
// ---------------------------------------------------------------------------------------

/// The period of the mu = 20 limit cycle by shooting, from a guess read off a long time
/// integration (no harmonic balance involved).
fn van_der_pol_shooting(mu: f64) -> Result<ShootingResult, HbError> {
    let opts = SimulationOptions::default();
    let traj = simulate(&VanDerPol, &[mu], &[2.0, 0.0], &[], 0.0, 250.0, 0.01, &opts)?;
    let maxima = maxima_of_x(&traj.times, &traj.values);
    let n = maxima.len();
    if n < 2 {
        return Err(HbError::integration(
            hb::Stage::new("the period estimate"),
            "fewer than two maxima",
        ));
    }
    let period = maxima[n - 1].0 - maxima[n - 2].0;
    // The phase condition of state 0: x' = v = 0 at t = 0, a maximum of x.
    shoot_autonomous(
        &VanDerPol,
        &[mu],
        &[maxima[n - 1].1, 0.0],
        period,
        0,
        &ShootingOptions::default(),
    )
}

#[test]
fn van_der_pol_relaxation_at_mu_20() {
    let mu = 20.0;
    // No guess and no frequency guess: the warm start integrates in time and projects.
    let hb = guarded("Van der Pol mu = 20 by HB", move || {
        let problem = HbProblem::new(&VanDerPol, 401)?.with_parameter("mu", mu)?;
        let sol = problem.solve(None)?;
        let max_x = sol.orbit.extremes(0).1;
        let o = &sol.orbit;
        let rms = (o.mean(0).powi(2)
            + o.harmonics(0)
                .map(|(_, c, s)| 0.5 * (c * c + s * s))
                .sum::<f64>())
        .sqrt();
        Ok::<_, HbError>((sol.converged(), o.period(), max_x, rms))
    })
    .expect("the HB solve returns");
    let shot = guarded("Van der Pol mu = 20 by shooting", move || {
        van_der_pol_shooting(mu)
    })
    .expect("shooting converges from the simulated orbit");
    let (converged, period, max_x, rms) = hb;
    println!(
        "Van der Pol mu = 20: HB (H = 401) T = {period:.10}, max x = {max_x:.8}; shooting T = \
         {:.10}, x(0) = {:.8} ({} steps, residual {:.1e})",
        shot.period, shot.x0[0], shot.iterations, shot.residual
    );
    assert!(converged);
    // The HB period converges to the shooting period as 34.6547 (H = 201), 34.68036 (301),
    // 34.682141 (401), 34.682321 (601) against 34.6823233: at H = 401 the truncation error
    // is 1.8e-4 (5.3e-6 relative); 2e-5 relative leaves a margin of almost 4.
    assert!(
        ((period - shot.period) / shot.period).abs() < 2e-5,
        "T = {period} vs {}",
        shot.period
    );
    // The rms of x, an integral like the period: Parseval on the HB coefficients against
    // the trapezoidal rule on the shooting orbit sampled finely.
    let (x0, t) = (shot.x0.clone(), shot.period);
    let traj = guarded("the shooting orbit, sampled", move || {
        let opts = SimulationOptions::default();
        simulate(&VanDerPol, &[mu], &x0, &[], 0.0, t, t / 20000.0, &opts)
    })
    .expect("one period integrates");
    let xs = traj.component(0);
    let rms_shot =
        (xs[..xs.len() - 1].iter().map(|x| x * x).sum::<f64>() / (xs.len() - 1) as f64).sqrt();
    println!("rms x: HB {rms:.10}, shooting {rms_shot:.10}; max x: HB {max_x:.6}");
    // The maximum of x comes right after the fast jump, where the truncated series overshoots:
    // it converges more slowly than the integrals, 2.0623 (H = 201), 2.01408 (401), 2.00841
    // (601), 2.00769 (801) against 2.00779 by shooting. At H = 401 it is 6.3e-3 high.
    assert!(
        (max_x - shot.x0[0]).abs() < 1e-2,
        "{max_x} vs {:?}",
        shot.x0
    );
    // Measured 1.5e-6 apart at H = 401.
    assert!((rms - rms_shot).abs() < 1e-5, "{rms} vs {rms_shot}");
    // Dorodnitsyn's asymptotic period (3 - 2 ln 2) mu + 3 a mu^(-1/3) - (2/3) ln(mu) / mu,
    // a = 2.338107 (the first zero of Ai(-x)), whose truncation is O(1/mu): 34.759 here.
    let a = 2.338107;
    let asymptotic =
        (3.0 - 2.0 * 2f64.ln()) * mu + 3.0 * a * mu.powf(-1.0 / 3.0) - 2.0 / 3.0 * mu.ln() / mu;
    assert!((shot.period - asymptotic).abs() < 0.2, "{asymptotic}");
}

// ---------------------------------------------------------------------------------------
// 2. A branch with six folds: Duffing, strongly forced, through the 5:1 and 3:1
//    superharmonic resonances and the primary one.
// ---------------------------------------------------------------------------------------

/// One fold checked by shooting at the branch points on either side of it.
struct FoldCheck {
    parameter: f64,
    /// `(Omega, det(M - I), |x0 by shooting - x0 by HB|)` before and after.
    sides: [(f64, f64, f64); 2],
}

#[test]
fn duffing_branch_through_six_folds() {
    let checks = guarded("Duffing branch with six folds", || {
        // x'' + 0.1 x' + x + x^3 = 3 cos(Omega t): hardening and strongly forced, so the
        // primary resonance and the odd superharmonic resonances Omega ~ w/3, w/5 (the only
        // ones a symmetric cubic oscillator has) each bend into an S with two folds.
        let problem = HbProblem::new(&Duffing, 41)?
            .with_parameter("F", 3.0)?
            .with_parameter("gamma", 1.0)?
            .with_parameter("zeta", 0.05)?;
        // From Omega = 5.6, above the primary resonance where only one orbit exists, down
        // to 0.33, below the 5:1 resonance; steps of at most 0.1 in arclength do not step
        // over the 5:1 S, 0.004 wide in Omega.
        let mut options = ContinuationOptions::new(problem.parameter_index("Omega")?, 5.6, 0.33);
        options.stability = false;
        options.max_step = Some(0.1);
        let branch = continuation(&problem, &options, None, &mut |_, _| true)?;
        let mut checks = Vec::new();
        for e in branch.events.iter().filter(|e| e.kind == EventKind::Fold) {
            let mut sides = [(0.0, 0.0, 0.0); 2];
            for (side, pt) in sides.iter_mut().zip(&branch.points[e.point..=e.point + 1]) {
                let orbit = &pt.orbit;
                let guess = [orbit.eval(0, 0.0, 0), orbit.eval(1, 0.0, 0)];
                let at = problem.clone().with_parameter("Omega", pt.parameter)?;
                let period = 2.0 * PI / pt.parameter;
                let shot = shoot_forced(
                    &Duffing,
                    at.parameters(),
                    &guess,
                    period,
                    &ShootingOptions::default(),
                )?;
                let dist = (shot.x0[0] - guess[0]).hypot(shot.x0[1] - guess[1]);
                *side = (pt.parameter, det_m_minus_i(&shot), dist);
            }
            checks.push(FoldCheck {
                parameter: e.parameter,
                sides,
            });
        }
        Ok::<_, HbError>((branch.end, branch.points.len(), checks))
    })
    .expect("the branch and the shooting checks run");
    let (end, points, checks) = checks;
    for c in &checks {
        println!(
            "fold at Omega = {:.6}: shooting det(M - I) = {:+.3e} at {:.6} and {:+.3e} at {:.6} \
             (HB orbits within {:.1e} and {:.1e})",
            c.parameter,
            c.sides[0].1,
            c.sides[0].0,
            c.sides[1].1,
            c.sides[1].0,
            c.sides[0].2,
            c.sides[1].2
        );
    }
    println!("{points} points, end {end:?}");
    assert_eq!(end, hb::BranchEnd::ReachedEnd);
    assert_eq!(checks.len(), 6, "two folds per resonance, three resonances");
    for c in &checks {
        // Shooting, an independent method, confirms a multiplier crossing +1 between the two
        // branch points around each fold, on the orbits harmonic balance found there.
        assert!(
            c.sides[0].1 * c.sides[1].1 < 0.0,
            "no sign change of det(M - I) at the fold at {}",
            c.parameter
        );
        for s in &c.sides {
            assert!(s.2 < 1e-5, "the HB orbit at {} is {} off", s.0, s.2);
            assert!(
                (s.0 - c.parameter).abs() < 0.01,
                "{} vs {}",
                s.0,
                c.parameter
            );
        }
    }
    // Where the theory puts them: two near the primary resonance, two at Omega ~ w / 3 and
    // two at Omega ~ w / 5, the same free frequency w ~ 1.9 of this amplitude for both.
    let mut at: Vec<f64> = checks.iter().map(|c| c.parameter).collect();
    at.sort_by(f64::total_cmp);
    assert!(at[0] > 0.35 && at[1] < 0.4, "{at:?}");
    assert!(at[2] > 0.55 && at[3] < 0.7, "{at:?}");
    assert!(at[4] > 1.5 && at[5] < 6.0, "{at:?}");
    let (w5, w3) = (2.5 * (at[0] + at[1]), 1.5 * (at[2] + at[3]));
    assert!((w5 - w3).abs() < 0.1, "5 Omega = {w5}, 3 Omega = {w3}");
}

// ---------------------------------------------------------------------------------------
// 3. A goal out of reach: no solution, and the closest reachable value.
// ---------------------------------------------------------------------------------------

/// `max x` of the periodic orbit of Duffing at parameters `p` with `Omega = omega`, by
/// shooting from `x0` and a finely sampled period; returns it with the orbit's start.
fn shot_max_x(p: &[f64], omega: f64, x0: &[f64]) -> Result<(f64, Vec<f64>), HbError> {
    let mut q = p.to_vec();
    q[hb::systems::duffing::param::OMEGA] = omega;
    let period = 2.0 * PI / omega;
    let shot = shoot_forced(&Duffing, &q, x0, period, &ShootingOptions::default())?;
    let opts = SimulationOptions::default();
    let traj = simulate(
        &Duffing,
        &q,
        &shot.x0,
        &[],
        0.0,
        period,
        period / 4000.0,
        &opts,
    )?;
    let max = traj
        .values
        .iter()
        .map(|v| v[0])
        .fold(f64::NEG_INFINITY, f64::max);
    Ok((max, shot.x0))
}

/// The largest `max x` over `Omega` in `[from, to]`, by brute force: shooting at `count`
/// grid points (the response of this weakly forced oscillator is single-valued, so each shot
/// from the previous orbit finds the one orbit), then a golden-section search by shooting
/// around the best grid point. Returns `(Omega, max x)`.
fn brute_force_peak(p: &[f64], from: f64, to: f64, count: usize) -> Result<(f64, f64), HbError> {
    let h = (to - from) / (count - 1) as f64;
    let mut x0 = vec![0.0, 0.0];
    let mut best = (f64::NEG_INFINITY, 0.0, x0.clone());
    for k in 0..count {
        let omega = from + h * k as f64;
        let (max, start) = shot_max_x(p, omega, &x0)?;
        if max > best.0 {
            best = (max, omega, start.clone());
        }
        x0 = start;
    }
    let (_, centre, x0) = best;
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (centre - h, centre + h);
    for _ in 0..40 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if shot_max_x(p, c, &x0)?.0 > shot_max_x(p, d, &x0)?.0 {
            b = d;
        } else {
            a = c;
        }
    }
    let at = 0.5 * (a + b);
    Ok((at, shot_max_x(p, at, &x0)?.0))
}

#[test]
fn an_unreachable_goal_reports_the_closest_value() {
    let goal = 100.0;
    let found = guarded("Duffing: max(x) = 100", move || {
        // Weak forcing: the response curve has a single smooth peak of about 0.97.
        let problem = HbProblem::new(&Duffing, 9)?.with_parameter("F", 0.1)?;
        let omega = problem.parameter_index("Omega")?;
        let max_x = Output::Max(problem.state_index("x")?);
        let target = problem.solve_target(&[omega], &[(max_x.clone(), goal)], None)?;
        let closest = problem.closest_reachable(omega, &max_x, goal, (0.6, 1.6))?;
        Ok::<_, HbError>((target, closest, problem.parameters().to_vec()))
    })
    .expect("the inverse problem and the search run");
    let (target, closest, p) = found;
    let scan = guarded("brute-force scan by shooting", move || {
        brute_force_peak(&p, 0.6, 1.6, 101)
    })
    .expect("the scan runs");
    println!(
        "goal max(x) = {goal}: not met ({:?} after {} iterations, residual {:.3e}); closest \
         {:.8} at Omega = {:.6}, seen {:?}; brute-force peak {:.8} at Omega = {:.6}",
        target.solution.report.reason,
        target.solution.report.iterations,
        target.solution.report.residual_norm,
        closest.value,
        closest.parameter,
        closest.seen,
        scan.1,
        scan.0
    );
    // Not met, and said so: the iterate is returned with why Newton stopped.
    assert!(!target.converged());
    assert!(!target.solution.report.reason.converged());
    assert!(target.solution.report.residual_norm.is_finite());
    assert!(target
        .solution
        .orbit
        .coefficients()
        .iter()
        .all(|v| v.is_finite()));
    // The closest value is the peak of the response: a branch point, so at most the true
    // peak (plus the HB error, below 1e-9 at H = 9 for this weakly nonlinear orbit) and
    // below it by the curvature times the squared distance to the nearest point (measured
    // 1e-5 relative with the default steps).
    assert!(
        closest.value <= scan.1 + 1e-6,
        "{} > {}",
        closest.value,
        scan.1
    );
    assert!(
        (scan.1 - closest.value) / scan.1 < 1e-4,
        "{} vs {}",
        closest.value,
        scan.1
    );
    assert!((closest.parameter - scan.0).abs() < 0.01);
    assert_eq!(closest.seen.1, closest.value);
}

// ---------------------------------------------------------------------------------------
// 4. A right-hand side that overflows: a typed error naming the state and the sample.
// ---------------------------------------------------------------------------------------

#[test]
fn an_overflowing_rhs_is_a_typed_error_naming_state_and_sample() {
    let (k, omega, samples) = (1000.0, 1.0, 16);
    let result = guarded("exp(k sin(Omega t)) with k = 1000", move || {
        let system = EquationSystem::new(
            "overflow",
            vec!["x".into(), "v".into()],
            [("x", "v"), ("v", "-x - 0.1 * v + exp(k * sin(Omega * t))")],
            vec![("k".into(), k), ("Omega".into(), omega)],
            FrequencyKind::Parameter(1),
        )
        .map_err(|e| e.to_string())?;
        let problem = HbProblem::new(&system, 3)
            .and_then(|p| p.with_samples(samples))
            .map_err(|e| e.to_string())?;
        Ok::<_, String>(problem.solve(None).map(|s| s.orbit.coefficients().to_vec()))
    })
    .expect("the system builds");
    // exp overflows above ln(f64::MAX) = 709.78: the first sample t_j = 2 pi j / (N Omega)
    // with k sin(Omega t_j) above it (j = 3: 1000 sin(3 pi / 8) = 923.9; j = 2 gives 707.1).
    let first = (0..samples)
        .find(|&j| k * (2.0 * PI * j as f64 / samples as f64).sin() > f64::MAX.ln())
        .expect("some sample overflows");
    let t = 2.0 * PI * first as f64 / (samples as f64 * omega);
    match result {
        Err(HbError::NonFinite {
            what,
            state,
            sample,
            time,
        }) => {
            assert_eq!(what, "f");
            assert_eq!(state, "v");
            assert_eq!(sample, first);
            assert!((time - t).abs() < 1e-12, "{time} vs {t}");
        }
        other => panic!("expected HbError::NonFinite, got {other:?}"),
    }

    // A derivative that is 0 / 0 where f is finite: sqrt(x^2 + v^2) at the origin.
    let result = guarded("d sqrt(x^2 + v^2) / dx at 0", || {
        let system = EquationSystem::new(
            "kink",
            vec!["x".into(), "v".into()],
            [
                ("x", "v"),
                ("v", "-x - 0.1 * v - sqrt(x^2 + v^2) + cos(Omega * t)"),
            ],
            vec![("Omega".into(), 1.0)],
            FrequencyKind::Parameter(0),
        )
        .map_err(|e| e.to_string())?;
        let problem = HbProblem::new(&system, 3).map_err(|e| e.to_string())?;
        Ok::<_, String>(problem.solve(None).map(|s| s.converged()))
    })
    .expect("the system builds");
    assert_non_finite_df_dx_of_v_at_sample_0(result);

    // A builtin whose cubic stiffness 3 gamma x^2 overflows as soon as |x| > 1e-154: the
    // first Newton step from zero is the linear response (amplitude about F / (2 zeta) = 10
    // at Omega = 1), where df/dx is infinite at every sample with x != 0; the first, sample 0,
    // is reported (the iterate is not returned: a known limit, docs/reliability.md).
    let result = guarded("Duffing with gamma = 1e308", || {
        let problem = HbProblem::new(&Duffing, 5)?
            .with_parameter("gamma", 1e308)?
            .with_parameter("F", 1.0)?;
        problem.solve(None)
    });
    assert_non_finite_df_dx_of_v_at_sample_0(result);
}

/// `result` is `HbError::NonFinite` in `df/dx` of state `v` at sample 0 (t = 0).
fn assert_non_finite_df_dx_of_v_at_sample_0<T: std::fmt::Debug>(result: Result<T, HbError>) {
    match result {
        Err(HbError::NonFinite {
            what,
            state,
            sample,
            time,
        }) => {
            assert_eq!((what, state.as_str(), sample), ("df/dx", "v", 0));
            assert_eq!(time, 0.0);
        }
        other => panic!("expected HbError::NonFinite in df/dx of v at sample 0, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// 5. Other things a demanding user tries.
// ---------------------------------------------------------------------------------------

/// The HB residual `omega D X - P f(E X, t)` of Duffing by direct sums (no FFT): synthesis
/// and projection with `cos(k tau_j)`, `sin(k tau_j)` on the basis' `N` samples.
fn duffing_residual_norm(orbit: &Orbit, p: &[f64]) -> f64 {
    let basis = orbit.basis();
    let n = basis.samples();
    let omega = orbit.omega();
    let mut r2 = 0.0;
    let samples: Vec<[f64; 2]> = (0..n)
        .map(|j| {
            let tau = 2.0 * PI * j as f64 / n as f64;
            [orbit.eval_tau(0, tau, 0), orbit.eval_tau(1, tau, 0)]
        })
        .collect();
    for (i, sb) in basis.states().iter().enumerate() {
        let f: Vec<f64> = samples
            .iter()
            .enumerate()
            .map(|(j, x)| {
                let mut out = [0.0; 2];
                Duffing.rhs(2.0 * PI * j as f64 / (n as f64 * omega), x, p, &mut out);
                out[i]
            })
            .collect();
        if sb.has_mean {
            let mean = f.iter().sum::<f64>() / n as f64;
            r2 += mean * mean;
        }
        for (k, c, s) in orbit.harmonics(i) {
            let proj = |g: &dyn Fn(f64) -> f64| {
                2.0 / n as f64
                    * f.iter()
                        .enumerate()
                        .map(|(j, v)| v * g(k as f64 * 2.0 * PI * j as f64 / n as f64))
                        .sum::<f64>()
            };
            let (pc, ps) = (proj(&f64::cos), proj(&f64::sin));
            let kw = k as f64 * omega;
            r2 += (kw * s - pc).powi(2) + (-kw * c - ps).powi(2);
        }
    }
    r2.sqrt()
}

#[test]
fn demanding_users() {
    // No periodic solution: a singular Jacobian at the first iteration, reported with the
    // iterate and residual. At X = 0 the residual is -P f = -(mean 1, cos_1 1): norm sqrt 2.
    let drift = guarded("x' = 1 + cos t", || HbProblem::new(&Drift, 4)?.solve(None))
        .expect("a report, not an error");
    assert!(!drift.converged());
    assert_eq!(drift.report.reason, StopReason::SingularJacobian);
    assert!((drift.report.residual_norm - 2f64.sqrt()).abs() < 1e-14);
    assert!(drift.orbit.coefficients().iter().all(|&v| v == 0.0));

    // A Newton that fails from zero, far from the strongly nonlinear orbit: the last iterate
    // and its residual, which matches the residual recomputed by direct sums. (Without the
    // fall-back: with it, the steady state from rest is a start that converges.)
    let stuck = guarded("Duffing, F = 3 at Omega = 0.3, from zero", || {
        let problem = HbProblem::new(&Duffing, 21)?
            .with_parameter("F", 3.0)?
            .with_parameter("gamma", 1.0)?
            .with_parameter("zeta", 0.03)?
            .with_parameter("Omega", 0.3)?
            .with_fallback(false);
        let sol = problem.solve(None)?;
        Ok::<_, HbError>((sol, problem.parameters().to_vec()))
    })
    .expect("a report, not an error");
    let (sol, p) = stuck;
    let direct = duffing_residual_norm(&sol.orbit, &p);
    println!(
        "Duffing from zero: {:?} after {} iterations, residual {:.6e} (direct sums {direct:.6e})",
        sol.report.reason, sol.report.iterations, sol.report.residual_norm
    );
    assert!(!sol.converged(), "{:?}", sol.report);
    assert!(sol.report.residual_norm > NewtonOptions::default().tolerance);
    assert!(sol.orbit.coefficients().iter().all(|v| v.is_finite()));
    assert!(
        (sol.report.residual_norm - direct).abs() <= 1e-9 * (1.0 + direct),
        "{} vs {direct}",
        sol.report.residual_norm
    );

    // A self-excited system without a limit cycle (mu < 0: the origin attracts): the warm
    // start finds no periodic motion and says so, in bounded time.
    let no_cycle = guarded("Van der Pol at mu = -1", || {
        HbProblem::new(&VanDerPol, 5)?
            .with_parameter("mu", -1.0)?
            .solve(None)
            .map(|s| s.converged())
    });
    assert!(
        matches!(no_cycle, Err(HbError::Integration { .. })),
        "{no_cycle:?}"
    );

    // Sizes that cannot fit are refused from the sizes alone.
    let too_big = guarded("Duffing at the largest harmonic count", || {
        let problem = HbProblem::new(&Duffing, hb::spectral::basis::MAX_HARMONICS)?;
        problem.memory_estimate(&Workload::solve())?.check(8 << 30)
    });
    assert!(
        matches!(too_big, Err(HbError::TooLarge { limit, .. }) if limit == 8 << 30),
        "{too_big:?}"
    );

    // Bad numbers are refused where they are given.
    let bad = guarded("NaN parameter, absurd sample count, zero damping", || {
        let p = HbProblem::new(&Duffing, 5)?;
        let newton = NewtonOptions {
            min_damping: 0.0,
            ..NewtonOptions::default()
        };
        Ok::<_, HbError>((
            p.clone().with_parameter("F", f64::NAN).err(),
            p.clone().with_samples(usize::MAX).err(),
            p.clone().with_newton(newton).solve(None).err(),
            p.with_parameter("Omega", 0.0)?.solve(None).err(),
        ))
    })
    .expect("the problem builds");
    for e in [bad.0, bad.1, bad.2, bad.3] {
        assert!(matches!(e, Some(HbError::InvalidInput(_))), "{e:?}");
    }
}
