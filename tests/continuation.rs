//! Continuation and stability against independent time-domain references: the Duffing
//! frequency-response curve through its folds, Hill multipliers against monodromy matrices
//! (stable and unstable orbits, and the orbits at a period doubling, a Neimark-Sacker point
//! and two branch points, each with a length check), a period doubling of the two-well
//! Duffing oscillator checked by simulation, and the symmetry-breaking pitchforks of a
//! two-mass structure checked by shooting.

use hb::systems::equations::EquationSystem;
use hb::systems::{Duffing, VanDerPol};
use hb::time::shooting::{monodromy, shoot_forced, ShootingOptions};
use hb::{
    continuation, hill_stability, resume_continuation, simulate, Branch, BranchEnd,
    ContinuationOptions, Dynamics, EventKind, HbProblem, SimulationOptions,
};
use num_complex::Complex64;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn duffing_p(omega: f64) -> Vec<f64> {
    vec![0.05, 0.1, 0.5, omega, 1.0]
}

/// The fold frequency by shooting: unknowns (x0, v0, Omega) with phi_T(x0) = x0 and
/// det(M - I) = 0, Newton with a finite-difference Jacobian, from a starting guess.
fn shooting_fold(x0: [f64; 2], omega0: f64) -> f64 {
    let opts = SimulationOptions::default();
    let g = |z: &[f64; 3]| -> [f64; 3] {
        let t = TWO_PI / z[2];
        let m = monodromy(&Duffing, &duffing_p(z[2]), &z[..2], 0.0, t, &opts).unwrap();
        let a = [
            m.entry(0, 0) - 1.0,
            m.entry(0, 1),
            m.entry(1, 0),
            m.entry(1, 1) - 1.0,
        ];
        [
            m.end_state[0] - z[0],
            m.end_state[1] - z[1],
            a[0] * a[3] - a[1] * a[2],
        ]
    };
    let mut z = [x0[0], x0[1], omega0];
    for _ in 0..30 {
        let r = g(&z);
        if r.iter().map(|v| v.abs()).fold(0.0, f64::max) < 1e-12 {
            break;
        }
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let h = 1e-7 * (1.0 + z[j].abs());
            let (mut zp, mut zm) = (z, z);
            zp[j] += h;
            zm[j] -= h;
            let (rp, rm) = (g(&zp), g(&zm));
            for i in 0..3 {
                jac[i][j] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let mat = faer::Mat::from_fn(3, 3, |i, j| jac[i][j]);
        let rhs = faer::Mat::from_fn(3, 1, |i, _| -r[i]);
        let dz = faer::linalg::solvers::Solve::solve(&mat.partial_piv_lu(), &rhs);
        for i in 0..3 {
            z[i] += dz[(i, 0)];
        }
    }
    z[2]
}

#[test]
fn duffing_response_curve_passes_both_folds() {
    let problem = HbProblem::new(&Duffing, 7)
        .unwrap()
        .with_parameter("Omega", 0.5)
        .unwrap();
    let branch = continuation(
        &problem,
        &ContinuationOptions::new(problem.parameter_index("Omega").unwrap(), 0.5, 2.5),
        None,
        &mut |_, _| true,
    )
    .unwrap();
    assert_eq!(branch.end, hb::BranchEnd::ReachedEnd);
    let folds: Vec<_> = branch
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Fold)
        .collect();
    assert_eq!(folds.len(), 2, "{:?}", branch.events);
    // Between the folds, three solutions coexist, the middle one unstable.
    let omega = 1.3;
    let mut crossings = Vec::new();
    for w in branch.points.windows(2) {
        if (w[0].parameter - omega) * (w[1].parameter - omega) <= 0.0 {
            let amp = |p: &hb::BranchPoint| {
                let x = p.orbit.coefficients();
                (x[1].powi(2) + x[2].powi(2)).sqrt()
            };
            crossings.push((
                amp(&w[0]),
                w[0].stability.as_ref().unwrap().stable && w[1].stability.as_ref().unwrap().stable,
            ));
        }
    }
    assert_eq!(crossings.len(), 3, "{crossings:?}");
    // Hill against monodromy on the unstable middle branch too: every fifth point whose Hill
    // verdict is unstable, a multiplier outside the unit circle both ways. At this branch's
    // H = 7 they agree to about 1e-5 (6e-6 measured next to a fold); at H = 15,
    // `hill_multipliers_agree_with_monodromy` holds them to 1e-6.
    let unstable: Vec<&hb::BranchPoint> = branch
        .points
        .iter()
        .filter(|p| p.stability.as_ref().is_some_and(|s| !s.stable))
        .step_by(5)
        .collect();
    assert!(unstable.len() >= 3, "{} unstable points", unstable.len());
    for p in unstable {
        let hill = &p.stability.as_ref().expect("stability is on").multipliers;
        let x0 = [p.orbit.eval(0, 0.0, 0), p.orbit.eval(1, 0.0, 0)];
        let m = monodromy(
            &Duffing,
            &p.parameters,
            &x0,
            0.0,
            p.orbit.period(),
            &SimulationOptions::default(),
        )
        .unwrap();
        assert!(
            m.multipliers.iter().any(|z| z.norm() > 1.0 + 1e-6),
            "{:?}",
            m.multipliers
        );
        assert_same_multipliers(
            &format!("Omega = {}", p.parameter),
            hill,
            &m.multipliers,
            3e-5,
        );
    }
    let mut by_amp = crossings.clone();
    by_amp.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(by_amp[0].1 && !by_amp[1].1 && by_amp[2].1, "{by_amp:?}");
    // Fold frequencies against shooting with det(M - I) = 0.
    for fold in folds {
        let b = &fold.orbit;
        let x0 = [b.eval(0, 0.0, 0), b.eval(1, 0.0, 0)];
        // A fold is where a Floquet multiplier passes +1: Hill's at the located fold.
        let mu = fold.multiplier.expect("stability is on");
        assert!((mu - 1.0).norm() < 1e-5, "fold multiplier {mu}");
        let reference = shooting_fold(x0, fold.parameter);
        assert!(
            (fold.parameter - reference).abs() < 1e-6,
            "HB fold {} vs shooting {reference}",
            fold.parameter
        );
    }
}

