//! Shared pieces of the benches: one Newton iteration on a fixed iterate, the bare FFT floor
//! of a residual, and the process's memory from `/proc/self/status`.
#![allow(dead_code)] // each bench uses a subset

pub mod user_duffing;

use std::sync::Arc;
use std::time::Duration;

use criterion::Criterion;
use hb::{
    Dynamics, ForcedBalance, HbProblem, LinearSolverKind, Newton, NewtonOptions, NewtonSystem,
};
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

/// `system` at `h` harmonics with Newton on the sparse LU (the chain's benches).
pub fn sparse_problem(system: &dyn Dynamics, h: usize) -> HbProblem<'_> {
    HbProblem::new(system, h)
        .expect("problem")
        .with_newton(NewtonOptions {
            linear_solver: LinearSolverKind::Sparse,
            ..NewtonOptions::default()
        })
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

/// One Newton iteration of the forced HB equations `R(X) = 0` ([`ForcedBalance`], the system
/// [`HbProblem::solve`] iterates on), from a fixed iterate.
pub type NewtonIteration<'a> = SystemIteration<ForcedBalance<'a>>;

impl<'a> NewtonIteration<'a> {
    /// Set-up (FFT plans, Jacobian layout, symbolic analysis) of `problem`'s forced HB
    /// equations at the iterate `x`, with the linear solver `kind`.
    pub fn forced(problem: &HbProblem<'a>, x: Vec<f64>, kind: LinearSolverKind) -> Self {
        SystemIteration::new(ForcedBalance::new(problem).expect("balance"), x, kind)
    }
}

/// One Newton iteration of any [`NewtonSystem`] (e.g. the bordered autonomous system) from a
/// fixed iterate, by [`Newton::step`]: Jacobian values, numeric LU refactorisation, solve and
/// the residual at the full step. Every call starts again from the same iterate and its
/// residual (two copies), so that every call does identical work; full steps only
/// (`min_damping = 1`), since at a converged iterate the line search would halve the step a
/// dozen times.
pub struct SystemIteration<S: NewtonSystem> {
    /// The system.
    pub system: S,
    newton: Newton,
    x0: Vec<f64>,
    r0: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
}

impl<S: NewtonSystem> SystemIteration<S> {
    /// Set-up (symbolic analysis, the residual) at the iterate `x`.
    pub fn new(system: S, x: Vec<f64>, kind: LinearSolverKind) -> Self {
        let options = NewtonOptions {
            linear_solver: kind,
            ..NewtonOptions::default()
        };
        Self::with_options(system, x, options)
    }

    /// [`SystemIteration::new`] with Newton's `options` (full steps whatever they say), set up
    /// by [`Newton::for_system`] so that `options.condense` applies.
    pub fn with_options(mut system: S, x: Vec<f64>, options: NewtonOptions) -> Self {
        let options = NewtonOptions {
            min_damping: 1.0,
            ..options
        };
        let newton = Newton::for_system(&system, options).expect("analysis");
        let mut r0 = vec![0.0; system.len()];
        system.residual(&x, &mut r0).expect("residual");
        Self {
            system,
            newton,
            r: r0.clone(),
            x: x.clone(),
            x0: x,
            r0,
        }
    }

    /// One [`Newton::step`] from the fixed iterate; returns the residual norm it reached.
    pub fn step(&mut self) -> f64 {
        self.x.copy_from_slice(&self.x0);
        self.r.copy_from_slice(&self.r0);
        self.newton
            .step(&mut self.system, &mut self.x, &mut self.r)
            .expect("step")
            .residual_after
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
