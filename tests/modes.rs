//! Nonlinear modes (`hb::branch::modes`) against independent references computed here: the
//! conservative Duffing backbone in closed form (complete elliptic integral by the AGM), the
//! linear modes of two masses and a time integration of the two-dof cubic structure over
//! the period found, and the extended periodic motion of damped structures against the
//! complex eigenvalues of the quadratic eigenproblem and the energy balance of a Duffing
//! oscillator with viscous damping.

use std::f64::consts::PI;

use hb::branch::modes::{nonlinear_modes, ModeBranch, ModeOptions};
use hb::systems::mechanical::{Element, Matrix, MechanicalSystem};
use hb::time::shooting::monodromy;
use hb::{simulate, BranchEnd, FirstOrder, HbProblem, SimulationOptions};
use num_complex::Complex64;

fn rows(r: &[&[f64]]) -> Matrix {
    Matrix::dense(
        r.iter()
            .map(|x| x.iter().map(|&v| v.into()).collect())
            .collect(),
    )
}

/// `q'' + 2 zeta q' + q + k3 q^3 = 0` (forced by `F cos(Omega t)`, which modes ignore).
fn duffing(k3: f64, zeta: f64) -> MechanicalSystem {
    MechanicalSystem::builder("duffing")
        .dofs(["q"])
        .parameter("F", 0.3)
        .parameter("Omega", 1.2)
        .mass(Matrix::identity(1))
        .stiffness(rows(&[&[1.0]]))
        .damping(rows(&[&[2.0 * zeta]]))
        .element(Element::cubic_spring(["q"], k3))
        .forcing("q", "F*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap()
}

/// The complete elliptic integral of the first kind `K(m)`, `m = k^2`, by the
/// arithmetic-geometric mean: `K = pi / (2 AGM(1, sqrt(1 - m)))`.
fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    PI / (2.0 * a)
}

/// The angular frequency of `q'' + q + k3 q^3 = 0` with amplitude `a`: `q = a cn(w t, m)`,
/// `w^2 = 1 + k3 a^2`, `m = k3 a^2 / (2 (1 + k3 a^2))`, period `4 K(m) / w`.
fn duffing_frequency(k3: f64, a: f64) -> f64 {
    let w = (1.0 + k3 * a * a).sqrt();
    let m = k3 * a * a / (2.0 * (1.0 + k3 * a * a));
    2.0 * PI / (4.0 * elliptic_k(m) / w)
}

fn modes(sys: &MechanicalSystem, h: usize, options: &ModeOptions) -> ModeBranch {
    let view = FirstOrder::new(sys);
    let problem = HbProblem::new(&view, h).unwrap();
    nonlinear_modes(&problem, options, &mut |_| true).unwrap()
}

#[test]
fn the_conservative_duffing_backbone_is_the_elliptic_closed_form() {
    let k3 = 1.0;
    let sys = duffing(k3, 0.0);
    let branch = modes(&sys, 25, &ModeOptions::new(1, 0, 0.01, 2.0));
    assert!(branch.conservative);
    assert_eq!(branch.end, BranchEnd::ReachedEnd);
    assert!(branch.points.len() > 10);
    let last = branch.points.last().unwrap();
    assert!((last.amplitude - 2.0).abs() < 1e-12);
    let mut worst: f64 = 0.0;
    for p in &branch.points {
        let a = p.amplitude;
        worst = worst.max((p.frequency() - duffing_frequency(k3, a)).abs());
        // The amplitude is the maximum of q over the period.
        let (_, max) = p.orbit.extremes(0);
        assert!((max - a).abs() < 1e-10, "max {max} at a = {a}");
        // xi = 0 and the energy a^2 / 2 + k3 a^4 / 4 of the orbit.
        assert!(p.xi.abs() < 1e-12, "xi = {}", p.xi);
        let e = 0.5 * a * a + 0.25 * k3 * a.powi(4);
        assert!((p.energy.unwrap() - e).abs() < 1e-10 * (1.0 + e));
        // Every orbit of a one-dof conservative oscillator is (neutrally) stable.
        let st = p.stability.as_ref().unwrap();
        assert!(st.stable, "{:?}", st);
    }
    assert!(worst < 1e-8, "worst frequency error {worst}");
    // At a = 2 the frequency is well away from the linear one: a real test of the backbone.
    assert!(last.frequency() > 1.9, "{}", last.frequency());
}