/// Hill multipliers of an HB orbit against the monodromy matrix of a shooting run from it.
fn compare_with_monodromy(system: &dyn Dynamics, problem: &HbProblem, tol: f64) {
    let sol = problem.solve(None).unwrap();
    assert!(sol.converged());
    orbit_against_monodromy(
        system.info().name(),
        system,
        &sol.orbit,
        &sol.parameters,
        tol,
    );
}

/// Hill's multipliers of `orbit` at `p` against the monodromy matrix of a DOP853 run over one
/// period from its start (as many, each to `tol`).
fn orbit_against_monodromy(
    name: &str,
    system: &dyn Dynamics,
    orbit: &hb::Orbit,
    p: &[f64],
    tol: f64,
) {
    let st = hill_stability(system, orbit, p).unwrap();
    let x0: Vec<f64> = (0..system.info().dim())
        .map(|i| orbit.eval(i, 0.0, 0))
        .collect();
    let m = monodromy(
        system,
        p,
        &x0,
        0.0,
        orbit.period(),
        &SimulationOptions::default(),
    )
    .unwrap();
    assert_same_multipliers(name, &st.multipliers, &m.multipliers, tol);
}

/// Hill against monodromy at the period doubling of `period_doubling_is_located_on_the_unit_circle`
/// (H = 20): 7.9e-13 measured; the smooth orbit is converged in H to round-off.
const PD_TOLERANCE: f64 = 1e-10;

