//! The [`Dynamics`] trait: the one thing a user implements for a new periodic system
//! `x' = f(x, t, p)`.
//!
//! Required are the description ([`Dynamics::info`], a [`SystemInfo`] given once), the
//! right-hand side and its exact Jacobian `df/dx`. The sparsity pattern defaults to dense; the
//! capabilities a system may add (named outputs, simulation extras) default to none.
//!
//! All evaluation methods write into caller-provided buffers and must not allocate. The
//! harmonic-balance evaluator asks for all collocation samples of an orbit at once
//! ([`Dynamics::rhs_samples`], [`Dynamics::jacobian_samples`], a [`SampleBatch`]); their defaults
//! call the per-sample methods once per sample, and a system that can share work between
//! samples (an interpreter's dispatch, a loop the compiler vectorises) overrides them.

use crate::model::batch::SampleBatch;
use crate::model::info::SystemInfo;
use crate::model::mechanical::Mechanical;
use crate::model::output::Outputs;
use crate::model::simulation::SimulationExtras;
use crate::model::switched::Switched;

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

    /// The dense pattern of `n` states: every entry, row-major, all varying.
    pub fn dense(n: usize) -> Vec<Self> {
        (0..n)
            .flat_map(|i| (0..n).map(move |j| Self::varying(i, j)))
            .collect()
    }
}

/// A periodic system `x' = f(x, t, p)`.
///
/// Implementors describe the system once ([`SystemInfo`]) and give the right-hand side and
/// its exact Jacobian; the harmonic-balance machinery in this crate does the rest. The trait
/// is object safe, so user-defined systems (e.g. built from equation strings) and builtins
/// can both be used as `&dyn Dynamics`; the optional capabilities are found through the
/// object by [`Dynamics::outputs`] and [`Dynamics::simulation`].
///
/// Contract for the evaluation methods: `x` has `info().dim()` entries, `p` has one entry per
/// parameter of [`SystemInfo::parameters`] in that order, and output slices have the
/// documented lengths. They must not allocate. The batched methods ([`Dynamics::rhs_samples`],
/// [`Dynamics::jacobian_samples`]) get the same at every sample of a [`SampleBatch`] (whose
/// lengths are checked when it is made) and must write, at each sample, the value the
/// per-sample method gives there (`hb_core::check::check_dynamics` compares them to `1e-12`
/// relative); they need only be overridden for speed.
pub trait Dynamics: Send + Sync {
    /// The system's name, states, parameters, frequency rule and discretisation hints.
    fn info(&self) -> &SystemInfo;

    /// Writes `f(x, t, p)` into `out` (length `dim`).
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]);

    /// Writes the structurally non-zero entries of `df/dx` at `(x, t, p)` into `values`, in the
    /// order of [`Dynamics::jacobian_pattern`]. The values must be exact (analytic or
    /// symbolic), not finite differences.
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]);

    /// Writes `f` at every sample of `batch` into its output, state-major (`f_i` at sample `j`
    /// into `values[i * N + j]`, see [`SampleBatch::parts`]): the values [`Dynamics::rhs`]
    /// gives at each sample, which is what the default does, one sample at a time. Called by
    /// [`Balance::residual`](crate::Balance::residual) once per residual; must not allocate.
    /// Non-finite values are found by the caller.
    fn rhs_samples(&self, batch: &mut SampleBatch<'_>) {
        batch.each_sample(|t, x, p, out| self.rhs(t, x, p, out));
    }

    /// Writes the Jacobian entries at every sample of `batch` into its output, entry-major
    /// (entry `e` of [`Dynamics::jacobian_pattern`] at sample `j` into `values[e * N + j]`):
    /// the values [`Dynamics::jacobian`] gives at each sample, which is what the default does.
    /// Called by [`Balance::jacobian`](crate::Balance::jacobian); must not allocate.
    fn jacobian_samples(&self, batch: &mut SampleBatch<'_>) {
        batch.each_sample(|t, x, p, out| self.jacobian(t, x, p, out));
    }

    /// The sparsity pattern of `df/dx`, read once when a problem is set up. Default: every
    /// entry, row-major, all varying ([`JacobianEntry::dense`]).
    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        JacobianEntry::dense(self.info().dim())
    }

    /// The system's own output functionals of a periodic solution, if it has any. Default:
    /// none.
    fn outputs(&self) -> Option<&dyn Outputs> {
        None
    }

    /// Quantities integrated alongside the state in time simulations and outputs measured on
    /// a simulated period, if the system has any. Default: none.
    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        None
    }

    /// The structure in second-order form this system is the first-order view of, if any
    /// ([`crate::model::first_order::FirstOrder`]). An [`HbProblem`](crate::HbProblem) made from
    /// such a system balances the second-order form. Default: none.
    fn mechanical(&self) -> Option<&dyn Mechanical> {
        None
    }

    /// The system's switches, if it is piecewise smooth and wants them located in time
    /// ([`Switched`]): [`simulate`](crate::simulate) then stops at each one. Default: none.
    fn switched(&self) -> Option<&dyn Switched> {
        None
    }
}
