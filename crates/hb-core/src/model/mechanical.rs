//! The [`Mechanical`] trait: a structure `M q'' + D q' + K q + f_nl(t, q, q', p) = f_ex(t, p)`
//! in second-order form, beside [`Dynamics`](crate::model::dynamics::Dynamics).
//!
//! The description is the same [`SystemInfo`] (its states are the coordinates `q`, the dofs).
//! The matrices are given as fixed sparsity patterns ([`MatrixPatterns`]) whose values may
//! depend on the parameters ([`Mechanical::matrix_values`]); the balance reads them again only
//! when the parameters change. The nonlinear force has two exact Jacobians, by `q` and by `q'`,
//! each with a pattern of [`JacobianEntry`] ([`ForcePattern`]).
//!
//! Forces are evaluated over a whole period of samples ([`Mechanical::periodic_forces`]) so
//! that hysteretic elements (dry friction with a slider's history) can march over the samples;
//! the default implementations call the pointwise [`Mechanical::force`] at each sample. A system
//! whose force has memory says so by [`Mechanical::hysteretic`]; its pointwise force is then not
//! defined and the first-order view ([`crate::model::first_order`]) cannot integrate it in time.
//!
//! All evaluation methods write into caller-provided buffers and must not allocate.

use crate::model::dynamics::JacobianEntry;
use crate::model::info::SystemInfo;
use crate::model::output::Outputs;
use crate::model::simulation::SimulationExtras;

/// The structurally non-zero `(row, col)` positions of `M`, `D` and `K`, each in the order in
/// which [`Mechanical::matrix_values`] writes its values. A position may appear more than
/// once, in one matrix or in several: the values at repeated positions add.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MatrixPatterns {
    /// The positions of the mass matrix `M`.
    pub mass: Vec<(usize, usize)>,
    /// The positions of the damping matrix `D`.
    pub damping: Vec<(usize, usize)>,
    /// The positions of the stiffness matrix `K`.
    pub stiffness: Vec<(usize, usize)>,
}

/// The patterns of the two Jacobians of `f_nl`: by the displacements `q` and by the
/// velocities `q'`. `row` is the force component, `col` the dof.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ForcePattern {
    /// The entries of `df_nl/dq`.
    pub by_q: Vec<JacobianEntry>,
    /// The entries of `df_nl/dq'`.
    pub by_v: Vec<JacobianEntry>,
}

impl ForcePattern {
    /// The dofs a nonlinear force acts on (rows of either pattern), ascending, without repeats.
    pub fn rows(&self) -> Vec<usize> {
        let mut r: Vec<usize> = self.by_q.iter().chain(&self.by_v).map(|e| e.row).collect();
        r.sort_unstable();
        r.dedup();
        r
    }
}

/// The motion over one period of samples, dof-major: `q[i * N + j]` is dof `i` at time
/// `times[j]`, `N = times.len()`; `v` holds the velocities the same way.
#[derive(Clone, Copy, Debug)]
pub struct Motion<'s> {
    /// The sample times.
    pub times: &'s [f64],
    /// The displacements, dof-major.
    pub q: &'s [f64],
    /// The velocities, dof-major.
    pub v: &'s [f64],
}

impl Motion<'_> {
    /// The number of samples `N`.
    pub fn samples(&self) -> usize {
        self.times.len()
    }
}

/// A structure `M q'' + D q' + K q + f_nl(t, q, q', p) = f_ex(t, p)`.
///
/// Contract: `q` and `v` have `info().dim()` entries, `p` one entry per parameter, and the
/// output slices the documented lengths. `M` must be symmetric positive definite at every
/// parameter value used (builders check it at their defaults).
pub trait Mechanical: Send + Sync {
    /// The name, the dofs (as states), parameters, frequency rule and hints.
    fn info(&self) -> &SystemInfo;

    /// The sparsity patterns of `M`, `D` and `K`, read once per problem.
    fn matrix_patterns(&self) -> &MatrixPatterns;

    /// Writes the values of `M`, `D` and `K` at parameters `p`, in the orders of
    /// [`Mechanical::matrix_patterns`].
    fn matrix_values(
        &self,
        p: &[f64],
        mass: &mut [f64],
        damping: &mut [f64],
        stiffness: &mut [f64],
    );