/// Hill against monodromy at the Neimark-Sacker point of
/// `neimark_sacker_is_located_on_the_unit_circle` (H = 15): 1.2e-13 measured.
const NS_TOLERANCE: f64 = 1e-10;

/// Hill against monodromy at the branch points of
/// `branch_points_are_symmetry_breaking_pitchforks_as_shooting_shows` (H = 15): 3.1e-10 and
/// 8.0e-10 measured (at H = 7 the truncation leaves 4e-5).
const BP_TOLERANCE: f64 = 1e-8;

/// [`orbit_against_monodromy`] at an event.
fn event_against_monodromy(system: &dyn Dynamics, event: &hb::Event, tol: f64) {
    let name = format!("{:?} at {}", event.kind, event.parameter);
    orbit_against_monodromy(&name, system, &event.orbit, &event.parameters, tol);
}

/// Multipliers sorted by modulus, then imaginary part.
fn sorted(m: &[Complex64]) -> Vec<Complex64> {
    let mut m = m.to_vec();
    let key = |c: &Complex64| (c.norm(), c.im);
    m.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
    m
}

/// Hill's multipliers `hill` and the monodromy matrix's `mono`: as many, and equal to `tol`
/// once sorted by modulus and imaginary part.
fn assert_same_multipliers(name: &str, hill: &[Complex64], mono: &[Complex64], tol: f64) {
    assert_eq!(
        hill.len(),
        mono.len(),
        "{name}: Hill {hill:?} vs monodromy {mono:?}"
    );
    let (a, b) = (sorted(hill), sorted(mono));
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x - y).norm() < tol,
            "{name}: Hill {a:?} vs monodromy {b:?}"
        );
    }
}

#[test]
fn hill_multipliers_agree_with_monodromy() {
    for omega in [0.8, 1.0, 1.3, 2.0] {
        let p = HbProblem::new(&Duffing, 15)
            .unwrap()
            .with_parameter("Omega", omega)
            .unwrap();
        compare_with_monodromy(&Duffing, &p, 1e-6);
    }
    for mu in [0.5, 1.0, 2.0] {
        let p = HbProblem::new(&VanDerPol, 61)
            .unwrap()
            .with_parameter("mu", mu)
            .unwrap();
        compare_with_monodromy(&VanDerPol, &p, 1e-6);
    }
}

/// The two-well Duffing x'' + 0.3 x' - x + x^3 = F cos(1.2 t), an orbit in the right well.
fn two_well(h: usize) -> HbProblem<'static> {
    HbProblem::new(&Duffing, h)
        .unwrap()
        .with_parameter("alpha", -1.0)
        .unwrap()
        .with_parameter("gamma", 1.0)
        .unwrap()
        .with_parameter("zeta", 0.15)
        .unwrap()
        .with_parameter("Omega", 1.2)
        .unwrap()
}

/// The period doublings on the two-well Duffing's branch in F from 0.05 to `to`, at H = `h`
/// with steps `step`, from an orbit in the right well; exactly one is expected.
fn two_well_period_doublings(h: usize, step: f64, to: f64) -> Vec<hb::Event> {
    let problem = two_well(h);
    let mut guess = vec![0.0; problem.basis().len()];
    guess[0] = 1.0; // in the right well
    let opts = ContinuationOptions {
        step: Some(step),
        ..ContinuationOptions::new(problem.parameter_index("F").unwrap(), 0.05, to)
    };
    let branch = continuation(&problem, &opts, Some(&guess), &mut |_, _| true).unwrap();
    let pd: Vec<_> = branch
        .events
        .iter()
        .filter(|e| e.kind == EventKind::PeriodDoubling)
        .cloned()
        .collect();
    assert_eq!(pd.len(), 1, "{:?}", branch.events);
    pd
}

