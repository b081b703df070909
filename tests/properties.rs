//! Property tests: the FFT collocation round-trips random coefficients for many H and sample
//! counts, even and odd; HB of a linear forced oscillator equals its exact response for every
//! H (the shared [`hb::test_models::LinearOscillator`]); HB Jacobians equal finite differences
//! on random coefficients and exact Jacobians on random user-defined expression systems
//! (tests/conformance.rs checks every builtin's `df/dx`).

use hb::check::{check_balance_jacobian, check_dynamics, SplitMix};
use hb::spectral::collocation::Collocation;
use hb::systems::equations::EquationSystem;
use hb::systems::{Duffing, Sleigh};
use hb::test_models::LinearOscillator;
use hb::{Dynamics, FrequencyKind, HarmonicSelection, HbProblem, SpectralBasis};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn collocation_round_trips(h in 1usize..40, extra in 0usize..40, seed in any::<u64>(), sel in 0usize..3) {
        let n = 2 * h + 1 + extra; // odd and even sample counts, at least 2H + 1
        let selection = [HarmonicSelection::All, HarmonicSelection::Even, HarmonicSelection::Odd][sel].clone();
        let basis = SpectralBasis::new(h, &[selection], None, Some(n)).unwrap();
        let sb = basis.state(0);
        let mut rng = hb::check::SplitMix::new(seed);
        let coeffs: Vec<f64> = (0..sb.len()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut col = Collocation::new(n);
        let mut x = vec![0.0; n];
        col.to_time(sb, &coeffs, &mut x);
        let mut back = vec![0.0; sb.len()];
        col.to_coeffs(sb, &x, &mut back);
        for (a, b) in back.iter().zip(&coeffs) {
            prop_assert!((a - b).abs() < 1e-12, "H = {h}, N = {n}: {a} vs {b}");
        }
    }

    #[test]
    fn linear_oscillator_is_exact_for_every_h(h in 1usize..30, zeta in 0.01f64..1.0, w0 in 0.2f64..3.0, omega in 0.1f64..4.0, f in -3.0f64..3.0) {
        let problem = HbProblem::new(&LinearOscillator, h).unwrap()
            .with_parameter("zeta", zeta).unwrap()
            .with_parameter("w0", w0).unwrap()
            .with_parameter("F", f).unwrap()
            .with_parameter("Omega", omega).unwrap();
        let sol = problem.solve(None).unwrap();
        prop_assert!(sol.converged());
        let (d, c) = (w0 * w0 - omega * omega, 2.0 * zeta * omega);
        let det = d * d + c * c;
        let (a, b) = (f * d / det, f * c / det);
        let (ca, sb) = sol.orbit.harmonic(0, 1).unwrap();
        prop_assert!((ca - a).abs() < 1e-9 * (1.0 + a.abs()) && (sb - b).abs() < 1e-9 * (1.0 + b.abs()));
        // Every other coefficient vanishes.
        let others: f64 = sol.orbit.coefficients().iter().map(|v| v.abs()).sum::<f64>()
            - ca.abs() - sb.abs() - sol.orbit.harmonic(1, 1).map_or(0.0, |(p, q)| p.abs() + q.abs());
        prop_assert!(others < 1e-9, "{others}");
    }

    #[test]
    fn hb_jacobians_match_finite_differences(seed in any::<u64>(), h in 1usize..7, which in 0usize..3) {
        let systems: [&dyn Dynamics; 3] = [&Sleigh, &Duffing, &LinearOscillator];
        let s = systems[which];
        let problem = HbProblem::new(s, h).unwrap();
        let mut rng = hb::check::SplitMix::new(seed);
        let x: Vec<f64> = (0..problem.basis().len()).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let worst = check_balance_jacobian(&problem, &x).unwrap();
        prop_assert!(worst < 1e-6, "{}: {worst:e}", s.info().name());
    }
}

/// A random smooth expression in the states `x`, `v`, the parameter `a` and the periodic
/// forcing `cos(Omega t)`, `sin(Omega t)`, of nesting depth at most `depth`: sums, differences,
/// products, squares and cubes of leaves, `sin`, `cos`, a damped `exp` and a quotient with a
/// denominator kept away from zero. Values and derivatives stay moderate on the sampled
/// states (powers only of leaves), so that central differences are accurate to well below the
/// tolerance whatever the draw.
fn random_expression(rng: &mut SplitMix, depth: usize) -> String {
    const LEAVES: [&str; 7] = ["x", "v", "a", "1.5", "0.3", "cos(Omega*t)", "sin(Omega*t)"];
    let pick = |rng: &mut SplitMix, k: usize| (rng.uniform(0.0, k as f64) as usize).min(k - 1);
    if depth == 0 || rng.uniform(0.0, 1.0) < 0.25 {
        return LEAVES[pick(rng, LEAVES.len())].to_string();
    }
    let a = random_expression(rng, depth - 1);
    match pick(rng, 8) {
        0 => format!("({a} + {})", random_expression(rng, depth - 1)),
        1 => format!("({a} - {})", random_expression(rng, depth - 1)),
        2 => format!("({a} * {})", random_expression(rng, depth - 1)),
        3 => format!("{a} * ({})^{}", LEAVES[pick(rng, 5)], 2 + pick(rng, 2)),
        4 => format!("sin({a})"),
        5 => format!("cos({a})"),
        6 => format!("exp(0.3*sin({a}))"),
        _ => format!("({a} / (2 + cos({})))", random_expression(rng, depth - 1)),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The symbolic Jacobian of a random user-defined system equals finite differences of its
    /// right-hand side, and so does the HB Jacobian assembled from it.
    #[test]
    fn random_user_systems_have_exact_jacobians(seed in any::<u64>(), h in 1usize..5) {
        let mut rng = SplitMix::new(seed);
        let fx = random_expression(&mut rng, 3);
        let fv = random_expression(&mut rng, 3);
        let sys = EquationSystem::new(
            "random",
            vec!["x".into(), "v".into()],
            [("x", fx.as_str()), ("v", fv.as_str())],
            vec![("a".into(), 0.7), ("Omega".into(), 1.1)],
            FrequencyKind::Parameter(1),
        );
        let sys = match sys {
            Ok(s) => s,
            Err(e) => return Err(TestCaseError::fail(format!("x' = {fx}, v' = {fv}: {e}"))),
        };
        check_dynamics(&sys, &[0.7, 1.1], 1.5, 8)
            .map_err(|e| TestCaseError::fail(format!("x' = {fx}, v' = {fv}: {e}")))?;
        let problem = HbProblem::new(&sys, h).unwrap();
        // Coefficients small enough that |x(t)|, |v(t)| stay below about 1.
        let scale = 0.3 / h as f64;
        let x: Vec<f64> = (0..problem.basis().len()).map(|_| rng.uniform(-scale, scale)).collect();
        let worst = check_balance_jacobian(&problem, &x).unwrap();
        prop_assert!(worst < 1e-6, "x' = {fx}, v' = {fv}: {worst:e}");
    }
}
