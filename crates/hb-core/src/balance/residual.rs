//! The harmonic-balance residual `R(X) = omega D X - P f(E X, t)` and its exact Jacobian,
//! evaluated by FFT collocation.
//!
//! `E` maps coefficients to `N` time samples (inverse real FFT), `f` is evaluated at each sample
//! time `t_j = tau_j / omega`, and `P` projects back onto each state's kept harmonics (forward
//! real FFT). `D` differentiates with respect to `tau = omega t`. `f` and its Jacobian are
//! evaluated at all samples in one call ([`Dynamics::rhs_samples`],
//! [`Dynamics::jacobian_samples`]) and checked for finiteness afterwards. All buffers are made
//! in [`Balance::new`]; [`Balance::residual`] and [`Balance::jacobian`] do not allocate.

use crate::balance::jacobian::JacobianLayout;
use crate::balance::samples::FiniteCheck;
use crate::error::HbError;
use crate::model::batch::{SampleBatch, SampleScratch};
use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::SpectralBasis;
use crate::spectral::collocation::Collocation;

/// The AFT evaluator of one system on one basis, with all its buffers.
pub struct Balance<'a> {
    system: &'a dyn Dynamics,
    basis: SpectralBasis,
    entries: Vec<JacobianEntry>,
    layout: JacobianLayout,
    col: Collocation,
    /// State samples, state-major: `xs[i * N + j]`.
    xs: Vec<f64>,
    /// Right-hand side samples, state-major.
    fs: Vec<f64>,
    /// Jacobian-entry samples, entry-major: `js[e * N + j]`.
    js: Vec<f64>,
    /// The sample times `t_j = tau_j / omega` at `omega` = [`Self::times_omega`].
    times: Vec<f64>,
    /// The frequency `times` were computed at (NaN before the first evaluation).
    times_omega: f64,
    /// The per-sample scratch of the default batched methods, for `f` and for `df/dx`.
    f_scratch: SampleScratch,
    j_scratch: SampleScratch,
    coeff: Vec<f64>,
    two_sided: Vec<num_complex::Complex64>,
}

impl<'a> Balance<'a> {
    /// Sets up the evaluator: plans the FFTs, analyses the Jacobian's block structure and
    /// allocates every buffer.
    pub fn new(system: &'a dyn Dynamics, basis: SpectralBasis) -> Result<Self, HbError> {
        let n_states = system.info().dim();
        if basis.states().len() != n_states {
            return Err(HbError::InvalidInput(format!(
                "the basis has {} states but the system `{}` has {n_states}",
                basis.states().len(),
                system.info().name()
            )));
        }
        let entries = system.jacobian_pattern();
        if let Some(bad) = entries
            .iter()
            .find(|e| e.row >= n_states || e.col >= n_states)
        {
            return Err(HbError::InvalidInput(format!(
                "Jacobian pattern entry ({}, {}) is outside the {n_states} states",
                bad.row, bad.col
            )));
        }
        let n = basis.samples();
        let layout = JacobianLayout::new(&basis, &entries);
        let max_len = basis.states().iter().map(|s| s.len()).max().unwrap_or(0);
        Ok(Self {
            system,
            col: Collocation::new(n),
            xs: vec![0.0; n_states * n],
            fs: vec![0.0; n_states * n],
            js: vec![0.0; entries.len() * n],
            times: vec![0.0; n],
            times_omega: f64::NAN,
            f_scratch: SampleScratch::new(n_states, n_states),
            j_scratch: SampleScratch::new(n_states, entries.len()),
            coeff: vec![0.0; max_len],
            two_sided: vec![
                num_complex::Complex64::new(0.0, 0.0);
                JacobianLayout::scratch_len(&basis)
            ],
            layout,
            entries,
            basis,
        })
    }

    /// The spectral basis.
    pub fn basis(&self) -> &SpectralBasis {
        &self.basis
    }

    /// The system.
    pub fn system(&self) -> &'a dyn Dynamics {
        self.system
    }

    /// The sparsity pattern of `dR/dX`.
    pub fn pattern(&self) -> &SparsityPattern {
        self.layout.pattern()
    }

    /// The number of unknown coefficients.
    pub fn len(&self) -> usize {
        self.basis.len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.basis.is_empty()
    }

    /// The time of sample `j` at base frequency `omega`.
    pub fn sample_time(&self, j: usize, omega: f64) -> f64 {
        self.basis.tau(j) / omega
    }

    /// Samples every state from the coefficients `x` into the internal buffer, and the sample
    /// times at `omega` (kept while `omega` does not change).
    fn synthesize(&mut self, x: &[f64], omega: f64) {
        if omega.to_bits() != self.times_omega.to_bits() {
            for (j, t) in self.times.iter_mut().enumerate() {
                *t = self.basis.tau(j) / omega;
            }
            self.times_omega = omega;
        }
        let n = self.basis.samples();
        for (i, sb) in self.basis.states().iter().enumerate() {
            self.col.to_time(
                sb,
                &x[sb.offset..sb.offset + sb.len()],
                &mut self.xs[i * n..(i + 1) * n],
            );
        }
    }

    /// Writes `R(X)` into `r` at base frequency `omega` and parameters `p`.
    pub fn residual(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        r: &mut [f64],
    ) -> Result<(), HbError> {
        let n = self.basis.samples();
        self.synthesize(x, omega);
        let mut batch =
            SampleBatch::new(&self.times, &self.xs, p, &mut self.fs, &mut self.f_scratch)?;
        self.system.rhs_samples(&mut batch);
        let check = FiniteCheck {
            what: "f",
            names: self.system.info().state_names(),
        };
        check.run(
            &self.times,
            (0..self.f_scratch.dim()).map(|i| (i, i)),
            &self.fs,
        )?;
        for (i, sb) in self.basis.states().iter().enumerate() {
            let len = sb.len();
            self.col
                .to_coeffs(sb, &self.fs[i * n..(i + 1) * n], &mut self.coeff[..len]);
            let xi = &x[sb.offset..sb.offset + len];
            let ri = &mut r[sb.offset..sb.offset + len];
            for (a, v) in ri.iter_mut().enumerate() {
                *v = -self.coeff[a];
            }
            for (m, &k) in sb.harmonics.iter().enumerate() {
                let a = sb.cos_index(m);
                let kw = omega * k as f64;
                ri[a] += kw * xi[a + 1];
                ri[a + 1] -= kw * xi[a];
            }
        }
        Ok(())
    }

    /// Writes the values of `dR/dX` (in the order of [`Balance::pattern`]) at `x` into `values`.
    pub fn jacobian(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        values: &mut [f64],
    ) -> Result<(), HbError> {
        self.synthesize(x, omega);
        let mut batch =
            SampleBatch::new(&self.times, &self.xs, p, &mut self.js, &mut self.j_scratch)?;
        self.system.jacobian_samples(&mut batch);
        let check = FiniteCheck {
            what: "df/dx",
            names: self.system.info().state_names(),
        };
        let rows = self.entries.iter().enumerate().map(|(e, en)| (e, en.row));
        check.run(&self.times, rows, &self.js)?;
        self.layout.assemble(
            &self.basis,
            omega,
            &self.js,
            &mut self.col,
            &mut self.two_sided,
            values,
        );
        Ok(())
    }
}
