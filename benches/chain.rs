//! # `chain`: the sparse symbolic analysis of the `DuffingChain`'s HB Jacobian
//!
//! Not a criterion group: a plain `main` timing with `Instant`, the best of several runs, the
//! two sides alternating so that a loaded machine slows both alike.
//!
//! 1. The symbolic analysis of the chain's Jacobian pattern at `H = 5` (`22 N` unknowns) for
//!    `N` = 1000 and 10000: hb's `LinearSolver::new` with `LinearSolverKind::Sparse` (what
//!    every Newton set-up runs) with nothing to reuse, against bare faer on the same column
//!    pattern (`factorize_symbolic_lu` on a `SymbolicSparseColMatRef` of the pattern's
//!    slices), their ratio, and `LinearSolver::new` again on the same pattern (reusing it).
//! 2. How many analyses run (`hb::solver::linear::symbolic_analyses`) in one solve of the
//!    chain at `N = 1000` and along one continuation branch of it in `Omega` (1.0 to 1.01,
//!    stability off: Hill's dense eigenproblem of 22 000 unknowns is out of reach), each from
//!    nothing kept, and what the branch cost.
//!
//! The largest chain, `N = 100000`, is `examples/chain_large.rs` (its own process, so that its
//! peak memory can be measured and bounded).
//!
//! Run: `cargo bench --bench chain`.

mod common;

use std::time::Instant;

use faer::sparse::linalg::lu::factorize_symbolic_lu;
use faer::sparse::SymbolicSparseColMatRef;
use hb::solver::linear::{release_cached_analysis, symbolic_analyses, LinearSolver};
use hb::systems::DuffingChain;
use hb::{continuation, Balance, ContinuationOptions, HbProblem, LinearSolverKind};

use common::sparse_problem;

const H: usize = 5;

fn analysis() {
    println!("1. symbolic analysis, hb (LinearSolver::new, Sparse) against bare faer");
    for (n, reps) in [(1000, 9), (10000, 5)] {
        let chain = DuffingChain::new(n);
        let problem = HbProblem::new(&chain, H).expect("problem");
        let bal = Balance::new(&chain, problem.basis().clone()).expect("balance");
        let p = bal.pattern();
        let (mut bare, mut hb, mut reused) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        for _ in 0..reps {
            let t = Instant::now();
            let a = SymbolicSparseColMatRef::new_checked(
                p.dim(),
                p.dim(),
                p.col_ptr(),
                None,
                p.row_idx(),
            );
            let lu = factorize_symbolic_lu(a, Default::default()).expect("faer analysis");
            bare = bare.min(t.elapsed().as_secs_f64());
            drop(lu);
            // A new analysis (nothing kept from the last one), then the set-up of a second
            // solver on the same pattern, which reuses it.
            release_cached_analysis();
            let t = Instant::now();
            let s = LinearSolver::new(p, LinearSolverKind::Sparse).expect("hb analysis");
            hb = hb.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let again = LinearSolver::new(p, LinearSolverKind::Sparse).expect("hb reuse");
            reused = reused.min(t.elapsed().as_secs_f64());
            drop((s, again));
            release_cached_analysis();
        }
        println!(
            "   N = {n}: {} unknowns, nnz {}: bare faer {:.1} ms, hb {:.1} ms (ratio {:.3}), \
             hb reusing it {:.2} ms",
            p.dim(),
            p.nnz(),
            1e3 * bare,
            1e3 * hb,
            hb / bare,
            1e3 * reused
        );
    }
}

fn counts() {
    let n = 1000;
    println!("2. analyses counted, chain N = {n}, H = {H}");
    let chain = DuffingChain::new(n);
    let problem = sparse_problem(&chain, H);
    release_cached_analysis();
    let before = symbolic_analyses();
    let t = Instant::now();
    let sol = problem.solve(None).expect("solve");
    println!(
        "   one solve: {} analyses, {} iterations, {:.3} s",
        symbolic_analyses() - before,
        sol.report.iterations,
        t.elapsed().as_secs_f64()
    );
    let omega = problem.parameter_index("Omega").expect("Omega");
    let mut options = ContinuationOptions::new(omega, 1.0, 1.01);
    options.stability = false;
    release_cached_analysis();
    let before = symbolic_analyses();
    let t = Instant::now();
    let branch = continuation(&problem, &options, None, &mut |_, _| true).expect("branch");
    println!(
        "   one branch: {} analyses, {} points, end {:?}, {:.3} s",
        symbolic_analyses() - before,
        branch.points.len(),
        branch.end,
        t.elapsed().as_secs_f64()
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument picks one part.
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let wants = |name: &str| filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str()));
    if wants("analysis") {
        analysis();
    }
    if wants("counts") {
        counts();
    }
}
