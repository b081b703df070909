//! # `solver_choices`: measurements behind the optimisation proposals of docs/performance.md
//!
//! Not a criterion group: a plain `main` timing, with `Instant` and the best of several runs,
//! alternatives that hb-core does not expose (so they cannot be benchmarked through it):
//!
//! 1. dense against sparse LU (`hb::solver::linear::LinearSolver`, numeric refactorisation only) on the
//!    HB Jacobians of Duffing at H = 32 .. 256 and of the chain at N = 10 (`Auto` picks dense
//!    for all of them);
//! 2. faer's sparse numeric LU with `Par::Seq` (what hb-core uses) against `Par::rayon(0)`
//!    (all cores) on the chain's Jacobian at N = 1000 and 10000, H = 5;
//! 3. the dense in-place LU with `Par::Seq` against `Par::rayon(0)` for Duffing at H = 128, 256;
//! 4. the block fill of `JacobianLayout::assemble` (one `galerkin_entry` per entry, each with
//!    two `rem_euclid` index reductions and `describe` lookups) against a loop over a
//!    precomputed two-sided spectrum, for one full block at H = 64 and 256.
//!
//! 5. what one residual at H = 64 spends outside the FFTs: the `N` calls of `Dynamics::rhs`
//!    alone (sleigh, Duffing, Van der Pol at mu = 5);
//! 6. one `hb::hill_stability` of the Duffing orbit at H = 7 (what continuation adds per
//!    point with stability on).
//! 7. the sleigh's `v_net` output (`Sleigh::v_net`, evaluated by every solve) at H = 10 and 64.
//! 8. hb-core's small dense LU (`hb::solver::small_lu`) against faer's in-place LU with
//!    `Par::Seq` on random matrices of 8 to 96 unknowns (where `SMALL_LU_LIMIT` sits).
//!
//! Run: `cargo bench --bench solver_choices` (item 8 alone: `... -- small_lu`).

mod common;

use std::hint::black_box;
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::factor as dense_factor;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Par};
use hb::balance::jacobian::galerkin_entry;
use hb::solver::linear::LinearSolver;
use hb::spectral::collocation::{spectrum_at, Collocation};
use hb::systems::{Duffing, DuffingChain};
use hb::{Balance, Dynamics, HarmonicSelection, HbProblem, LinearSolverKind, SpectralBasis};
use num_complex::Complex64;

/// Best of `reps` timings of `f`, in seconds.
fn best<F: FnMut()>(reps: usize, mut f: F) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The HB Jacobian values at the converged solution.
fn jacobian_at_solution(system: &dyn Dynamics, h: usize) -> (Balance<'_>, Vec<f64>) {
    let problem = HbProblem::new(system, h).expect("problem");
    let sol = problem.solve(None).expect("solve");
    let mut bal = Balance::new(system, problem.basis().clone()).expect("balance");
    let mut values = vec![0.0; bal.pattern().nnz()];
    bal.jacobian(
        sol.orbit.coefficients(),
        sol.orbit.omega(),
        problem.parameters(),
        &mut values,
    )
    .expect("jacobian");
    (bal, values)
}

fn dense_vs_sparse() {
    println!("1. numeric refactorisation, dense vs sparse LinearSolver");
    let chain = DuffingChain::new(10);
    let cases: Vec<(String, &dyn Dynamics, usize)> = vec![
        ("duffing H=32".into(), &Duffing, 32),
        ("duffing H=64".into(), &Duffing, 64),
        ("duffing H=128".into(), &Duffing, 128),
        ("duffing H=256".into(), &Duffing, 256),
        ("chain N=10 H=5".into(), &chain, 5),
    ];
    for (name, system, h) in cases {
        let (bal, values) = jacobian_at_solution(system, h);
        let p = bal.pattern();
        let mut times = Vec::new();
        for kind in [LinearSolverKind::Dense, LinearSolverKind::Sparse] {
            let mut s = LinearSolver::new(p, kind).expect("solver");
            s.factor(&values).expect("factor");
            times.push(best(7, || s.factor(black_box(&values)).expect("factor")));
        }
        println!(
            "   {name}: n = {}, nnz = {} ({:.1}% dense), Auto = {:?}: dense {:.3} ms, sparse {:.3} ms",
            p.dim(),
            p.nnz(),
            100.0 * p.nnz() as f64 / (p.dim() * p.dim()) as f64,
            LinearSolverKind::Auto.resolve(p),
            1e3 * times[0],
            1e3 * times[1]
        );
    }
}

