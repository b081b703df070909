//! # `mechanical`: structures in second-order form
//!
//! 1. `two_dof/*`: the shared two-dof cubic model (`hb::test_models::CubicPair`, defaults) at
//!    H = 7, balanced in second-order form (the harmonics of `q1, q2`) against the first-order
//!    form of the same model (`HbProblem::with_first_order_form`, the harmonics of `q` and
//!    `q'`): one Newton iteration at the converged solution, and a frequency-response branch
//!    (`Omega` 0.5 to 2.0, no stability) whose time over its points (printed) is the time per
//!    branch point.
//! 2. `beam40/*`, `beam200/*`, `beam2000/*`: the cantilever of `examples/beam/cantilever.rs`
//!    with 20, 100 and 1,000 elements (2,000 dofs, the size of the issue; the smaller ones
//!    show where condensation starts to win), a cubic tip spring (`k3 = 20`) and tip force
//!    `F = 0.01` at `Omega = 3.45`, near the first resonance (3.516), H = 5 (22 N unknowns for
//!    N elements, 11 kept when condensed): one Newton iteration at the converged solution
//!    condensed (`Condense::Always`) and not (`Condense::Never`); then, timed once each with
//!    `Instant` and printed (criterion would need ten runs of each), the solve from zero and a
//!    short branch (`Omega` 3.3 to 3.7, 8 points, no stability). Newton's tolerance is
//!    `Cantilever::tolerance` (1e-10, 1.2e-7, 1.2e-4): the stiffness entries reach `12 N^3`
//!    (1.2e10 at 1,000 elements) and the residual's round-off floor grows with them.
//!
//! Run: `cargo bench --bench mechanical -- --warm-up-time 1 --measurement-time 3`.

mod common;

#[path = "../examples/beam/cantilever.rs"]
mod cantilever;

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use hb::test_models::CubicPair;
use hb::{
    continuation, Condense, ContinuationOptions, FirstOrder, ForcedBalance, HbProblem,
    NewtonOptions,
};

use cantilever::Cantilever;
use common::SystemIteration;

/// One Newton iteration of `problem` at its converged solution, with `options`.
fn iteration<'a>(
    problem: &HbProblem<'a>,
    options: NewtonOptions,
) -> SystemIteration<ForcedBalance<'a>> {
    let sol = problem.solve(None).expect("solve");
    assert!(sol.converged());
    let system = ForcedBalance::new(problem).expect("balance");
    SystemIteration::with_options(system, sol.orbit.coefficients().to_vec(), options)
}

/// The branch of `problem` in `Omega` from `from` to `to`, without stability.
fn branch(problem: &HbProblem<'_>, from: f64, to: f64, max_points: usize) -> hb::Branch {
    let options = ContinuationOptions {
        max_points,
        stability: false,
        ..ContinuationOptions::new(problem.parameter_index("Omega").expect("Omega"), from, to)
    };
    continuation(problem, &options, None, &mut |_, _| true).expect("branch")
}

fn two_dof(c: &mut Criterion) {
    let model = CubicPair::new();
    let view = FirstOrder::new(&model);
    let second = HbProblem::new(&view, 7).expect("problem");
    let first = second.clone().with_first_order_form().expect("first order");
    let mut group = c.benchmark_group("two_dof");
    for (name, problem) in [("second_order", &second), ("first_order", &first)] {
        let b = branch(problem, 0.5, 2.0, 2000);
        eprintln!(
            "two_dof/{name}: {} unknowns, branch of {} points, end {:?}",
            problem.basis().len(),
            b.points.len(),
            b.end
        );
        let mut it = iteration(problem, NewtonOptions::default());
        group.bench_function(format!("{name}/newton_iteration"), |bench| {
            bench.iter(|| it.step())
        });
        group.bench_function(format!("{name}/branch"), |bench| {
            bench.iter(|| branch(problem, 0.5, 2.0, 2000))
        });
    }
    group.finish();
}

fn beam(c: &mut Criterion) {
    for elements in [20, 100, 1000] {
        beam_of(c, elements);
    }
}

/// The cantilever of `elements` elements (`2 elements` dofs), condensed and not.
fn beam_of(c: &mut Criterion, elements: usize) {
    let beam = Cantilever::new(elements);
    let t = Instant::now();
    let structure = beam.structure(20.0, 0.01, 3.45).expect("beam");
    let view = FirstOrder::new(structure);
    let group_name = format!("beam{}", beam.dofs());
    eprintln!("{group_name}: built in {:.2} s", t.elapsed().as_secs_f64());
    let mut group = c.benchmark_group(&group_name);
    for (name, condense) in [("condensed", Condense::Always), ("full", Condense::Never)] {
        // The stiffness has entries up to 12 EI / l^3 (1.2e10 at l = 1e-3), so the residual's
        // round-off floor is near 1e-5 at 2,000 dofs (1e9-sized terms cancelling in each of
        // 22,000 rows): the default 1e-10 is out of reach there.
        let options = NewtonOptions {
            condense,
            tolerance: beam.tolerance(),
            step_tolerance: 1e-10,
            ..NewtonOptions::default()
        };
        let problem = HbProblem::new(&view, 5)
            .expect("problem")
            .with_newton(options.clone());
        let t = Instant::now();
        let sol = problem.solve(None).expect("solve");
        assert!(sol.converged(), "{:?}", sol.report);
        let solve_time = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let b = branch(&problem, 3.3, 3.7, 8);
        let branch_time = t.elapsed().as_secs_f64();
        let corrections: usize = b.points.iter().map(|p| p.iterations).sum();
        eprintln!(
            "{group_name}/{name}: {} unknowns, solve {solve_time:.3} s ({} iterations, residual \
             {:.1e}, condensed {}), branch of {} points {branch_time:.3} s ({corrections} \
             corrector iterations)",
            problem.basis().len(),
            sol.report.iterations,
            sol.report.residual_norm,
            sol.report.condensed,
            b.points.len()
        );
        let mut it = iteration(&problem, options);
        group.bench_function(format!("{name}/newton_iteration"), |bench| {
            bench.iter(|| it.step())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick().measurement_time(Duration::from_secs(3)).sample_size(10);
    targets = two_dof, beam
}
criterion_main!(benches);