#[test]
fn two_well_duffing_period_doubles_as_simulation_shows() {
    let pd = two_well_period_doublings(15, 0.005, 0.45);
    let f_pd = pd[0].parameter;
    let mu = pd[0].multiplier.unwrap();
    assert!((mu + 1.0).norm() < 1e-4, "critical multiplier {mu}");

    // Shooting on either side: one multiplier crosses -1 at f_pd.
    let period = TWO_PI / 1.2;
    let crossing = |f: f64| {
        let p = vec![0.15, 1.0, f, 1.2, -1.0];
        let sol = two_well(15)
            .with_parameter("F", f)
            .unwrap()
            .solve(Some(pd[0].orbit.coefficients()))
            .unwrap();
        let x0: Vec<f64> = (0..2).map(|i| sol.orbit.eval(i, 0.0, 0)).collect();
        let r = shoot_forced(&Duffing, &p, &x0, period, &ShootingOptions::default()).unwrap();
        (
            r.monodromy
                .multipliers
                .iter()
                .map(|m| m.re)
                .fold(f64::INFINITY, f64::min),
            r.x0,
        )
    };
    let (below, _) = crossing(f_pd - 1e-4);
    let (above, _) = crossing(f_pd + 1e-4);
    assert!(
        below > -1.0 && above < -1.0,
        "min multiplier {below} below, {above} above"
    );

    // Simulation: past the period doubling, a perturbed period-1 orbit settles on a motion of
    // twice the period.
    let f = f_pd + 0.02;
    let p = vec![0.15, 1.0, f, 1.2, -1.0];
    let sol = two_well(15)
        .with_parameter("F", f)
        .unwrap()
        .solve(Some(pd[0].orbit.coefficients()))
        .unwrap();
    let x0 = [sol.orbit.eval(0, 0.0, 0) + 1e-3, sol.orbit.eval(1, 0.0, 0)];
    let traj = simulate(
        &Duffing,
        &p,
        &x0,
        &[],
        0.0,
        400.0 * period,
        period,
        &SimulationOptions::default(),
    )
    .unwrap();
    let n = traj.values.len();
    let x = |k: usize| traj.values[n - 1 - k][0];
    assert!(
        (x(0) - x(1)).abs() > 1e-3,
        "still period 1: {} {}",
        x(0),
        x(1)
    );
    assert!(
        (x(0) - x(2)).abs() < 1e-8,
        "not period 2: {} {}",
        x(0),
        x(2)
    );
}

/// A run stopped after `stops[0]` points, resumed and stopped again after `stops[1]` points,
/// and so on, then resumed to the end.
fn interrupted_run(problem: &HbProblem, options: &ContinuationOptions, stops: &[usize]) -> Branch {
    let stop_after = |limit: usize| {
        move |count: &mut usize| {
            *count += 1;
            *count < limit
        }
    };
    let mut count = 0;
    let first = stop_after(stops[0]);
    let mut branch = continuation(problem, options, None, &mut |_, _| first(&mut count)).unwrap();
    assert_eq!(branch.end, BranchEnd::Stopped);
    assert_eq!(branch.points.len(), stops[0]);
    for &limit in &stops[1..] {
        let mut count = branch.points.len();
        let next = stop_after(limit);
        branch =
            resume_continuation(problem, options, branch, &mut |_, _| next(&mut count)).unwrap();
        assert_eq!(branch.end, BranchEnd::Stopped);
        assert_eq!(branch.points.len(), limit);
    }
    resume_continuation(problem, options, branch, &mut |_, _| true).unwrap()
}

