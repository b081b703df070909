//! The [`Dynamics`] trait: the one thing a user implements for a new periodic system
//! `x' = f(x, t, p)`.
//!
//! Required are the state and parameter names, the right-hand side and its exact Jacobian
//! `df/dx`. Everything else has a default: the sparsity pattern (dense), the parameter
//! derivative (central differences), the harmonics each state carries (all), the
//! polynomial degree used to choose an alias-free sample count (cubic), the named output
//! functionals (none) and auxiliary integrated quantities (none).
//!
//! All evaluation methods write into caller-provided buffers and must not allocate.

use crate::spectral::orbit::Orbit;
use crate::spectral::selection::HarmonicSelection;

/// A named parameter with its default value.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The name used in specs, `--set NAME=VALUE` and JSON.
    pub name: String,
    /// The value used when the spec does not set one.
    pub default: f64,
    /// A one-line description for `hb systems`.
    pub description: String,
}

impl Parameter {
    /// A parameter with a name, a default and a description.
    pub fn new(name: &str, default: f64, description: &str) -> Self {
        Self {
            name: name.to_string(),
            default,
            description: description.to_string(),
        }
    }
}

/// One structurally non-zero entry `df_row / dx_col` of the state Jacobian.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JacobianEntry {
    /// The equation index `i` of `f_i`.
    pub row: usize,
    /// The state index `j` of `x_j`.
    pub col: usize,
    /// `true` when the entry depends on the state or on time. A `false` entry is constant
    /// over the orbit (it may depend on parameters); its harmonic-balance block is then
    /// diagonal and is filled without a Fourier transform.
    pub varies: bool,
}

impl JacobianEntry {
    /// An entry that depends on the state or on time.
    pub fn varying(row: usize, col: usize) -> Self {
        Self {
            row,
            col,
            varies: true,
        }
    }

    /// An entry that is constant over the orbit (it may depend on parameters).
    pub fn constant(row: usize, col: usize) -> Self {
        Self {
            row,
            col,
            varies: false,
        }
    }
}

/// How the base angular frequency `omega` of the periodic solution is fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrequencyKind {
    /// A forced system: `omega` is the parameter with this index (e.g. the forcing `Omega`).
    Parameter(usize),
    /// A self-excited system: `omega` is an unknown, closed by a phase condition.
    Autonomous,
}

/// A periodic system `x' = f(x, t, p)`.
///
/// Implementors give names, the right-hand side and its exact Jacobian; the harmonic-balance
/// machinery in this crate does the rest. The trait is object safe, so user-defined systems
/// (e.g. parsed from a TOML spec) and builtins can both be used as `&dyn Dynamics`.
///
/// Contract for the evaluation methods: `x` has [`Dynamics::dim`] entries, `p` has one entry
/// per [`Dynamics::parameters`] in that order, and output slices have the documented lengths.
/// They must not allocate.
pub trait Dynamics: Send + Sync {
    /// A short identifier such as `"sleigh"`.
    fn name(&self) -> &str;

    /// The state names, in the order of `x`.
    fn state_names(&self) -> Vec<String>;

    /// The parameters with their defaults, in the order of `p`.
    fn parameters(&self) -> Vec<Parameter>;

    /// How the base frequency is fixed.
    fn frequency(&self) -> FrequencyKind;

    /// Writes `f(x, t, p)` into `out` (length `dim`).
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]);

    /// Writes the structurally non-zero entries of `df/dx` at `(x, t, p)` into `values`, in the
    /// order of [`Dynamics::jacobian_pattern`]. The values must be exact (analytic or
    /// symbolic), not finite differences.
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]);

    /// The number of states.
    fn dim(&self) -> usize {
        self.state_names().len()
    }

    /// The sparsity pattern of `df/dx`. Default: every entry, row-major, all varying.
    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        let n = self.dim();
        (0..n)
            .flat_map(|i| (0..n).map(move |j| JacobianEntry::varying(i, j)))
            .collect()
    }

    /// Writes `df/dp_k` at `(x, t, p)` into `out` (length `dim`), at fixed `t`.
    ///
    /// The default uses central differences with step `1e-6 (1 + |p_k|)`; `p` is perturbed in
    /// place and restored, `scratch` has length `dim`.
    fn rhs_param_derivative(
        &self,
        t: f64,
        x: &[f64],
        p: &mut [f64],
        k: usize,
        out: &mut [f64],
        scratch: &mut [f64],
    ) {
        let pk = p[k];
        let h = 1e-6 * (1.0 + pk.abs());
        p[k] = pk + h;
        self.rhs(t, x, p, out);
        p[k] = pk - h;
        self.rhs(t, x, p, scratch);
        p[k] = pk;
        for (o, s) in out.iter_mut().zip(scratch.iter()) {
            *o = (*o - *s) / (2.0 * h);
        }
    }

    /// The harmonics state `state` carries. Default: all.
    fn harmonics(&self, state: usize) -> HarmonicSelection {
        let _ = state;
        HarmonicSelection::All
    }

    /// The polynomial degree `d` of `f` in the states, used for the alias-free sample count
    /// `N >= (d + 1) H + 1`. `None` means "not a polynomial"; the default rule then treats it
    /// as cubic. Default: `None`.
    fn polynomial_degree(&self) -> Option<u32> {
        None
    }

    /// Names of scalar output functionals computed from a periodic solution (e.g. `v_net`).
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Evaluates output `index` of [`Dynamics::output_names`] on a periodic solution.
    fn output(&self, index: usize, orbit: &Orbit, p: &[f64]) -> f64 {
        let _ = (index, orbit, p);
        f64::NAN
    }

    /// Names of scalar outputs measured on one period of a time simulation (e.g. the sleigh's
    /// `v_net` from the distance travelled and its settled `heading`). An output that shares a
    /// name with one of [`Dynamics::output_names`] is compared with it by `hb validate`.
    fn simulation_output_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Evaluates simulation output `index` on one period: `values[s]` holds the states then
    /// the auxiliary quantities at `times[s]`, uniformly spaced, the period's end included
    /// (`times.last() - times[0]` is the period).
    fn simulation_output(
        &self,
        index: usize,
        times: &[f64],
        values: &[Vec<f64>],
        p: &[f64],
    ) -> f64 {
        let _ = (index, times, values, p);
        f64::NAN
    }

    /// Names of auxiliary quantities integrated alongside the state in time simulations but
    /// not part of the periodic state (e.g. the sleigh's heading and position).
    fn auxiliary_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Writes the derivatives of the auxiliary quantities `z` into `out` (length
    /// `auxiliary_names().len()`).
    fn auxiliary_rhs(&self, t: f64, x: &[f64], z: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, x, z, p);
        out.iter_mut().for_each(|o| *o = 0.0);
    }
}
