//! The paper's one-harmonic balance of the sleigh (Fedonyuk et al., section 4), reproduced by
//! the general N-harmonic machinery at H = 2 with u even and w odd.

use approx::assert_abs_diff_eq;
use hb::systems::sleigh::paper;
use hb::systems::Sleigh;
use hb::HbProblem;

#[test]
fn one_harmonic_balance_matches_the_paper() {
    let problem = HbProblem::new(&Sleigh, 2).unwrap();
    // A small start, as the paper's Newton-Raphson would use.
    let guess = vec![1e-3; problem.basis().len()];
    let sol = problem.solve(Some(&guess)).unwrap();
    assert!(sol.converged());
    assert!(
        sol.report.iterations <= 6,
        "{} iterations",
        sol.report.iterations
    );
    let o = &sol.orbit;
    let (b_u, a_u) = o.harmonic(0, 2).unwrap();
    let (b_w, a_w) = o.harmonic(1, 1).unwrap();
    let ours = [o.mean(0), a_u, b_u, a_w, b_w];
    for (x, want) in ours.iter().zip(paper::HB_A2) {
        assert_abs_diff_eq!(*x, want, epsilon = 5e-5);
    }
    // The paper's ansatz has no other coefficient.
    assert_eq!(o.coefficients().len(), 5);
    let v = sol.output("v_net").unwrap();
    assert_abs_diff_eq!(v, 0.540, epsilon = 1e-3);
}

#[test]
fn the_printed_equation_13_is_the_model_with_rotational_damping() {
    // NOTES.md: the paper's printed (13) carries -2 A_w b^2 c, i.e. c_rot = b^2 c. Its numbers
    // do not satisfy it, so with c_rot = b^2 c = 0.5 the solution must move away from them.
    let problem = HbProblem::new(&Sleigh, 2)
        .unwrap()
        .with_parameter("c_rot", 0.5)
        .unwrap();
    let sol = problem.solve(None).unwrap();
    assert!(sol.converged());
    assert!((sol.orbit.mean(0) - paper::HB_A2[0]).abs() > 1e-2);
}