#[test]
fn a_resumed_branch_is_the_uninterrupted_branch() {
    // Forced: through both folds and their stability changes, stopped before, between and
    // after them.
    let problem = HbProblem::new(&Duffing, 5).unwrap();
    let options = ContinuationOptions::new(problem.parameter_index("Omega").unwrap(), 0.5, 2.5);
    let whole = continuation(&problem, &options, None, &mut |_, _| true).unwrap();
    assert!(whole.events.len() >= 2, "{:?}", whole.events);
    let resumed = interrupted_run(&problem, &options, &[1, 20, 45, 70]);
    assert_eq!(resumed.end, whole.end);
    assert_eq!(resumed.points, whole.points);
    assert_eq!(resumed.events, whole.events);

    // Autonomous: the phase reference and the frequency unknown carry over.
    let vdp = VanDerPol;
    let problem = HbProblem::new(&vdp, 15).unwrap();
    let options = ContinuationOptions::new(problem.parameter_index("mu").unwrap(), 1.0, 2.0);
    let whole = continuation(&problem, &options, None, &mut |_, _| true).unwrap();
    let resumed = interrupted_run(&problem, &options, &[3, 9]);
    assert_eq!(resumed.points, whole.points);
    assert_eq!(resumed.end, BranchEnd::ReachedEnd);
}

/// The two-well Duffing's period doubling lies where a multiplier is exactly -1: the event's
/// parameter against the root of `mu_min(F) + 1 = 0` found by shooting (monodromy matrices of
/// DOP853 runs, independent of Hill's method), to 1e-9. The count of unstable multipliers
/// changes where `|mu| = 1 + 1e-6`, some 4e-8 earlier in F: the located event must not stop
/// there.
#[test]
fn period_doubling_is_located_on_the_unit_circle() {
    let pd = two_well_period_doublings(20, 0.01, 0.4);
    let (f_hb, orbit) = (pd[0].parameter, pd[0].orbit.clone());
    assert!((pd[0].multiplier.unwrap() + 1.0).norm() < 1e-10);
    // Hill against monodromy on the orbit at the period doubling: both multipliers, one of
    // them -1.
    event_against_monodromy(&Duffing, &pd[0], PD_TOLERANCE);

    let period = TWO_PI / 1.2;
    let options = ShootingOptions {
        tolerance: 1e-12,
        ..ShootingOptions::default()
    };
    let x_start: Vec<f64> = (0..2).map(|i| orbit.eval(i, 0.0, 0)).collect();
    let g = |f: f64| {
        let p = vec![0.15, 1.0, f, 1.2, -1.0];
        let r = shoot_forced(&Duffing, &p, &x_start, period, &options).unwrap();
        let min = r
            .monodromy
            .multipliers
            .iter()
            .map(|m| m.re)
            .fold(f64::INFINITY, f64::min);
        min + 1.0
    };
    let b = secant(&g, f_hb - 1e-4, f_hb + 1e-4);
    assert!(
        (f_hb - b).abs() < 1e-9,
        "period doubling at F = {f_hb} by HB, {b} by shooting"
    );
}

/// The root of `g` by the secant method from `a` and `b`, which must bracket a sign change.
fn secant(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (g(a), g(b));
    assert!(ga * gb < 0.0, "no sign change on [{a}, {b}]: {ga} {gb}");
    for _ in 0..20 {
        let c = b - gb * (b - a) / (gb - ga);
        (a, ga) = (b, gb);
        b = c;
        gb = g(b);
        // A step of 1e-10 is far below what the tests assert (1e-9, 1e-7) and above the
        // noise of shooting's multipliers next to a branch point (about 5e-9 in `g`, where
        // shooting's own Newton matrix is singular and a closer iterate may not converge).
        if gb.abs() < 1e-13 || (b - a).abs() < 1e-10 {
            break;
        }
    }
    b
}

