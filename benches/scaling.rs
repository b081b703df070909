//! # `scaling`: cost against the system size `N`
//!
//! The [`DuffingChain`] of `N` masses (`2 N` states) at `H = 5` (24 samples, `22 N` unknowns),
//! default parameters, for `N` in {10, 100, 1000, 10000}, timed at the converged solution:
//!
//! - `newton_iteration_sparse/N`: one Newton iteration (Jacobian values + numeric sparse LU
//!   refactorisation + solve + residual at the new point) with `LinearSolverKind::Sparse`,
//!   the symbolic analysis (COLAMD ordering, supernodal structure) done once at set-up.
//! - `newton_iteration_dense/N`: the same with `LinearSolverKind::Dense`, for `N` = 10 and 100
//!   only. `N = 1000` is 22 000 unknowns: a dense matrix of 3.9 GB and about `2/3 n^3 = 7e12`
//!   flops per factorisation, so it is skipped.
//! - `residual/N`, `jacobian/N`: the two AFT evaluations alone.
//! - `analysis_sparse/N`: `LinearSolver::new` with nothing to reuse (the symbolic analysis,
//!   run once per pattern: a later set-up on the same pattern reuses it, `benches/chain.rs`).
//!
//! Memory, printed to stderr before the timings (`N` ascending, so the high-water mark
//! `VmHWM` of `/proc/self/status` grows with the largest problem so far): unknowns, `nnz` of
//! the HB Jacobian pattern, bytes of its values, and the resident-set growth (`VmRSS` after
//! set-up, one factorisation and the benchmark's buffers minus before) of the sparse solver,
//! which is dominated by the LU factors (faer does not expose their fill).
//!
//! Run: `cargo bench --bench scaling`.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hb::solver::linear::{release_cached_analysis, LinearSolver};
use hb::systems::DuffingChain;
use hb::{Balance, LinearSolverKind, NewtonSystem};

use common::{defaults, sparse_problem, status_kb, NewtonIteration};

const SIZES: [usize; 4] = [10, 100, 1000, 10000];
const H: usize = 5;

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling");
    for &n in &SIZES {
        let chain = DuffingChain::new(n);
        let problem = sparse_problem(&chain, H);
        let t0 = std::time::Instant::now();
        let sol = problem.solve(None).expect("solve");
        let solve_time = t0.elapsed();
        assert!(sol.converged(), "N = {n}: {:?}", sol.report);
        let omega = sol.orbit.omega();
        let x = sol.orbit.coefficients().to_vec();
        let p = defaults(&chain);
        let basis = problem.basis().clone();

        let rss0 = status_kb("VmRSS").unwrap_or(0);
        let mut it = NewtonIteration::forced(&problem, x.clone(), LinearSolverKind::Sparse);
        it.step();
        let rss1 = status_kb("VmRSS").unwrap_or(0);
        let nnz = it.system.pattern().nnz();
        eprintln!(
            "scaling N = {n}: {} unknowns, pattern nnz {nnz} ({:.1} per row), values {:.2} MB, \
             sparse set-up + factor RSS growth {:.1} MB, VmHWM {:.1} MB; full sparse solve from \
             zero {:.3} s in {} iterations",
            basis.len(),
            nnz as f64 / basis.len() as f64,
            (8 * nnz) as f64 / 1e6,
            (rss1.saturating_sub(rss0)) as f64 / 1e3,
            status_kb("VmHWM").unwrap_or(0) as f64 / 1e3,
            solve_time.as_secs_f64(),
            sol.report.iterations,
        );

        if n >= 1000 {
            group.sample_size(10);
            group.measurement_time(Duration::from_secs(if n >= 10000 { 8 } else { 2 }));
        }
        group.bench_with_input(
            BenchmarkId::new("newton_iteration_sparse", n),
            &n,
            |b, _| b.iter(|| it.step()),
        );
        drop(it);

        let mut bal = Balance::new(&chain, basis.clone()).expect("balance");
        let mut r = vec![0.0; bal.len()];
        let mut values = vec![0.0; bal.pattern().nnz()];
        group.bench_with_input(BenchmarkId::new("residual", n), &n, |b, _| {
            b.iter(|| {
                bal.residual(black_box(&x), omega, &p, &mut r).expect("r");
                r[0]
            })
        });
        group.bench_with_input(BenchmarkId::new("jacobian", n), &n, |b, _| {
            b.iter(|| {
                bal.jacobian(black_box(&x), omega, &p, &mut values)
                    .expect("j");
                values[0]
            })
        });
        group.bench_with_input(BenchmarkId::new("analysis_sparse", n), &n, |b, _| {
            b.iter(|| {
                // Nothing kept from the last analysis: time a new one.
                release_cached_analysis();
                LinearSolver::new(bal.pattern(), LinearSolverKind::Sparse).expect("a")
            })
        });

        if n <= 100 {
            let rss0 = status_kb("VmRSS").unwrap_or(0);
            let mut dense = NewtonIteration::forced(&problem, x.clone(), LinearSolverKind::Dense);
            dense.step();
            let rss1 = status_kb("VmRSS").unwrap_or(0);
            eprintln!(
                "scaling N = {n}: dense matrix {:.1} MB, dense set-up + factor RSS growth {:.1} MB",
                (8 * basis.len() * basis.len()) as f64 / 1e6,
                (rss1.saturating_sub(rss0)) as f64 / 1e3,
            );
            group.bench_with_input(BenchmarkId::new("newton_iteration_dense", n), &n, |b, _| {
                b.iter(|| dense.step())
            });
        } else {
            eprintln!(
                "scaling N = {n}: dense path skipped ({} unknowns, a {:.1} GB matrix)",
                basis.len(),
                (8 * basis.len() * basis.len()) as f64 / 1e9
            );
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick();
    targets = scaling
}
criterion_main!(benches);
