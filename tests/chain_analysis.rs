//! The sparse analysis of the Duffing chain along a branch (issue 15): one symbolic analysis
//! for the whole branch, its first solve and every corrector and tangent, because the
//! corrector's bordered Jacobian condenses onto the HB Jacobian the first solve analysed; and
//! the points it gives are the periodic orbits that shooting finds independently.

use hb::solver::linear::{release_cached_analysis, symbolic_analyses};
use hb::systems::DuffingChain;
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{continuation, Branch, Condense, ContinuationOptions, HbProblem, LinearSolverKind};
use hb::{NewtonOptions, Orbit};

/// 20 masses at H = 5: 440 coefficients, the least size at which the bordered corrector
/// condenses (`Condense::Auto`).
const N: usize = 20;
const H: usize = 5;

fn branch(chain: &DuffingChain, condense: Condense) -> (Branch, usize) {
    let problem = HbProblem::new(chain, H)
        .unwrap()
        .with_newton(NewtonOptions {
            linear_solver: LinearSolverKind::Sparse,
            condense,
            ..NewtonOptions::default()
        });
    let omega = problem.parameter_index("Omega").unwrap();
    let mut options = ContinuationOptions::new(omega, 0.8, 1.3);
    options.stability = false;
    options.max_points = 60;
    // Nothing kept from an earlier analysis on this thread.
    release_cached_analysis();
    let before = symbolic_analyses();
    let branch = continuation(&problem, &options, None, &mut |_, _| true).unwrap();
    (branch, symbolic_analyses() - before)
}

/// The largest difference between the HB orbit's state at `t = 0` and the periodic state
/// shooting converges to from it, over the states, against the largest state.
fn shooting_error(chain: &DuffingChain, orbit: &Orbit, parameters: &[f64]) -> (f64, f64) {
    let x0: Vec<f64> = (0..orbit.dim()).map(|i| orbit.eval(i, 0.0, 0)).collect();
    let shot = shoot_forced(
        chain,
        parameters,
        &x0,
        orbit.period(),
        &ShootingOptions::default(),
    )
    .unwrap();
    assert!(
        shot.residual <= 1e-10,
        "shooting residual {}",
        shot.residual
    );
    let error = x0
        .iter()
        .zip(&shot.x0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let size = shot.x0.iter().map(|v| v.abs()).fold(0.0, f64::max);
    (error, size)
}

#[test]
fn a_sparse_branch_runs_one_analysis_and_its_points_are_the_shooting_orbits() {
    let chain = DuffingChain::new(N);
    let (condensed, analyses) = branch(&chain, Condense::Auto);
    assert_eq!(analyses, 1, "symbolic analyses along the branch");
    assert!(
        condensed.points.len() >= 10,
        "{} points",
        condensed.points.len()
    );
    let last = condensed.points.len() - 1;
    for k in [0, last / 2, last] {
        let p = &condensed.points[k];
        let (error, size) = shooting_error(&chain, &p.orbit, &p.parameters);
        println!(
            "point {k}: Omega = {:.6}, largest state {size:.4}, HB - shooting {error:.2e}",
            p.parameter
        );
        // H = 5 truncates the cubic's harmonics: the error is the HB truncation's (about
        // 1e-9 here), far below the response (0.3 to 0.45).
        assert!(error <= 1e-8, "point {k}: {error:e}");
    }

    // The same branch with one sparse LU of the whole bordered matrix (its own analysis):
    // the same points.
    let (whole, analyses) = branch(&chain, Condense::Never);
    assert_eq!(
        analyses, 2,
        "the first solve's pattern and the bordered one"
    );
    assert_eq!(whole.points.len(), condensed.points.len());
    assert_eq!(whole.events.len(), condensed.events.len());
    for (a, b) in whole.points.iter().zip(&condensed.points) {
        assert!((a.parameter - b.parameter).abs() <= 1e-9);
        let gap = a
            .orbit
            .coefficients()
            .iter()
            .zip(b.orbit.coefficients())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(gap <= 1e-9, "Omega = {}: {gap:e}", a.parameter);
    }
}