/// A forced Van der Pol oscillator x'' - mu (1 - x^2) x' + x = F cos(Omega t) at mu = 0.2,
/// Omega = 1.15 loses its entrained orbit to a torus as F falls: a Neimark-Sacker event, located
/// where the complex pair has modulus exactly 1. Reference: the root in F of `max |mu| - 1`
/// of the monodromy matrix from shooting, to 1e-9.
#[test]
fn neimark_sacker_is_located_on_the_unit_circle() {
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
    let opts = ContinuationOptions {
        step: Some(0.02),
        ..ContinuationOptions::new(1, 1.0, 0.2)
    };
    let branch = continuation(&problem, &opts, None, &mut |_, _| true).unwrap();
    let ns: Vec<_> = branch
        .events
        .iter()
        .filter(|e| e.kind == EventKind::NeimarkSacker)
        .collect();
    assert_eq!(ns.len(), 1, "{:?}", branch.events);
    let (f_hb, orbit) = (ns[0].parameter, ns[0].orbit.clone());
    assert!((ns[0].multiplier.unwrap().norm() - 1.0).abs() < 1e-10);
    // Hill against monodromy on the orbit at the Neimark-Sacker point: the complex pair on
    // the unit circle.
    event_against_monodromy(&vdp, ns[0], NS_TOLERANCE);

    let period = TWO_PI / 1.15;
    let options = ShootingOptions {
        tolerance: 1e-12,
        ..ShootingOptions::default()
    };
    let x_start: Vec<f64> = (0..2).map(|i| orbit.eval(i, 0.0, 0)).collect();
    let g = |f: f64| {
        let r = shoot_forced(&vdp, &[0.2, f, 1.15], &x_start, period, &options).unwrap();
        r.monodromy
            .multipliers
            .iter()
            .map(|m| m.norm())
            .fold(0.0, f64::max)
            - 1.0
    };
    let f_ref = secant(&g, f_hb - 1e-4, f_hb + 1e-4);
    assert!(
        (f_hb - f_ref).abs() < 1e-9,
        "Neimark-Sacker at F = {f_hb} by HB, {f_ref} by shooting"
    );
}

/// The structure of examples/two-dof-cubic.toml in first-order form, written out here (not
/// through hb's mechanical assembly): `M = I`, `K = [[2, -1], [-1, 2]]`, `D = 0.02 K`, a cubic
/// spring `0.5 q1^3` to ground and `kc (q1 - q2)^3` between the masses, `F cos(Omega t)` on
/// `q1`. Every force is odd in `q`, so `q(t) -> -q(t + T/2)` maps orbits to orbits: an orbit of
/// odd harmonics only (symmetric) can lose its symmetry at a pitchfork, a multiplier at +1
/// where the branch does not turn (no fold).
fn two_dof_cubic() -> EquationSystem {
    EquationSystem::builder("two-dof-cubic")
        .state("q1", "v1")
        .state("q2", "v2")
        .state(
            "v1",
            "F*cos(Omega*t) - (2*q1 - q2) - (0.04*v1 - 0.02*v2) - 0.5*q1^3 - kc*(q1 - q2)^3",
        )
        .state("v2", "-(2*q2 - q1) - (0.04*v2 - 0.02*v1) + kc*(q1 - q2)^3")
        .parameter("F", 0.3)
        .parameter("Omega", 1.2)
        .parameter("kc", 0.2)
        .forced_by("Omega")
        .build()
        .unwrap()
}