    /// Writes the external force `f_ex(t, p)` (length `dim`).
    fn excitation(&self, t: f64, p: &[f64], out: &mut [f64]);

    /// The dofs on which `f_ex` can be non-zero. Default: every dof.
    fn excited_dofs(&self) -> Vec<usize> {
        (0..self.info().dim()).collect()
    }

    /// The patterns of the Jacobians of `f_nl`. Default: no nonlinear force.
    fn force_pattern(&self) -> ForcePattern {
        ForcePattern::default()
    }

    /// Writes `f_nl(t, q, v, p)` (length `dim`) at one instant. Default: zero. A hysteretic
    /// system (see [`Mechanical::hysteretic`]) writes the force with the history reset.
    fn force(&self, t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, q, v, p);
        out.iter_mut().for_each(|o| *o = 0.0);
    }

    /// Writes the values of `df_nl/dq` and `df_nl/dq'` at one instant, in the orders of
    /// [`ForcePattern::by_q`] and [`ForcePattern::by_v`]. Default: nothing (no entries).
    fn force_jacobian(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &[f64],
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        let _ = (t, q, v, p, by_q, by_v);
    }

    /// Whether the force has memory (a slider's state): it is then defined only over a whole
    /// period ([`Mechanical::periodic_forces`]). Default: `false`.
    fn hysteretic(&self) -> bool {
        false
    }

    /// The number of piecewise elements whose switches a time integration locates (contacts,
    /// sliders), each with a mode and a switching function (see
    /// [`crate::model::switched`]). Default: none.
    fn switch_count(&self) -> usize {
        0
    }

    /// The names of the internal states a time integration carries (a Jenkins slider's
    /// position), in the order of `w` below. Default: none.
    fn internal_names(&self) -> &[String] {
        &[]
    }

    /// Sets `modes` (one per switching element) to the ones that hold at `(t, q, v, w)`, and
    /// moves internal states that are not admissible onto their limit. Default: nothing.
    #[allow(clippy::too_many_arguments)]
    fn initial_modes(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        w: &mut [f64],
        p: &[f64],
        modes: &mut [i8],
    ) {
        let _ = (t, q, v, w, p, modes);
    }

    /// Writes `f_nl` in the fixed `modes` with internal states `w` into `out` and their
    /// derivatives into `dw`: the smooth extension of each mode past its switch. Default:
    /// [`Mechanical::force`], no internal states.
    #[allow(clippy::too_many_arguments)]
    fn mode_force(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        w: &[f64],
        modes: &[i8],
        p: &[f64],
        out: &mut [f64],
        dw: &mut [f64],
    ) {
        let _ = (w, modes, dw);
        self.force(t, q, v, p, out);
    }

    /// Writes the switching functions in `modes` (length [`Mechanical::switch_count`]):
    /// positive while each element's mode holds. Default: nothing.
    #[allow(clippy::too_many_arguments)]
    fn switching(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        w: &[f64],
        modes: &[i8],
        p: &[f64],
        out: &mut [f64],
    ) {
        let _ = (t, q, v, w, modes, p, out);
    }

    /// Changes the mode of switching element `k`, whose function has just reached zero.
    /// Default: nothing.
    #[allow(clippy::too_many_arguments)]
    fn switch(
        &self,
        k: usize,
        t: f64,
        q: &[f64],
        v: &[f64],
        w: &mut [f64],
        modes: &mut [i8],
        p: &[f64],
    ) {
        let _ = (k, t, q, v, w, modes, p);
    }

    /// Writes `f_nl` at every sample of a periodic `motion` into `out` (dof-major like the
    /// motion). Default: [`Mechanical::force`] at each sample, through `scratch`.
    fn periodic_forces(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut [f64],
    ) {
        let n = motion.samples();
        for (j, &t) in motion.times.iter().enumerate() {
            scratch.gather(motion, j);
            self.force(t, &scratch.q, &scratch.v, p, &mut scratch.f);
            for (i, &f) in scratch.f.iter().enumerate() {
                out[i * n + j] = f;
            }
        }
    }

    /// Writes the Jacobian entries at every sample of a periodic `motion`, entry-major:
    /// `by_q[e * N + j]`, `by_v[e * N + j]`. Default: [`Mechanical::force_jacobian`] at each
    /// sample.
    fn periodic_force_jacobians(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        let n = motion.samples();
        for (j, &t) in motion.times.iter().enumerate() {
            scratch.gather(motion, j);
            self.force_jacobian(
                t,
                &scratch.q,
                &scratch.v,
                p,
                &mut scratch.jq,
                &mut scratch.jv,
            );
            for (e, &g) in scratch.jq.iter().enumerate() {
                by_q[e * n + j] = g;
            }
            for (e, &g) in scratch.jv.iter().enumerate() {
                by_v[e * n + j] = g;
            }
        }
    }

    /// The Jacobian entries of a hysteretic force that couple different samples: each
    /// [`MemoryEntry`] adds `value` to `d f_row(t_sample) / d q_col(t_source)` for the `by_q`
    /// entry `entry` (whose `row`, `col` it shares). The balance adds them to the blocks of
    /// those entries, which makes the Jacobian of a marched force exact. `out` is cleared
    /// first; it keeps its capacity between calls. Default: none.
    fn periodic_memory_jacobian(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut Vec<MemoryEntry>,
    ) {
        let _ = (motion, p, scratch);
        out.clear();
    }

    /// The system's own output functionals of a periodic solution, if any. Default: none.
    fn outputs(&self) -> Option<&dyn Outputs> {
        None
    }

    /// Simulation extras, if any. Default: none.
    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        None
    }
}

