//! Branch switching and two-parameter continuation on AUTONOMOUS branches (limit cycles,
//! `omega` unknown, the phase condition):
//!
//! - the fold of cycles of the normal form x' = x q - y, y' = y q + x, q = mu + b r^2 - r^4
//!   (r^2 = x^2 + y^2), whose cycles are the circles r^2 = s with mu + b s - s^2 = 0 and
//!   omega = 1, so that its folds lie exactly on mu = -b^2 / 4 with r^2 = b / 2, tracked in
//!   (mu, b) against that closed form;
//! - the first period doubling of the Rossler system x' = -y - z, y' = x + a y,
//!   z' = b + z (x - c) (a = b = 0.2) in c, against the root of shooting's multiplier at -1,
//!   the doubled-period branch switched to there against shooting over 2T, and the
//!   period-doubling curve in (c, a) against shooting's multiplier.

use std::sync::LazyLock;

use hb::branch::switch::switch_start;
use hb::branch::track::{track_fold, TrackOptions};
use hb::time::shooting::{shoot_autonomous, ShootingOptions};
use hb::{
    continuation, continuation_from, ContinuationOptions, Dynamics, EventKind, FrequencyKind,
    HbProblem, Orbit, Parameter, SystemInfo,
};

/// x' = x q - y, y' = y q + x with q = mu + b r^2 - r^4.
struct CycleFold;

static CYCLE_FOLD: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "cycle_fold",
        ["x", "y"],
        vec![
            Parameter::new("mu", 0.5, "linear growth"),
            Parameter::new("b", 1.0, "cubic growth"),
        ],
        FrequencyKind::Autonomous,
    )
    .with_polynomial_degree(Some(5))
});

impl Dynamics for CycleFold {
    fn info(&self) -> &SystemInfo {
        &CYCLE_FOLD
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let s = x[0] * x[0] + x[1] * x[1];
        let q = p[0] + p[1] * s - s * s;
        out[0] = x[0] * q - x[1];
        out[1] = x[1] * q + x[0];
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
        let s = x[0] * x[0] + x[1] * x[1];
        let q = p[0] + p[1] * s - s * s;
        // dq/dx_i = 2 x_i (b - 2 s); the dense pattern is row-major.
        let dq = |i: usize| 2.0 * x[i] * (p[1] - 2.0 * s);
        v[0] = q + x[0] * dq(0);
        v[1] = x[0] * dq(1) - 1.0;
        v[2] = x[1] * dq(0) + 1.0;
        v[3] = q + x[1] * dq(1);
    }
}

/// The Rossler system x' = -y - z, y' = x + a y, z' = b + z (x - c).
struct Rossler;

static ROSSLER: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "rossler",
        ["x", "y", "z"],
        vec![
            Parameter::new("a", 0.2, ""),
            Parameter::new("b", 0.2, ""),
            Parameter::new("c", 2.5, ""),
        ],
        FrequencyKind::Autonomous,
    )
    .with_polynomial_degree(Some(2))
});

impl Dynamics for Rossler {
    fn info(&self) -> &SystemInfo {
        &ROSSLER
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = -x[1] - x[2];
        out[1] = x[0] + p[0] * x[1];
        out[2] = p[1] + x[2] * (x[0] - p[2]);
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
        let rows = [
            [0.0, -1.0, -1.0],
            [1.0, p[0], 0.0],
            [x[2], 0.0, x[0] - p[2]],
        ];
        for (i, row) in rows.iter().enumerate() {
            v[3 * i..3 * i + 3].copy_from_slice(row);
        }
    }
}

/// The state of `orbit` at its maximum of x (where x' = 0: shooting's phase condition with
/// phase state 0) and the time there: the best of a fine grid, refined by Newton on x' = 0.
fn at_max_x(orbit: &Orbit) -> (Vec<f64>, f64) {
    let period = orbit.period();
    let n = 4000;
    let mut t = (0..n)
        .map(|k| period * k as f64 / n as f64)
        .max_by(|a, b| orbit.eval(0, *a, 0).total_cmp(&orbit.eval(0, *b, 0)))
        .unwrap_or(0.0);
    for _ in 0..20 {
        t -= orbit.eval(0, t, 1) / orbit.eval(0, t, 2);
    }
    ((0..orbit.dim()).map(|i| orbit.eval(i, t, 0)).collect(), t)
}

