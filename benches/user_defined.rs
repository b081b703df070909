//! # `user_defined`: the TOML/expression Duffing against the builtin
//!
//! The Duffing oscillator written as equations (`hb_systems::equations::EquationSystem`, the
//! equations parsed and differentiated symbolically by exmex, as `[system]` in a TOML spec
//! builds it) against the builtin [`Duffing`], same parameters (the builtin's defaults), same
//! Jacobian pattern (the user system's is derived; it comes out the same: `(x, v)` and
//! `(v, v)` constant, `(v, x)` varying), at `H = 7` and `H = 15`:
//!
//! - `residual`, `jacobian`: at the converged solution;
//! - `solve`: `HbProblem::solve(None)` from zero, set-up included.
//!
//! Run: `cargo bench --bench user_defined`.

mod common;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hb::systems::Duffing;
use hb::{Balance, Dynamics, HbProblem};

use common::defaults;
use common::user_duffing::user_duffing;

/// The harmonic counts measured.
const HS: [usize; 2] = [7, 15];

fn user_defined(c: &mut Criterion) {
    let user = user_duffing().expect("user system");
    assert_eq!(user.jacobian_pattern(), Duffing.jacobian_pattern());
    let mut group = c.benchmark_group("user_defined");
    for h in HS {
        for (name, system) in [("builtin", &Duffing as &dyn Dynamics), ("user", &user)] {
            let problem = HbProblem::new(system, h).expect("problem");
            let sol = problem.solve(None).expect("solve");
            assert!(sol.converged());
            let x = sol.orbit.coefficients().to_vec();
            let omega = sol.orbit.omega();
            let p = defaults(system);
            let mut bal = Balance::new(system, problem.basis().clone()).expect("balance");
            let mut r = vec![0.0; bal.len()];
            let mut values = vec![0.0; bal.pattern().nnz()];
            let id = |what: &str| BenchmarkId::new(format!("{what} H={h}"), name);
            group.bench_with_input(id("residual"), &name, |b, _| {
                b.iter(|| {
                    bal.residual(black_box(&x), omega, &p, &mut r).expect("r");
                    r[0]
                })
            });
            group.bench_with_input(id("jacobian"), &name, |b, _| {
                b.iter(|| {
                    bal.jacobian(black_box(&x), omega, &p, &mut values)
                        .expect("j");
                    values[0]
                })
            });
            group.bench_with_input(id("solve"), &name, |b, _| {
                b.iter(|| problem.solve(None).expect("solve"))
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick();
    targets = user_defined
}
criterion_main!(benches);