/// One Jacobian entry of a hysteretic force between two samples (see
/// [`Mechanical::periodic_memory_jacobian`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemoryEntry {
    /// The index of the `by_q` entry (force row, dof column) it belongs to.
    pub entry: usize,
    /// The sample of the force.
    pub sample: usize,
    /// The sample of the displacement it depends on.
    pub source: usize,
    /// The derivative.
    pub value: f64,
}

/// Per-instant buffers for the default periodic evaluations, made once per balance.
#[derive(Clone, Debug, Default)]
pub struct PointScratch {
    /// Displacements at one instant.
    pub q: Vec<f64>,
    /// Velocities at one instant.
    pub v: Vec<f64>,
    /// Forces at one instant.
    pub f: Vec<f64>,
    /// `df/dq` entries at one instant.
    pub jq: Vec<f64>,
    /// `df/dq'` entries at one instant.
    pub jv: Vec<f64>,
}

impl PointScratch {
    /// Buffers for `dim` dofs and the given pattern.
    pub fn new(dim: usize, pattern: &ForcePattern) -> Self {
        Self {
            q: vec![0.0; dim],
            v: vec![0.0; dim],
            f: vec![0.0; dim],
            jq: vec![0.0; pattern.by_q.len()],
            jv: vec![0.0; pattern.by_v.len()],
        }
    }

    /// Copies sample `j` of `motion` into `q` and `v`.
    pub fn gather(&mut self, motion: Motion<'_>, j: usize) {
        let n = motion.samples();
        for i in 0..self.q.len() {
            self.q[i] = motion.q[i * n + j];
            self.v[i] = motion.v[i * n + j];
        }
    }
}

/// Checks the patterns of `system` against its dof count: every matrix position and force
/// entry must lie inside the `dim x dim` square. Returns a description of the first bad one.
pub fn check_patterns(system: &dyn Mechanical) -> Result<(), String> {
    let n = system.info().dim();
    let mats = system.matrix_patterns();
    for (name, pos) in [
        ("M", &mats.mass),
        ("D", &mats.damping),
        ("K", &mats.stiffness),
    ] {
        if let Some(&(r, c)) = pos.iter().find(|&&(r, c)| r >= n || c >= n) {
            return Err(format!("{name} entry ({r}, {c}) is outside the {n} dofs"));
        }
    }
    let f = system.force_pattern();
    if let Some(e) = f
        .by_q
        .iter()
        .chain(&f.by_v)
        .find(|e| e.row >= n || e.col >= n)
    {
        return Err(format!(
            "force Jacobian entry ({}, {}) is outside the {n} dofs",
            e.row, e.col
        ));
    }
    Ok(())
}