/// Shooting from `orbit`'s state at its maximum of x with its period (times `periods`):
/// the converged start, the period and the multiplier nearest -1.
fn shoot_from(p: &[f64], orbit: &Orbit, periods: f64) -> (Vec<f64>, f64, f64) {
    let (x0, _) = at_max_x(orbit);
    let shot = shoot_autonomous(
        &Rossler,
        p,
        &x0,
        periods * orbit.period(),
        0,
        &ShootingOptions::default(),
    )
    .unwrap();
    let near_minus_one = shot
        .monodromy
        .multipliers
        .iter()
        .filter(|m| m.im.abs() < 1e-9)
        .map(|m| m.re)
        .min_by(|a, b| (a + 1.0).abs().total_cmp(&(b + 1.0).abs()))
        .unwrap_or(f64::NAN);
    (shot.x0, shot.period, near_minus_one)
}

#[test]
fn the_fold_of_cycles_follows_mu_equal_minus_b_squared_over_four() {
    let problem = HbProblem::new(&CycleFold, 3)
        .unwrap()
        .with_frequency_guess(1.0)
        .unwrap();
    let mu = problem.parameter_index("mu").unwrap();
    let b = problem.parameter_index("b").unwrap();
    let opts = ContinuationOptions {
        step: Some(0.02),
        ..ContinuationOptions::new(mu, 0.5, -0.5)
    };
    let branch = continuation(&problem, &opts, None, &mut |_, _| true).unwrap();
    let fold = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::Fold)
        .expect("the cycles fold");
    // b = 1: the fold at mu = -1/4, r^2 = 1/2.
    assert!(
        (fold.parameter + 0.25).abs() < 1e-9,
        "fold at {}",
        fold.parameter
    );
    let curve = track_fold(
        &problem,
        fold,
        &TrackOptions::new(mu, (-2.0, 0.5), b, (0.5, 2.0)),
    )
    .unwrap();
    assert!(curve.points.len() > 20, "{} points", curve.points.len());
    let (lo, hi) = curve
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.second), h.max(p.second))
        });
    assert!(lo < 0.75 && hi > 1.75, "b from {lo} to {hi}");
    for p in &curve.points {
        let off = p.parameter + p.second * p.second / 4.0;
        assert!(
            off.abs() < 1e-9,
            "mu = {}, b = {}: {off:e}",
            p.parameter,
            p.second
        );
        let r = (p.second / 2.0).sqrt();
        let max_x = p.orbit.extremes(0).1;
        assert!(
            (max_x - r).abs() < 1e-9,
            "b = {}: max x {max_x}, r {r}",
            p.second
        );
        assert!(
            (p.orbit.omega() - 1.0).abs() < 1e-9,
            "omega {}",
            p.orbit.omega()
        );
    }
    assert!(curve.cusps.is_empty());
}

/// The Rossler branch in c from 2.5 at H harmonics, and its first period doubling.
fn rossler_branch(h: usize) -> (HbProblem<'static>, usize, hb::Event) {
    let problem = HbProblem::new(&Rossler, h)
        .unwrap()
        .with_frequency_guess(1.0)
        .unwrap();
    let c = problem.parameter_index("c").unwrap();
    let opts = ContinuationOptions {
        step: Some(0.05),
        ..ContinuationOptions::new(c, 2.5, 3.2)
    };
    let branch = continuation(&problem, &opts, None, &mut |_, _| true).unwrap();
    let pd = branch
        .events
        .iter()
        .find(|e| e.kind == EventKind::PeriodDoubling)
        .expect("the Rossler cycle period-doubles")
        .clone();
    (problem, c, pd)
}