fn sparse_parallel() {
    println!(
        "2. sparse numeric LU, Par::Seq vs Par::rayon(0) ({} threads)",
        rayon_threads()
    );
    for n in [1000, 10000] {
        let chain = DuffingChain::new(n);
        let (bal, values) = jacobian_at_solution(&chain, 5);
        let p = bal.pattern();
        let dim = p.dim();
        let symbolic = SymbolicSparseColMat::<usize>::new_checked(
            dim,
            dim,
            p.col_ptr().to_vec(),
            None,
            p.row_idx().to_vec(),
        );
        let lu = factorize_symbolic_lu(symbolic.as_ref(), Default::default()).expect("lu");
        let mut out = Vec::new();
        for par in [Par::Seq, Par::rayon(0)] {
            let req =
                StackReq::any_of(
                    &[lu.factorize_numeric_lu_scratch::<f64>(par, Default::default())],
                );
            let mut buf = MemBuffer::new(req);
            let mut numeric = NumericLu::<usize, f64>::new();
            let a = SparseColMatRef::new(symbolic.as_ref(), &values);
            out.push(best(5, || {
                lu.factorize_numeric_lu(
                    &mut numeric,
                    a,
                    par,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .expect("factor");
            }));
        }
        println!(
            "   chain N={n}: seq {:.1} ms, parallel {:.1} ms",
            1e3 * out[0],
            1e3 * out[1]
        );
    }
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn dense_parallel() {
    println!("3. dense in-place LU, Par::Seq vs Par::rayon(0)");
    for h in [128, 256] {
        let (bal, values) = jacobian_at_solution(&Duffing, h);
        let p = bal.pattern();
        let n = p.dim();
        let mut a0 = Mat::<f64>::zeros(n, n);
        for ((r, c), v) in p.positions().zip(&values) {
            a0[(r, c)] = *v;
        }
        let mut out = Vec::new();
        for par in [Par::Seq, Par::rayon(0)] {
            let mut mat = a0.clone();
            let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
            let mut buf = MemBuffer::new(dense_factor::lu_in_place_scratch::<usize, f64>(
                n,
                n,
                par,
                Default::default(),
            ));
            out.push(best(5, || {
                mat.copy_from(&a0);
                dense_factor::lu_in_place(
                    mat.as_mut(),
                    &mut perm,
                    &mut perm_inv,
                    par,
                    MemStack::new(&mut buf),
                    Default::default(),
                );
            }));
        }
        println!(
            "   duffing H={h} (n = {n}): seq {:.2} ms, parallel {:.2} ms",
            1e3 * out[0],
            1e3 * out[1]
        );
    }
}

fn block_fill() {
    println!("4. one full Jacobian block: galerkin_entry per entry vs a two-sided spectrum loop");
    for h in [64, 256] {
        let basis = SpectralBasis::new(h, &[HarmonicSelection::All], Some(3), None).expect("basis");
        let sb = basis.state(0).clone();
        let n = basis.samples();
        let g: Vec<f64> = (0..n)
            .map(|j| 1.0 + 0.3 * (basis.tau(j)).cos().powi(3))
            .collect();
        let mut col = Collocation::new(n);
        let c: Vec<Complex64> = col.spectrum(&g).to_vec();
        let len = sb.len();
        let mut out = vec![0.0; len * len];
        let t_old = best(20, || {
            for a in 0..len {
                let ra = sb.describe(a);
                for b in 0..len {
                    out[a * len + b] -= galerkin_entry(&c, n, ra, sb.describe(b));
                }
            }
        });
        let reference = out.clone();
        // Two-sided spectrum C_m for m in -2H ..= 2H, then the table of the module docs with
        // plain indexing (all harmonics kept, mean first).
        let mut two = vec![Complex64::new(0.0, 0.0); 4 * h + 1];
        let mut out2 = vec![0.0; len * len];
        let t_new = best(20, || {
            for (i, z) in two.iter_mut().enumerate() {
                *z = spectrum_at(&c, n, i as i64 - 2 * h as i64);
            }
            let at = |m: i64| two[(m + 2 * h as i64) as usize];
            out2[0] -= c[0].re;
            for k in 1..=h {
                let z = at(k as i64);
                out2[2 * k - 1] -= z.re;
                out2[2 * k] -= -z.im;
            }
            for l in 1..=h {
                let (rc, rs) = ((2 * l - 1) * len, 2 * l * len);
                let z = at(l as i64);
                out2[rc] -= 2.0 * z.re;
                out2[rs] -= -2.0 * z.im;
                for k in 1..=h {
                    let d = at(l as i64 - k as i64);
                    let s = at((l + k) as i64);
                    let (cc, cs) = (2 * k - 1, 2 * k);
                    out2[rc + cc] -= (d + s).re;
                    out2[rc + cs] -= (d - s).im;
                    out2[rs + cc] -= -(d + s).im;
                    out2[rs + cs] -= (d - s).re;
                }
            }
        });
        // Both ran 20 times from zero: compare.
        let worst = reference
            .iter()
            .zip(&out2)
            .map(|(a, b)| (a - b).abs() / (1.0 + a.abs()))
            .fold(0.0, f64::max);
        println!(
            "   H={h} ({len} x {len}): galerkin_entry {:.1} µs, two-sided loop {:.1} µs (same values to {worst:.0e})",
            1e6 * t_old,
            1e6 * t_new
        );
    }
}

fn rhs_share() {
    println!("5. the N rhs calls of one residual at H = 64");
    for (system, mu) in [
        (&hb::systems::Sleigh as &dyn Dynamics, None),
        (&Duffing, None),
        (&hb::systems::VanDerPol, Some(5.0)),
    ] {
        let mut problem = HbProblem::new(system, 64).expect("problem");
        if let Some(mu) = mu {
            problem = problem.with_parameter("mu", mu).expect("mu");
        }
        let n = problem.basis().samples();
        let p = problem.parameters().to_vec();
        let omega = 0.5;
        let x: Vec<f64> = (0..system.info().dim())
            .map(|i| 0.3 + 0.1 * i as f64)
            .collect();
        let mut f = vec![0.0; system.info().dim()];
        let t = best(200, || {
            for j in 0..n {
                system.rhs(black_box(problem.basis().tau(j) / omega), &x, &p, &mut f);
            }
        });
        println!(
            "   {}: N = {n}, rhs calls {:.2} µs",
            system.info().name(),
            1e6 * t
        );
    }
}

fn stability_cost() {
    println!("6. one Hill stability of Duffing at H = 7");
    let problem = HbProblem::new(&Duffing, 7).expect("problem");
    let sol = problem.solve(None).expect("solve");
    let t = best(50, || {
        black_box(hb::hill_stability(&Duffing, &sol.orbit, problem.parameters()).expect("hill"));
    });
    println!("   {:.1} µs", 1e6 * t);
}

fn v_net_cost() {
    println!("7. Sleigh::v_net");
    for h in [10, 64] {
        let problem = HbProblem::new(&hb::systems::Sleigh, h).expect("problem");
        let sol = problem.solve(None).expect("solve");
        let t = best(20, || {
            black_box(hb::systems::Sleigh::v_net(&sol.orbit, problem.parameters()));
        });
        println!("   H = {h}: {:.1} µs", 1e6 * t);
    }
}

fn small_lu_vs_faer() {
    println!("8. small dense LU against faer's (best of 5 batches, per factorisation)");
    let mut state = 7_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for n in [8usize, 16, 24, 32, 40, 48, 64, 96] {
        let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let reps = (2_000_000 / (n * n * n / 8 + 1)).max(20);
        let (mut f, mut pivots) = (a.clone(), vec![0; n]);
        let small = best(5, || {
            for _ in 0..reps {
                f.copy_from_slice(&a);
                black_box(hb::solver::small_lu::lu_in_place(&mut f, &mut pivots, n));
            }
        }) / reps as f64;
        let mut m = Mat::<f64>::zeros(n, n);
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let req =
            dense_factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default());
        let mut buf = MemBuffer::new(req);
        let faer = best(5, || {
            for _ in 0..reps {
                for c in 0..n {
                    for r in 0..n {
                        m[(r, c)] = a[c * n + r];
                    }
                }
                dense_factor::lu_in_place(
                    m.as_mut(),
                    &mut perm,
                    &mut perm_inv,
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                );
            }
        }) / reps as f64;
        println!(
            "   n = {n:3}: small {:7.2} µs, faer {:7.2} µs",
            1e6 * small,
            1e6 * faer
        );
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench -- --list` and friends
    }
    if std::env::args().any(|a| a == "small_lu") {
        small_lu_vs_faer(); // `cargo bench --bench solver_choices -- small_lu`: item 8 alone
        return;
    }
    dense_vs_sparse();
    sparse_parallel();
    dense_parallel();
    block_fill();
    rhs_share();
    stability_cost();
    v_net_cost();
    small_lu_vs_faer();
}
