//! The assembled HB Jacobian of the sleigh and Duffing against the explicit product
//! `omega D - P diag(df/dx) E`; the dense and sparse linear solvers against each other.
//! (tests/conformance.rs checks `df/dx` and the HB Jacobian against central differences for
//! every builtin.)

use hb::check::{assembled_jacobian, explicit_jacobian, SplitMix};
use hb::systems::{Duffing, Sleigh};
use hb::{Dynamics, HbProblem, LinearSolverKind, NewtonOptions};

fn builtins() -> Vec<Box<dyn Dynamics>> {
    vec![Box::new(Sleigh), Box::new(Duffing)]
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
            assert!(
                worst < 1e-12,
                "{} H = {h}, N = {n:?}: {worst:e}",
                s.info().name()
            );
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
            assert!(sol.converged(), "{} {kind:?}", s.info().name());
            assert_eq!(sol.report.linear_solver, kind);
            sols.push(sol.orbit.coefficients().to_vec());
        }
        let worst = sols[0]
            .iter()
            .zip(&sols[1])
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-11, "{}: {worst:e}", s.info().name());
    }
}
