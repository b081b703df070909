//! The harmonic-balance residual `R(X) = omega D X - P f(E X, t)` and its exact Jacobian,
//! evaluated by FFT collocation.
//!
//! `E` maps coefficients to `N` time samples (inverse real FFT), `f` is evaluated at each sample
//! time `t_j = tau_j / omega`, and `P` projects back onto each state's kept harmonics (forward
//! real FFT). `D` differentiates with respect to `tau = omega t`. All buffers are made in
//! [`Balance::new`]; [`Balance::residual`] and [`Balance::jacobian`] do not allocate.

use crate::balance::jacobian::JacobianLayout;
use crate::balance::samples::{SampleLoop, Store};
use crate::error::HbError;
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
    x_at: Vec<f64>,
    f_at: Vec<f64>,
    j_at: Vec<f64>,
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
            x_at: vec![0.0; n_states],
            f_at: vec![0.0; n_states],
            j_at: vec![0.0; entries.len()],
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

    /// Samples every state from the coefficients `x` into the internal buffer.
    fn synthesize(&mut self, x: &[f64]) {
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
        self.synthesize(x);
        let (xs, x_at, basis, system) = (&self.xs, &mut self.x_at, &self.basis, self.system);
        let check = SampleLoop {
            what: "f",
            names: system.info().state_names(),
            store: Store::Set,
        };
        let states = (0..self.f_at.len()).map(|i| (i, i));
        check.run(n, states, &mut self.f_at, &mut self.fs, |j, f_at| {
            gather(xs, n, j, x_at);
            let t = basis.tau(j) / omega;
            system.rhs(t, x_at, p, f_at);
            t
        })?;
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
        let n = self.basis.samples();
        self.synthesize(x);
        let (xs, x_at, basis, system) = (&self.xs, &mut self.x_at, &self.basis, self.system);
        let check = SampleLoop {
            what: "df/dx",
            names: system.info().state_names(),
            store: Store::Set,
        };
        let rows = self.entries.iter().enumerate().map(|(e, en)| (e, en.row));
        check.run(n, rows, &mut self.j_at, &mut self.js, |j, j_at| {
            gather(xs, n, j, x_at);
            let t = basis.tau(j) / omega;
            system.jacobian(t, x_at, p, j_at);
            t
        })?;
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

/// The state at sample `j` from the state-major samples `xs` (`n` per state).
fn gather(xs: &[f64], n: usize, j: usize, x_at: &mut [f64]) {
    for (i, xa) in x_at.iter_mut().enumerate() {
        *xa = xs[i * n + j];
    }
}
