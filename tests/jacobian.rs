//! The exact HB Jacobian of every builtin, against central differences of the residual and
//! against the explicit product `omega D - P diag(df/dx) E`; the dense and sparse linear
//! solvers against each other.

use hb::check::{
    assembled_jacobian, check_balance_jacobian, check_dynamics, explicit_jacobian, SplitMix,
};
use hb::systems::{Duffing, Sleigh};
use hb::{Dynamics, HbProblem, LinearSolverKind, NewtonOptions};

fn builtins() -> Vec<Box<dyn Dynamics>> {
    vec![Box::new(Sleigh), Box::new(Duffing)]
}

fn defaults(s: &dyn Dynamics) -> Vec<f64> {
    s.parameters().iter().map(|p| p.default).collect()
}

#[test]
fn df_dx_is_exact_for_every_builtin() {
    for s in builtins() {
        check_dynamics(s.as_ref(), &defaults(s.as_ref()), 2.0, 50)
            .unwrap_or_else(|e| panic!("{}: {e}", s.name()));
    }
}

#[test]
fn hb_jacobian_matches_finite_differences_on_random_states() {
    let mut rng = SplitMix::new(42);
    for s in builtins() {
        for h in [1, 2, 3, 5, 8] {
            let problem = HbProblem::new(s.as_ref(), h).unwrap();
            for _ in 0..3 {
                let x: Vec<f64> = (0..problem.basis().len())
                    .map(|_| rng.uniform(-1.0, 1.0))
                    .collect();
                let worst = check_balance_jacobian(&problem, &x).unwrap();
                assert!(worst < 1e-7, "{} H = {h}: {worst:e}", s.name());
            }
        }
    }
}

#[test]
fn block_formulas_equal_the_explicit_product() {
    let mut rng = SplitMix::new(3);
    for s in builtins() {
        // Include an odd sample count and one with aliasing (fewer samples than alias-free).
        for (h, n) in [(3, None), (4, Some(9)), (5, Some(11)), (6, Some(64))] {
            let mut problem = HbProblem::new(s.as_ref(), h).unwrap();
            if let Some(n) = n {
                problem = problem.with_samples(n).unwrap();
            }
            let x: Vec<f64> = (0..problem.basis().len())
                .map(|_| rng.uniform(-1.0, 1.0))
                .collect();
            let a = assembled_jacobian(&problem, &x).unwrap();
            let b = explicit_jacobian(&problem, &x).unwrap();
            let worst = a
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "{} H = {h}, N = {n:?}: {worst:e}", s.name());
        }
    }
}

#[test]
fn dense_and_sparse_paths_give_the_same_solution() {
    for s in builtins() {
        let mut sols = Vec::new();
        for kind in [LinearSolverKind::Dense, LinearSolverKind::Sparse] {
            let problem = HbProblem::new(s.as_ref(), 12)
                .unwrap()
                .with_newton(NewtonOptions {
                    linear_solver: kind,
                    ..NewtonOptions::default()
                });
            let sol = problem.solve(None).unwrap();
            assert!(sol.converged(), "{} {kind:?}", s.name());
            assert_eq!(sol.report.linear_solver, kind);
            sols.push(sol.orbit.coefficients().to_vec());
        }
        let worst = sols[0]
            .iter()
            .zip(&sols[1])
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-11, "{}: {worst:e}", s.name());
    }
}
