//! # `harmonics`: cost against the harmonic count `H`
//!
//! For the sleigh (defaults, `A = 2`, `Omega = 1`), Duffing (defaults) and Van der Pol at
//! `mu = 5`, and `H` in {1, 2, 4, 8, 16, 32, 64, 128, 256}, at the alias-free default sample
//! count, timed at the converged solution of that `H`:
//!
//! - `residual`: one [`Balance::residual`] (samples, `f` at every sample, projection).
//! - `jacobian`: one [`Balance::jacobian`] (samples, `df/dx` at every sample, block assembly).
//! - `newton_iteration`: Jacobian values + numeric LU refactorisation + solve + residual at the
//!   new point, one [`hb::Newton::step`] from the converged solution (`LinearSolverKind::Auto`:
//!   dense LU here up to about 400 unknowns or dense enough patterns). For Van der Pol this is the
//!   bordered system in `(X, omega)` with the phase condition
//!   ([`hb::problem::autonomous::AutonomousBalance`]), the system its solve iterates on, since the HB
//!   Jacobian at fixed `omega` of an autonomous system is singular.
//! - `solve`: a full [`HbProblem::solve`], set-up included. Forced systems start from zero
//!   (`solve(None)`). Van der Pol starts from a perturbed converged solution (coefficients
//!   times 0.9, frequency guess times 1.05, via `with_frequency_guess` + `solve(Some(..))`), so
//!   no warm-start time integration is timed; `solve_cold` times `solve(None)`, which first
//!   integrates in time to find a guess, at H = 8 and 64 only.
//! - `fft_floor`: the bare FFTs inside one residual, per state one inverse and one forward
//!   real FFT of size `N` with plans made once (see `common::FftFloor`); the ratio
//!   `residual / fft_floor` is our overhead above that floor.
//!
//! Run: `cargo bench --bench harmonics`; one system: `cargo bench --bench harmonics -- duffing`.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hb::problem::autonomous::AutonomousBalance;
use hb::systems::{Duffing, Sleigh, VanDerPol};
use hb::{Balance, Dynamics, HbProblem, LinearSolverKind};

use common::{FftFloor, NewtonIteration, SystemIteration};

const HARMONICS: [usize; 9] = [1, 2, 4, 8, 16, 32, 64, 128, 256];

fn problem<'a>(system: &'a dyn Dynamics, h: usize) -> HbProblem<'a> {
    let p = HbProblem::new(system, h).expect("problem");
    if system.info().name() == "van_der_pol" {
        p.with_parameter("mu", 5.0).expect("mu")
    } else {
        p
    }
}

fn bench_system(c: &mut Criterion, system: &dyn Dynamics) {
    let mut group = c.benchmark_group(format!("harmonics/{}", system.info().name()));
    for &h in &HARMONICS {
        let prob = problem(system, h);
        let sol = prob.solve(None).expect("solve");
        if !sol.converged() {
            eprintln!(
                "{} H = {h}: no converged solution ({}), skipped",
                system.info().name(),
                sol.report.reason.describe()
            );
            continue;
        }
        let omega = sol.orbit.omega();
        let x = sol.orbit.coefficients().to_vec();
        let p = prob.parameters().to_vec();
        let basis = prob.basis().clone();
        eprintln!(
            "{} H = {h}: N = {} samples, {} unknowns, pattern nnz {}, omega = {omega:.12}, {} Newton iterations from the start",
            system.info().name(),
            basis.samples(),
            basis.len(),
            Balance::new(system, basis.clone()).expect("balance").pattern().nnz(),
            sol.report.iterations
        );

        let mut bal = Balance::new(system, basis.clone()).expect("balance");
        let mut r = vec![0.0; bal.len()];
        let mut values = vec![0.0; bal.pattern().nnz()];
        group.bench_with_input(BenchmarkId::new("residual", h), &h, |b, _| {
            b.iter(|| {
                bal.residual(black_box(&x), omega, &p, &mut r).expect("r");
                r[0]
            })
        });
        group.bench_with_input(BenchmarkId::new("jacobian", h), &h, |b, _| {
            b.iter(|| {
                bal.jacobian(black_box(&x), omega, &p, &mut values)
                    .expect("j");
                values[0]
            })
        });
        let mut floor = FftFloor::new(system.info().dim(), basis.samples());
        group.bench_with_input(BenchmarkId::new("fft_floor", h), &h, |b, _| {
            b.iter(|| floor.run())
        });

        if prob.is_autonomous() {
            let sys = AutonomousBalance::new(&prob, &x).expect("phase");
            let mut y = x.clone();
            y.push(omega);
            let mut it = SystemIteration::new(sys, y, LinearSolverKind::Auto);
            group.bench_with_input(BenchmarkId::new("newton_iteration", h), &h, |b, _| {
                b.iter(|| it.step())
            });
            let guess: Vec<f64> = x.iter().map(|v| 0.9 * v).collect();
            let warm = prob
                .clone()
                .with_frequency_guess(1.05 * omega)
                .expect("guess");
            let check = warm.solve(Some(&guess)).expect("solve");
            eprintln!(
                "{} H = {h}: from the perturbed guess {} iterations, converged {}",
                system.info().name(),
                check.report.iterations,
                check.converged()
            );
            group.bench_with_input(BenchmarkId::new("solve", h), &h, |b, _| {
                b.iter(|| warm.solve(Some(black_box(&guess))).expect("solve"))
            });
            if h == 8 || h == 64 {
                group.bench_with_input(BenchmarkId::new("solve_cold", h), &h, |b, _| {
                    b.iter(|| prob.solve(None).expect("solve"))
                });
            }
        } else {
            let mut it = NewtonIteration::forced(&prob, x.clone(), LinearSolverKind::Auto);
            group.bench_with_input(BenchmarkId::new("newton_iteration", h), &h, |b, _| {
                b.iter(|| it.step())
            });
            group.bench_with_input(BenchmarkId::new("solve", h), &h, |b, _| {
                b.iter(|| prob.solve(None).expect("solve"))
            });
        }
    }
    group.finish();
}

fn harmonics(c: &mut Criterion) {
    bench_system(c, &Sleigh);
    bench_system(c, &Duffing);
    bench_system(c, &VanDerPol);
}

criterion_group! {
    name = benches;
    config = common::quick().sample_size(10).measurement_time(Duration::from_millis(700));
    targets = harmonics
}
criterion_main!(benches);