/// The branch points of the two-dof structure's response curve (Omega from 0.8 to 2.2, as
/// the example continues it) are symmetry-breaking pitchforks: on each, shooting (DOP853
/// monodromy matrices, independent of Hill's method) has a real multiplier at +1, located in
/// Omega by a secant on `mu - 1` to 1e-7 of hb's event, the orbit has odd harmonics only, and
/// shooting finds the same symmetric orbit on both sides of it (a fold has no orbit nearby on
/// one side). Hill against monodromy there, as many multipliers, to [`BP_TOLERANCE`].
#[test]
fn branch_points_are_symmetry_breaking_pitchforks_as_shooting_shows() {
    let system = two_dof_cubic();
    let problem = HbProblem::new(&system, 15).unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let opts = ContinuationOptions::new(omega, 0.8, 2.2);
    let branch = continuation(&problem, &opts, None, &mut |_, _| true).unwrap();
    assert_eq!(branch.end, BranchEnd::ReachedEnd);
    let bps: Vec<&hb::Event> = branch
        .events
        .iter()
        .filter(|e| e.kind == EventKind::BranchPoint)
        .collect();
    assert_eq!(bps.len(), 2, "{:?}", branch.events);
    // 1e-11, not 1e-12: the shooting Newton of this system stalls at round-off, about 6e-12
    // with the compiled equation evaluator, whose Jacobian entries with `^2` differ from
    // exmex's former evaluation in the last bit (it passed 1e-12 by luck of the rounding).
    let options = ShootingOptions {
        tolerance: 1e-11,
        ..ShootingOptions::default()
    };
    for bp in bps {
        let w_hb = bp.parameter;
        let mu = bp.multiplier.expect("stability is on");
        assert!(
            (mu - 1.0).norm() < 1e-6,
            "multiplier {mu} at Omega = {w_hb}"
        );
        event_against_monodromy(&system, bp, BP_TOLERANCE);
        // Odd harmonics only: the mean and every even harmonic of each state vanish, up to
        // round-off that the nearly singular Jacobian next to a pitchfork amplifies (4e-8 of
        // amplitudes about 1 measured at the second); a symmetry-breaking branch would carry
        // even harmonics of the order of its distance from the pitchfork.
        let orbit = &bp.orbit;
        for i in 0..4 {
            assert!(orbit.mean(i).abs() < 1e-6, "mean of state {i}");
            for k in (2..=15).step_by(2) {
                let (c, s) = orbit.harmonic(i, k).unwrap_or((0.0, 0.0));
                assert!(c.hypot(s) < 1e-6, "harmonic {k} of state {i}: {c} {s}");
            }
        }
        let x_start: Vec<f64> = (0..4).map(|i| orbit.eval(i, 0.0, 0)).collect();
        let shoot_to = |w: f64, options: &ShootingOptions| {
            let p = [0.3, w, 0.2];
            shoot_forced(&system, &p, &x_start, TWO_PI / w, options).unwrap()
        };
        let shoot = |w: f64| shoot_to(w, &options);
        // The real multiplier nearest +1, minus 1. Within 1e-10 of the pitchfork shooting's
        // Newton matrix `Phi - I` is singular and its residual stalls about 1e-12: there the
        // multiplier (the root's test function, noisy at 5e-9 anyway) asks for 1e-10.
        let near = ShootingOptions {
            tolerance: 1e-10,
            ..ShootingOptions::default()
        };
        let g = |w: f64| {
            let r = shoot_to(w, &near);
            r.monodromy
                .multipliers
                .iter()
                .filter(|m| m.im.abs() < 1e-9)
                .map(|m| m.re - 1.0)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap()
        };
        let w_ref = secant(&g, w_hb - 1e-4, w_hb + 1e-4);
        assert!(
            (w_hb - w_ref).abs() < 1e-7,
            "branch point at Omega = {w_hb} by HB, {w_ref} by shooting"
        );
        // The symmetric orbit goes on through it: shooting converges on either side to an
        // orbit next to the event's, with x(T/2) = -x(0).
        for w in [w_hb - 1e-3, w_hb + 1e-3] {
            let r = shoot(w);
            let dist =
                r.x0.iter()
                    .zip(&x_start)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            assert!(dist < 0.05, "Omega = {w}: {:?} vs {x_start:?}", r.x0);
            let half = simulate(
                &system,
                &[0.3, w, 0.2],
                &r.x0,
                &[],
                0.0,
                0.5 * TWO_PI / w,
                0.5 * TWO_PI / w,
                &SimulationOptions::default(),
            )
            .unwrap();
            let end = &half.values[half.values.len() - 1];
            for (a, b) in end.iter().zip(&r.x0) {
                assert!(
                    (a + b).abs() < 1e-8,
                    "not symmetric at Omega = {w}: {end:?} {:?}",
                    r.x0
                );
            }
        }
    }
}
