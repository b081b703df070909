//! Shared pieces of the benches: one Newton iteration on a fixed iterate, the bare FFT floor
//! of a residual, and the process's memory from `/proc/self/status`.
#![allow(dead_code)] // each bench uses a subset

use std::sync::Arc;
use std::time::Duration;

use criterion::Criterion;
use hb::solver::linear::LinearSolver;
use hb::{Balance, Dynamics, LinearSolverKind, NewtonSystem, SpectralBasis};
use num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// Criterion with short warm-up and measurement times, so that `cargo bench` stays within
/// about ten minutes on two cores.
pub fn quick() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800))
        .sample_size(20)
        .without_plots()
}

/// The default parameter values of `system`.
pub fn defaults(system: &dyn Dynamics) -> Vec<f64> {
    system
        .info()
        .parameters()
        .iter()
        .map(|p| p.default)
        .collect()
}

/// One Newton iteration of the HB equations `R(X) = 0` at a fixed base frequency, done by hand
/// with [`Balance`] and [`LinearSolver`] exactly as [`hb::Newton`] does it (Jacobian values,
/// numeric refactorisation, solve, residual at the full step), from the same iterate every
/// time so that every call does identical work.
pub struct NewtonIteration<'a> {
    /// The AFT evaluator.
    pub balance: Balance<'a>,
    /// The factor-and-solve, analysed once.
    pub solver: LinearSolver,
    omega: f64,
    p: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    dx: Vec<f64>,
    trial: Vec<f64>,
    values: Vec<f64>,
}

impl<'a> NewtonIteration<'a> {
    /// Set-up (FFT plans, Jacobian layout, symbolic analysis) at the iterate `x`.
    pub fn new(
        system: &'a dyn Dynamics,
        basis: SpectralBasis,
        omega: f64,
        p: Vec<f64>,
        x: Vec<f64>,
        kind: LinearSolverKind,
    ) -> Self {
        let balance = Balance::new(system, basis).expect("balance");
        let solver = LinearSolver::new(balance.pattern(), kind).expect("analysis");
        let m = balance.len();
        let nnz = balance.pattern().nnz();
        let mut it = Self {
            balance,
            solver,
            omega,
            p,
            x,
            r: vec![0.0; m],
            dx: vec![0.0; m],
            trial: vec![0.0; m],
            values: vec![0.0; nnz],
        };
        it.balance
            .residual(&it.x, it.omega, &it.p, &mut it.r)
            .expect("residual");
        it
    }

    /// The Jacobian values, factor, solve for the step and the residual at `x + dx`.
    pub fn step(&mut self) -> f64 {
        self.balance
            .jacobian(&self.x, self.omega, &self.p, &mut self.values)
            .expect("jacobian");
        self.solver.factor(&self.values).expect("factor");
        self.dx.copy_from_slice(&self.r);
        self.solver.solve_in_place(&mut self.dx).expect("solve");
        for ((t, x), d) in self.trial.iter_mut().zip(&self.x).zip(&self.dx) {
            *t = x - d;
        }
        self.balance
            .residual(&self.trial, self.omega, &self.p, &mut self.dx)
            .expect("residual");
        self.dx[0]
    }
}

/// One Newton iteration of any [`NewtonSystem`] (e.g. the bordered autonomous system), from
/// a fixed iterate.
pub struct SystemIteration<S: NewtonSystem> {
    /// The system.
    pub system: S,
    solver: LinearSolver,
    x: Vec<f64>,
    r: Vec<f64>,
    dx: Vec<f64>,
    trial: Vec<f64>,
    values: Vec<f64>,
}

impl<S: NewtonSystem> SystemIteration<S> {
    /// Set-up at the iterate `x`.
    pub fn new(mut system: S, x: Vec<f64>, kind: LinearSolverKind) -> Self {
        let solver = LinearSolver::new(system.pattern(), kind).expect("analysis");
        let m = system.len();
        let nnz = system.pattern().nnz();
        let mut r = vec![0.0; m];
        system.residual(&x, &mut r).expect("residual");
        Self {
            system,
            solver,
            x,
            r,
            dx: vec![0.0; m],
            trial: vec![0.0; m],
            values: vec![0.0; nnz],
        }
    }

    /// The Jacobian values, factor, solve for the step and the residual at `x + dx`.
    pub fn step(&mut self) -> f64 {
        self.system
            .jacobian(&self.x, &mut self.values)
            .expect("jacobian");
        self.solver.factor(&self.values).expect("factor");
        self.dx.copy_from_slice(&self.r);
        self.solver.solve_in_place(&mut self.dx).expect("solve");
        for ((t, x), d) in self.trial.iter_mut().zip(&self.x).zip(&self.dx) {
            *t = x - d;
        }
        self.system
            .residual(&self.trial, &mut self.dx)
            .expect("residual");
        self.dx[0]
    }
}

/// The FFTs alone of one residual evaluation: per state one inverse real FFT (coefficients to
/// samples) and one forward real FFT (samples to coefficients) of size `N`, with plans,
/// scratch and buffers made once, the input refreshed by a copy before each forward transform
/// (realfft overwrites it, and the residual makes the same copy).
pub struct FftFloor {
    states: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    spectrum: Vec<Complex64>,
    scratch_fwd: Vec<Complex64>,
    scratch_inv: Vec<Complex64>,
    input: Vec<f64>,
    real: Vec<f64>,
    samples: Vec<f64>,
}

impl FftFloor {
    /// Plans for `states` states at `n` samples.
    pub fn new(states: usize, n: usize) -> Self {
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(n);
        let c2r = planner.plan_fft_inverse(n);
        let input: Vec<f64> = (0..n).map(|j| ((j * 7 + 3) % 11) as f64 - 5.0).collect();
        Self {
            states,
            spectrum: r2c.make_output_vec(),
            scratch_fwd: r2c.make_scratch_vec(),
            scratch_inv: c2r.make_scratch_vec(),
            r2c,
            c2r,
            real: input.clone(),
            samples: vec![0.0; n],
            input,
        }
    }

    /// `states` inverse-forward pairs.
    pub fn run(&mut self) -> f64 {
        for _ in 0..self.states {
            self.real.copy_from_slice(&self.input);
            let _ = self.r2c.process_with_scratch(
                &mut self.real,
                &mut self.spectrum,
                &mut self.scratch_fwd,
            );
            // c2r needs a real DC (and Nyquist) term; keep the input well formed.
            self.spectrum[0].im = 0.0;
            if let Some(last) = self.spectrum.last_mut() {
                if self.samples.len() % 2 == 0 {
                    last.im = 0.0;
                }
            }
            let _ = self.c2r.process_with_scratch(
                &mut self.spectrum,
                &mut self.samples,
                &mut self.scratch_inv,
            );
        }
        self.samples[0]
    }
}

/// A field of `/proc/self/status` in kB (`VmRSS`, `VmHWM`), if readable.
pub fn status_kb(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with(field))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}