#[test]
fn a_damped_duffing_oscillator_has_constant_xi_and_the_conservative_backbone() {
    // q'' + 2 zeta0 q' + q + k3 q^3 = 0: a periodic motion of the extended system
    // q'' + (2 zeta0 - xi) q' + ... exists only where the energy balance over a period,
    // (2 zeta0 - xi) * integral q'^2 = 0, holds: xi = 2 zeta0 at every amplitude, the
    // remaining motion is the conservative Duffing orbit, and D omega = zeta0.
    let (k3, zeta0) = (0.5, 0.03);
    let sys = duffing(k3, zeta0);
    let branch = modes(&sys, 25, &ModeOptions::new(1, 0, 0.01, 2.5));
    assert!(!branch.conservative);
    assert_eq!(branch.end, BranchEnd::ReachedEnd);
    for p in &branch.points {
        assert!((p.xi - 2.0 * zeta0).abs() < 1e-10, "xi = {}", p.xi);
        assert!((p.damping() * p.frequency() - zeta0).abs() < 1e-10);
        let w = duffing_frequency(k3, p.amplitude);
        assert!((p.frequency() - w).abs() < 1e-8, "{} vs {w}", p.frequency());
        assert!(p.stability.is_none());
    }
}

/// Two unit masses, springs 1-1-1, a cubic spring `k3 q1^3`, forcing on q1 (ignored here).
fn two_dof(k3: f64, rayleigh: (f64, f64)) -> MechanicalSystem {
    MechanicalSystem::builder("two_dof")
        .dofs(["q1", "q2"])
        .parameter("F", 0.1)
        .parameter("Omega", 1.0)
        .mass(Matrix::identity(2))
        .stiffness(rows(&[&[2.0, -1.0], &[-1.0, 2.0]]))
        .rayleigh(rayleigh.0, rayleigh.1)
        .element(Element::cubic_spring(["q1"], k3))
        .forcing("q1", "F*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap()
}

#[test]
fn the_two_dof_backbones_start_at_the_linear_modes_and_are_periodic_orbits() {
    let sys = two_dof(0.5, (0.0, 0.0));
    for (mode, w0) in [(1, 1.0), (2, 3.0f64.sqrt())] {
        let branch = modes(&sys, 15, &ModeOptions::new(mode, 0, 1e-6, 1.0));
        assert_eq!(branch.end, BranchEnd::ReachedEnd);
        // At q1 = 1e-6 the cubic shifts the frequency by about 3/8 k3 a^2 ~ 2e-13.
        let first = &branch.points[0];
        assert!(
            (first.frequency() - w0).abs() < 1e-10,
            "mode {mode}: {} vs {w0}",
            first.frequency()
        );
        // The linear shape (1, +-1) at small amplitude.
        let (c1, _) = first.orbit.harmonic(0, 1).unwrap();
        let (c2, _) = first.orbit.harmonic(1, 1).unwrap();
        let sign = if mode == 1 { 1.0 } else { -1.0 };
        assert!((c2 / c1 - sign).abs() < 1e-6, "mode {mode}: {}", c2 / c1);
        // At q1 = 1 the orbit is a periodic orbit of the conservative structure: integrate
        // it from its state at t = 0 over the period found.
        let last = branch.points.last().unwrap();
        assert!(last.frequency() > w0 + 0.01, "mode {mode} barely hardens");
        let view = FirstOrder::new(&sys);
        let mut p = hb::Mechanical::info(&sys).defaults();
        p[0] = 0.0; // F = 0: the free structure
        let x0: Vec<f64> = (0..2)
            .map(|i| last.orbit.eval(i, 0.0, 0))
            .chain((0..2).map(|i| last.orbit.eval(i, 0.0, 1)))
            .collect();
        let period = 2.0 * PI / last.frequency();
        let traj = simulate(
            &view,
            &p,
            &x0,
            &[],
            0.0,
            period,
            period / 1000.0,
            &SimulationOptions::default(),
        )
        .unwrap();
        let end = traj.values.last().unwrap();
        let gap = x0
            .iter()
            .zip(end)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(gap < 1e-8, "mode {mode}: the orbit misses itself by {gap}");
        // Halfway through, the simulated q1 is the HB orbit's.
        let mid = traj.values[500][0];
        assert!((mid - last.orbit.eval(0, 0.5 * period, 0)).abs() < 1e-8);
        // Stability: the monodromy matrix of the same orbit by integration. Its two
        // multipliers nearest 1 (phase and family) aside, the other two are Hill's.
        let mono = monodromy(&view, &p, &x0, 0.0, period, &SimulationOptions::default()).unwrap();
        let others = |mut mus: Vec<Complex64>| {
            mus.sort_by(|a, b| (a - 1.0).norm().total_cmp(&(b - 1.0).norm()));
            let mut rest = mus.split_off(2);
            rest.sort_by(|a, b| a.im.total_cmp(&b.im));
            rest
        };
        let st = last.stability.as_ref().unwrap();
        let (hill, shot) = (
            others(st.multipliers.clone()),
            others(mono.multipliers.clone()),
        );
        for (h, s) in hill.iter().zip(&shot) {
            assert!(
                (h - s).norm() < 1e-6,
                "mode {mode}: Hill {h} vs monodromy {s}"
            );
        }
        let unstable = shot.iter().any(|m| m.norm() > 1.0 + 1e-6);
        assert_eq!(st.stable, !unstable, "mode {mode}: {shot:?}");
    }
}

/// The eigenvalues of `lambda^2 M + lambda D + K` (2 x 2) as those of the companion matrix
/// `[[0, I], [-M^-1 K, -M^-1 D]]`, by faer.
fn quadratic_eigenvalues(m: [f64; 2], d: [[f64; 2]; 2], k: [[f64; 2]; 2]) -> Vec<Complex64> {
    let a = faer::Mat::<f64>::from_fn(4, 4, |i, j| match (i, j) {
        (0, 2) | (1, 3) => 1.0,
        (2 | 3, 0 | 1) => -k[i - 2][j] / m[i - 2],
        (2 | 3, 2 | 3) => -d[i - 2][j - 2] / m[i - 2],
        _ => 0.0,
    });
    a.eigenvalues()
        .unwrap()
        .into_iter()
        .map(|z| Complex64::new(z.re, z.im))
        .collect()
}

#[test]
fn at_small_amplitude_the_extended_periodic_motion_is_the_damped_linear_mode() {
    // Rayleigh damping D = 0.04 M + 0.02 K: each mode's complex eigenvalue lambda gives the
    // natural frequency |lambda| and damping ratio -Re(lambda) / |lambda|.
    let (alpha, beta) = (0.04, 0.02);
    let sys = two_dof(0.5, (alpha, beta));
    let k = [[2.0, -1.0], [-1.0, 2.0]];
    let d = [[alpha + 2.0 * beta, -beta], [-beta, alpha + 2.0 * beta]];
    let mut lambdas: Vec<Complex64> = quadratic_eigenvalues([1.0, 1.0], d, k)
        .into_iter()
        .filter(|l| l.im > 0.0)
        .collect();
    lambdas.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    assert_eq!(lambdas.len(), 2);
    for (mode, lambda) in [(1, lambdas[0]), (2, lambdas[1])] {
        let branch = modes(&sys, 9, &ModeOptions::new(mode, 0, 1e-6, 0.5));
        assert!(!branch.conservative);
        let first = &branch.points[0];
        let (w, zeta) = (lambda.norm(), -lambda.re / lambda.norm());
        assert!((first.frequency() - w).abs() < 1e-8, "mode {mode}");
        assert!((first.damping() - zeta).abs() < 1e-8, "mode {mode}");
        // Larger amplitudes harden the mode (a check of direction only).
        let last = branch.points.last().unwrap();
        assert!(last.frequency() > w);
    }
}

#[test]
fn a_dof_that_does_not_move_in_the_mode_and_a_missing_mode_are_refused() {
    // A diagonal structure: its second mode does not move q1.
    let sys = MechanicalSystem::builder("diagonal")
        .dofs(["q1", "q2"])
        .mass(Matrix::identity(2))
        .stiffness(rows(&[&[1.0, 0.0], &[0.0, 5.0]]))
        .autonomous()
        .build()
        .unwrap();
    let view = FirstOrder::new(&sys);
    let problem = HbProblem::new(&view, 5).unwrap();
    let run = |o: ModeOptions| nonlinear_modes(&problem, &o, &mut |_| true);
    let node = run(ModeOptions::new(2, 0, 0.1, 1.0)).unwrap_err();
    assert!(
        node.is_input() && node.to_string().contains("does not move"),
        "{node}"
    );
    let missing = run(ModeOptions::new(3, 0, 0.1, 1.0)).unwrap_err();
    assert!(
        missing.is_input() && missing.to_string().contains("mode 3"),
        "{missing}"
    );
    let backwards = run(ModeOptions::new(1, 0, 1.0, 0.5)).unwrap_err();
    assert!(backwards.is_input(), "{backwards}");
    // A linear structure's mode 1 at q1: frequency 1 at every amplitude.
    let b = run(ModeOptions::new(1, 0, 0.1, 1.0)).unwrap();
    assert!(b.points.iter().all(|p| (p.frequency() - 1.0).abs() < 1e-12));
}

#[test]
fn the_damped_mode_predicts_the_energy_lost_in_one_period_of_free_decay() {
    // D = 0.02 K (the example's). Start the damped structure, unforced, from the extended
    // periodic motion's state at t = 0 and integrate one period. The mode dissipates
    // P = xi * integral v^T M v dt per period at energy E0; with that relative rate held over
    // the period the energy decays as E0 exp(-P / E0), the loss the integration must show
    // (up to the change of the rate with amplitude within one period).
    let sys = two_dof(0.5, (0.0, 0.02));
    let branch = modes(&sys, 15, &ModeOptions::new(1, 0, 0.01, 1.0));
    let last = branch.points.last().unwrap();
    let energy = |x: &[f64]| {
        let (q1, q2, v1, v2) = (x[0], x[1], x[2], x[3]);
        0.5 * (v1 * v1 + v2 * v2)
            + 0.5 * (2.0 * q1 * q1 - 2.0 * q1 * q2 + 2.0 * q2 * q2)
            + 0.125 * q1.powi(4)
    };
    let x0: Vec<f64> = (0..2)
        .map(|i| last.orbit.eval(i, 0.0, 0))
        .chain((0..2).map(|i| last.orbit.eval(i, 0.0, 1)))
        .collect();
    assert!((energy(&x0) - last.energy.unwrap()).abs() < 1e-12);
    let period = 2.0 * PI / last.frequency();
    let view = FirstOrder::new(&sys);
    let mut p = hb::Mechanical::info(&sys).defaults();
    p[0] = 0.0;
    let traj = simulate(
        &view,
        &p,
        &x0,
        &[],
        0.0,
        period,
        period / 2000.0,
        &SimulationOptions::default(),
    )
    .unwrap();
    let lost = energy(&x0) - energy(traj.values.last().unwrap());
    // integral of v^T M v over the mode's period (M = I), trapezoidal on a periodic integrand.
    let n = 4000;
    let kinetic: f64 = (0..n)
        .map(|j| {
            let t = period * j as f64 / n as f64;
            (0..2)
                .map(|i| last.orbit.eval(i, t, 1).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>()
        * period
        / n as f64;
    let e0 = energy(&x0);
    let predicted = e0 * (1.0 - (-last.xi * kinetic / e0).exp());
    let relative = (lost - predicted).abs() / lost;
    assert!(relative < 0.01, "lost {lost}, predicted {predicted}");
}