/// The c where shooting's multiplier reaches -1, by the secant method from `c0`, shooting
/// from `orbit` at every trial.
fn rossler_pd_by_shooting(p: &[f64], c: usize, c0: f64, orbit: &Orbit) -> f64 {
    let at = |v: f64| {
        let mut q = p.to_vec();
        q[c] = v;
        shoot_from(&q, orbit, 1.0).2 + 1.0
    };
    let (mut c1, mut c2) = (c0 - 1e-3, c0 + 1e-3);
    let (mut g1, mut g2) = (at(c1), at(c2));
    for _ in 0..20 {
        if g2 == g1 || g2.abs() < 1e-13 {
            break;
        }
        let next = c2 - g2 * (c2 - c1) / (g2 - g1);
        (c1, g1) = (c2, g2);
        c2 = next;
        g2 = at(c2);
    }
    c2
}

#[test]
fn the_rossler_doubled_branch_matches_shooting_over_two_periods() {
    let (problem, c, pd) = rossler_branch(40);
    let reference = rossler_pd_by_shooting(&pd.parameters, c, pd.parameter, &pd.orbit);
    assert!(
        (pd.parameter - reference).abs() < 1e-9,
        "HB {}, shooting {reference}",
        pd.parameter
    );

    let start = switch_start(&problem, &pd, c).unwrap();
    assert_eq!(start.problem.basis().harmonics(), 80);
    let sol = &start.solution;
    // The doubled cycle's frequency is near half the old one's.
    assert!((sol.orbit.omega() / (pd.orbit.omega() / 2.0) - 1.0).abs() < 1e-2);
    let c_start = start.problem.parameters()[c];
    let doubled = continuation_from(
        &start.problem,
        sol,
        &ContinuationOptions {
            step: Some(0.02),
            max_points: 200,
            ..ContinuationOptions::new(c, c_start, if c_start > pd.parameter { 3.2 } else { 2.5 })
        },
        &mut |_, _| true,
    )
    .unwrap();
    assert!(doubled.points.len() > 5);
    // At the start and the end of the doubled branch: shooting over two old periods from the
    // HB state at its maximum of x returns to it, with the HB period.
    for point in [&doubled.points[0], doubled.points.last().unwrap()] {
        let (x_hb, t_max) = at_max_x(&point.orbit);
        let (x_shot, period, _) = shoot_from(&point.parameters, &point.orbit, 1.0);
        for (a, b) in x_hb.iter().zip(&x_shot) {
            assert!(
                (a - b).abs() < 1e-8,
                "c = {}: HB {x_hb:?}, shooting {x_shot:?}",
                point.parameter
            );
        }
        assert!((period - point.orbit.period()).abs() < 1e-8 * period);
        let half: Vec<f64> = (0..3)
            .map(|i| point.orbit.eval(i, t_max + point.orbit.period() / 2.0, 0))
            .collect();
        let gap = x_hb
            .iter()
            .zip(&half)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if point.parameter > pd.parameter + 0.1 {
            assert!(gap > 1e-2, "c = {}: x(T/2) - x(0) = {gap}", point.parameter);
        }
    }
}

#[test]
fn the_rossler_period_doubling_curve_has_a_multiplier_at_minus_one() {
    // H = 24: the tracked system is dense (one bordered solve per unknown for its last row).
    let (problem, c, pd) = rossler_branch(24);
    let a = problem.parameter_index("a").unwrap();
    let t0 = std::time::Instant::now();
    let curve = track_fold(
        &problem,
        &pd,
        &TrackOptions {
            step: Some(0.02),
            ..TrackOptions::new(c, (2.0, 4.0), a, (0.19, 0.21))
        },
    )
    .unwrap();
    eprintln!("{} points in {:?}", curve.points.len(), t0.elapsed());
    assert!(curve.points.len() > 5, "{} points", curve.points.len());
    let (lo, hi) = curve
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.second), h.max(p.second))
        });
    assert!(lo < 0.195 && hi > 0.205, "a from {lo} to {hi}");
    // Shooting from every fifth point (and the last) finds a multiplier within 1e-6 of -1.
    let last = curve.points.len() - 1;
    for (k, p) in curve.points.iter().enumerate() {
        if k % 5 != 0 && k != last {
            continue;
        }
        let (_, period, mu) = shoot_from(&p.parameters, &p.orbit, 1.0);
        assert!(
            (mu + 1.0).abs() < 1e-6,
            "(c, a) = ({}, {}): multiplier {mu}",
            p.parameter,
            p.second
        );
        assert!((period - p.orbit.period()).abs() < 1e-8 * period);
    }
}
