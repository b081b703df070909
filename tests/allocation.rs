//! The hot path allocates nothing after set-up: residual, Jacobian assembly and the numeric
//! refactorisation (dense, sparse and condensed), and whole Newton solves of the forced,
//! autonomous, continuation (fixed and pseudo-arclength closures) and inverse-problem
//! systems, counted by a global allocator per thread
//! (the tests of this file run in parallel: a shared counter would count the other test's
//! allocations).

#[path = "../examples/beam/cantilever.rs"]
mod cantilever;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hb::solver::linear::LinearSolver;
use hb::systems::{Duffing, Sleigh};
use hb::{Balance, Dynamics, FirstOrder, HbProblem, LinearSolverKind, MechanicalBalance};

struct Counting;

thread_local! {
    /// This thread's allocations (a const-initialised cell: reading it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts one allocation on this thread (not during thread teardown, when the cell is gone).
fn counted() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_counter_counts_this_threads_allocations() {
    // A check that can fail: one allocation is one.
    let n = count(|| drop(std::hint::black_box(vec![1u8; 10])));
    assert_eq!(n, 1);
}

fn count<F: FnMut()>(mut f: F) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn check(system: &dyn Dynamics, h: usize, kind: LinearSolverKind) {
    let problem = HbProblem::new(system, h).unwrap();
    let omega = problem.forcing_frequency().unwrap();
    let p = problem.parameters().to_vec();
    let mut bal = Balance::new(system, problem.basis().clone()).unwrap();
    let m = bal.len();
    let x: Vec<f64> = (0..m).map(|i| 0.1 * ((i % 7) as f64 - 3.0)).collect();
    let mut r = vec![0.0; m];
    let mut values = vec![0.0; bal.pattern().nnz()];
    let mut solver = LinearSolver::new(bal.pattern(), kind).unwrap();
    let mut rhs = vec![1.0; m];
    // Warm up once: first calls may size internal buffers.
    bal.residual(&x, omega, &p, &mut r).unwrap();
    bal.jacobian(&x, omega, &p, &mut values).unwrap();
    solver.factor(&values).unwrap();
    solver.solve_in_place(&mut rhs).unwrap();
    let n_res = count(|| bal.residual(&x, omega, &p, &mut r).unwrap());
    let n_jac = count(|| bal.jacobian(&x, omega, &p, &mut values).unwrap());
    let n_lu = count(|| solver.factor(&values).unwrap());
    rhs.iter_mut().for_each(|v| *v = 1.0);
    let n_solve = count(|| solver.solve_in_place(&mut rhs).unwrap());
    assert_eq!(
        (n_res, n_jac, n_lu, n_solve),
        (0, 0, 0, 0),
        "{} H = {h} {kind:?}: allocations in residual, jacobian, factor, solve",
        system.info().name()
    );
}

#[test]
fn hot_path_does_not_allocate() {
    // An equation system with many names and terms (exmex's own evaluation, no longer used,
    // allocated above 32 nodes per expression).
    let term = "sin(a*x + b*v)*x^3 - exp(-a*t)*v^2 + c1*x + c2*v + ";
    let big = term.repeat(6) + "F*cos(Omega*t)";
    let mut equations = hb::systems::equations::EquationSystem::builder("big")
        .state("x", "v")
        .state("v", big);
    for (name, value) in [("a", 0.1), ("b", 0.2), ("c1", -1.0), ("c2", -0.1)] {
        equations = equations.parameter(name, value);
    }
    let equations = equations
        .parameter("F", 0.5)
        .parameter("Omega", 1.0)
        .forced_by("Omega")
        .build()
        .unwrap();
    for kind in [LinearSolverKind::Dense, LinearSolverKind::Sparse] {
        check(&Sleigh, 8, kind);
        check(&Duffing, 16, kind);
        check(&equations, 16, kind);
    }
}

#[test]
fn the_second_order_balance_and_the_condensed_solver_do_not_allocate() {
    let view = FirstOrder::new(
        cantilever::Cantilever::new(10)
            .structure(20.0, 0.01, 3.4)
            .unwrap(),
    );
    let problem = HbProblem::new(&view, 3).unwrap();
    let p = problem.parameters().to_vec();
    let structure = view.mechanical().unwrap();
    let mut bal = MechanicalBalance::new(structure, problem.basis().clone()).unwrap();
    let m = bal.len();
    let x: Vec<f64> = (0..m).map(|i| 0.01 * ((i % 7) as f64 - 3.0)).collect();
    let mut r = vec![0.0; m];
    let mut values = vec![0.0; bal.pattern().nnz()];
    let mut solver = LinearSolver::condensed(bal.pattern(), bal.eliminable()).unwrap();
    assert!(solver.is_condensed() && !bal.eliminable().is_empty());
    let mut rhs = vec![1.0; m];
    bal.residual(&x, 3.4, &p, &mut r).unwrap();
    bal.jacobian(&x, 3.4, &p, &mut values).unwrap();
    solver.factor(&values).unwrap();
    solver.solve_in_place(&mut rhs).unwrap();
    let n_res = count(|| bal.residual(&x, 3.4, &p, &mut r).unwrap());
    let n_jac = count(|| bal.jacobian(&x, 3.4, &p, &mut values).unwrap());
    // Reusing the eliminated block, then refactoring it at a new frequency.
    let n_reuse = count(|| solver.factor(&values).unwrap());
    bal.jacobian(&x, 3.5, &p, &mut values).unwrap();
    let n_refactor = count(|| solver.factor(&values).unwrap());
    let n_solve = count(|| solver.solve_in_place(&mut rhs).unwrap());
    assert_eq!(
        (n_res, n_jac, n_reuse, n_refactor, n_solve),
        (0, 0, 0, 0, 0),
        "allocations in residual, jacobian, factor (reuse), factor (new omega), solve"
    );
}

#[test]
fn the_nonlinear_mode_system_does_not_allocate() {
    use hb::branch::modes::system::ModeSystem;
    use hb::branch::modes::FreeStructure;
    use hb::problem::extended::Closure;
    use hb::{HarmonicSelection, Mechanical, NewtonSystem, SpectralBasis};
    let structure = hb::test_models::CubicPair::new();
    let free = FreeStructure::new(&structure);
    let basis = SpectralBasis::new(
        5,
        &[HarmonicSelection::All, HarmonicSelection::All],
        Some(3),
        None,
    )
    .unwrap();
    let p = structure.info().defaults();
    let mut sys = ModeSystem::new(&free, basis, &p, 0).unwrap();
    let n = sys.len();
    let mut z: Vec<f64> = (0..n).map(|i| 0.1 * ((i % 5) as f64 - 2.0)).collect();
    z[n - 3] = 1.1;
    sys.closure = Closure::Arclength {
        tangent: vec![0.1; n],
        predicted: z.clone(),
    };
    let mut r = vec![0.0; n];
    let mut values = vec![0.0; sys.pattern().nnz()];
    sys.residual(&z, &mut r).unwrap();
    sys.jacobian(&z, &mut values).unwrap();
    let n_res = count(|| sys.residual(&z, &mut r).unwrap());
    let n_jac = count(|| sys.jacobian(&z, &mut values).unwrap());
    assert_eq!((n_res, n_jac), (0, 0), "allocations (residual, jacobian)");
}

/// Allocations of a second whole Newton solve of `sys` from `start` with the same set-up.
fn whole_solve(sys: &mut dyn hb::NewtonSystem, start: &[f64]) -> (usize, bool) {
    let mut newton = hb::Newton::for_system(sys, hb::NewtonOptions::default()).unwrap();
    let mut y = start.to_vec();
    // The first solve sizes whatever is sized lazily.
    let first = newton.solve(sys, &mut y).unwrap();
    assert!(first.converged, "{first:?}");
    let mut converged = false;
    let n = count(|| {
        y.copy_from_slice(start);
        converged = newton
            .solve(sys, &mut y)
            .map(|r| r.converged)
            .unwrap_or(false);
    });
    (n, converged)
}

#[test]
fn whole_newton_solves_allocate_nothing_after_set_up() {
    use hb::problem::autonomous::AutonomousBalance;
    use hb::problem::extended::{Closure, ExtendedBalance};
    use hb::systems::equations::EquationSystem;
    use hb::systems::VanDerPol;
    use hb::ForcedBalance;

    // Forced: the builtin Duffing and the same equations written as a user system.
    let user = EquationSystem::builder("duffing-user")
        .state("x", "v")
        .state("v", "-2*zeta*v - x - gamma*x^3 + F*cos(Omega*t)")
        .parameter("zeta", 0.05)
        .parameter("gamma", 0.1)
        .parameter("F", 0.5)
        .parameter("Omega", 1.0)
        .forced_by("Omega")
        .build()
        .unwrap();
    for system in [&Duffing as &dyn Dynamics, &user] {
        let problem = HbProblem::new(system, 7).unwrap();
        let mut sys = ForcedBalance::new(&problem).unwrap();
        let zero = vec![0.0; problem.basis().len()];
        let (n, converged) = whole_solve(&mut sys, &zero);
        assert!(converged);
        assert_eq!(
            n,
            0,
            "{}: allocations in a forced solve",
            system.info().name()
        );
    }

    // Autonomous (bordered with omega and the phase condition): Van der Pol from its cycle.
    let problem = HbProblem::new(&VanDerPol, 15).unwrap();
    let cycle = problem.solve(None).unwrap();
    let mut sys = AutonomousBalance::new(&problem, cycle.orbit.coefficients()).unwrap();
    let start = sys
        .layout()
        .pack(cycle.orbit.coefficients(), cycle.orbit.omega() * 1.01, &[]);
    let (n, converged) = whole_solve(&mut sys, &start);
    assert!(converged);
    assert_eq!(n, 0, "allocations in an autonomous solve");

    // Extended (continuation's corrector): Duffing with Omega free, closed by Omega = 1.1.
    let problem = HbProblem::new(&Duffing, 7).unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let at = problem.solve(None).unwrap();
    let mut sys = ExtendedBalance::new(&problem, omega).unwrap();
    sys.closure = Closure::Fixed(1.1);
    let mut start = at.orbit.coefficients().to_vec();
    start.push(1.0);
    let (n, converged) = whole_solve(&mut sys, &start);
    assert!(converged);
    assert_eq!(n, 0, "allocations in an extended solve");

    // The same corrector closed by the pseudo-arclength equation (continuation's steps):
    // along a tangent tilted towards Omega from a point predicted past the solution.
    let m = start.len();
    let mut tangent = vec![0.0; m];
    tangent[0] = 0.6;
    tangent[m - 1] = 0.8;
    let mut predicted = start.clone();
    predicted[m - 1] = 1.02;
    sys.closure = Closure::Arclength { tangent, predicted };
    let (n, converged) = whole_solve(&mut sys, &start);
    assert!(converged);
    assert_eq!(n, 0, "allocations in a pseudo-arclength solve");

    // The same for a chain of 20 masses (441 unknowns): a sparse solve, condensed onto the
    // border (lambda and its closing equation).
    let chain = hb::systems::DuffingChain::new(20);
    let problem = HbProblem::new(&chain, 5).unwrap();
    let omega = problem.parameter_index("Omega").unwrap();
    let at = problem.solve(None).unwrap();
    let mut sys = ExtendedBalance::new(&problem, omega).unwrap();
    sys.closure = Closure::Fixed(1.01);
    let mut start = at.orbit.coefficients().to_vec();
    start.push(1.0);
    let mut newton = hb::Newton::for_system(&sys, hb::NewtonOptions::default()).unwrap();
    let report = newton.solve(&mut sys, &mut start.clone()).unwrap();
    assert!(report.condensed && report.linear_solver == LinearSolverKind::Sparse);
    let (n, converged) = whole_solve(&mut sys, &start);
    assert!(converged);
    assert_eq!(n, 0, "allocations in a condensed extended solve");
}

#[test]
fn inverse_problems_allocate_nothing_after_set_up() {
    use hb::branch::target::TargetBalance;
    use hb::systems::VanDerPol;
    use hb::Output;

    // Forced: the sleigh's torque A for a net speed v_net = 0.2 (a system output), and
    // autonomous: Van der Pol's mu for a first-harmonic amplitude of x of 2.05 (omega and the
    // phase condition bordered as well).
    let sleigh = HbProblem::new(&Sleigh, 6)
        .unwrap()
        .with_parameter("A", -1.0)
        .unwrap();
    let v_net = Output::named(&Sleigh, "v_net").unwrap();
    let vdp = HbProblem::new(&VanDerPol, 15).unwrap();
    let cases = [
        (&sleigh, "A", v_net, 0.2),
        (&vdp, "mu", Output::Amplitude(0), 2.05),
    ];
    for (problem, free, output, value) in cases {
        let first = problem.solve(None).unwrap();
        let free = [problem.parameter_index(free).unwrap()];
        let goals = [(output, value)];
        let (mut sys, start) = TargetBalance::new(problem, &free, &goals, &first).unwrap();
        let (n, converged) = whole_solve(&mut sys, &start);
        assert!(converged);
        assert_eq!(
            n,
            0,
            "{}: allocations in an inverse problem's solve",
            problem.system().info().name()
        );
    }
}

#[test]
fn the_orbit_monodromy_allocates_nothing_after_set_up() {
    // The stability of a small system along a branch: one monodromy per point, its buffers
    // made once (the first call sizes the trigonometric tables for the basis).
    let problem = HbProblem::new(&Duffing, 7).unwrap();
    let solution = problem.solve(None).unwrap();
    let (orbit, p) = (&solution.orbit, &solution.parameters);
    let mut mono = hb::time::orbit_monodromy::OrbitMonodromy::new(&Duffing);
    mono.monodromy(&Duffing, orbit, p).unwrap();
    let n = count(|| {
        std::hint::black_box(mono.monodromy(&Duffing, orbit, p).unwrap());
    });
    assert_eq!(n, 0, "the orbit's monodromy allocated {n} times");
}
