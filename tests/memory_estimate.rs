//! The memory estimate of `hb_core::resources` against the memory hb-core actually takes: the
//! peak of the bytes held, counted by a global allocator, while a problem is solved and its
//! stability computed. The estimate must not be below the measured peak, nor far above it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use hb::resources::{ComponentKind, Workload};
use hb::systems::{Duffing, DuffingChain};
use hb::{
    floquet_stability, hill_stability, Dynamics, HbProblem, LinearSolverKind, NewtonOptions, Output,
};
use hb_cli::size::format_bytes;

/// Counts the bytes held and their peak.
struct Peak;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(by: usize) {
    let now = HELD.fetch_add(by, Ordering::SeqCst) + by;
    PEAK.fetch_max(now, Ordering::SeqCst);
}

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HELD.fetch_sub(layout.size(), Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size >= layout.size() {
            grow(new_size - layout.size());
        } else {
            HELD.fetch_sub(layout.size() - new_size, Ordering::SeqCst);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

/// The result of `f` and the peak of the bytes held above those held before it.
fn peak<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let base = HELD.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let t = f();
    (t, (PEAK.load(Ordering::SeqCst) - base) as u64)
}

fn within(what: &str, estimate: u64, measured: u64) {
    let ratio = estimate as f64 / measured as f64;
    println!(
        "{what}: measured peak {}, estimate {}, ratio {ratio:.2}",
        format_bytes(measured),
        format_bytes(estimate)
    );
    assert!(
        (1.0..=2.0).contains(&ratio),
        "{what}: the estimate {estimate} is not within [1, 2] of the measured {measured}"
    );
}

/// A forced solve (stability apart): evaluator, Jacobian layout, Newton and LU.
fn solve_case(name: &str, system: &dyn Dynamics, h: usize, solver: LinearSolverKind) {
    let newton = NewtonOptions {
        max_iterations: 3,
        linear_solver: solver,
        ..NewtonOptions::default()
    };
    let problem = HbProblem::new(system, h).unwrap().with_newton(newton);
    let workload = Workload {
        stability: false,
        ..Workload::solve()
    };
    let e = problem.memory_estimate(&workload).unwrap();
    let (solution, measured) = peak(|| problem.solve(None).unwrap());
    assert_eq!(solution.report.linear_solver, e.solver, "{name}");
    within(
        &format!("{name} H = {h}, {:?} LU", e.solver),
        e.total,
        measured,
    );
}

#[test]
fn estimates_bound_the_measured_peaks() {
    // faer keeps a one-time workspace of a few tens of MiB after its first dense
    // factorisation and its first small and large eigendecompositions (its thread-local
    // scratch): take it before measuring.
    for h in [5, 100] {
        let warm = HbProblem::new(&Duffing, h).unwrap().solve(None).unwrap();
        hill_stability(&Duffing, &warm.orbit, &warm.parameters).unwrap();
    }

    solve_case("Duffing", &Duffing, 200, LinearSolverKind::Auto);
    solve_case("Duffing", &Duffing, 200, LinearSolverKind::Dense);
    solve_case(
        "chain of 10",
        &DuffingChain::new(10),
        40,
        LinearSolverKind::Auto,
    );

    // Hill's method on the full basis (the default above 16 states): a chain of 10 masses.
    let chain = DuffingChain::new(10);
    let problem = HbProblem::new(&chain, 10).unwrap();
    let solution = problem.solve(None).unwrap();
    let e = problem.memory_estimate(&Workload::solve()).unwrap();
    let hill = stability_bytes(&e);
    let (_, measured) =
        peak(|| hill_stability(&chain, &solution.orbit, &solution.parameters).unwrap());
    within("Hill stability of the chain of 10, H = 10", hill, measured);

    // The orbit's monodromy (the default up to 16 states), with the parity check's dense
    // Jacobian: Duffing forced hard (F = 40) at H = 12, whose tail is above the check's
    // threshold, so the check runs.
    let problem = HbProblem::new(&Duffing, 12)
        .unwrap()
        .with_parameter("F", 40.0)
        .unwrap()
        .with_parameter("Omega", 2.0)
        .unwrap();
    let solution = problem.solve(None).unwrap();
    assert!(solution.converged(), "{:?}", solution.report);
    assert!(
        solution.orbit.tail() > hb::branch::floquet::PARITY_TAIL,
        "tail {}",
        solution.orbit.tail()
    );
    let e = problem.memory_estimate(&Workload::solve()).unwrap();
    let (_, measured) =
        peak(|| floquet_stability(&Duffing, &solution.orbit, &solution.parameters).unwrap());
    within(
        "monodromy stability of Duffing, H = 12",
        stability_bytes(&e),
        measured,
    );

    // An inverse problem: the bordered system.
    let problem = HbProblem::new(&Duffing, 100).unwrap();
    let workload = Workload {
        stability: false,
        ..Workload::target(1, 0)
    };
    let e = problem.memory_estimate(&workload).unwrap();
    let (_, measured) = peak(|| {
        problem
            .solve_target(
                &[problem.parameter_index("F").unwrap()],
                &[(Output::Amplitude(problem.state_index("x").unwrap()), 1.0)],
                None,
            )
            .unwrap()
    });
    within("Duffing inverse problem, H = 100", e.total, measured);
}

/// The stability component of `e`.
fn stability_bytes(e: &hb::MemoryEstimate) -> u64 {
    e.components
        .iter()
        .find(|c| c.kind == ComponentKind::Stability)
        .map_or(0, |c| c.bytes)
}
