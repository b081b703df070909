//! Structures `M q'' + D q' + K q + f_nl(q, q', t) = f_ex(t)` built from matrices and local
//! elements, as [`hb_core::Mechanical`]: what a spec's `[matrices]`, `[[nonlinear]]` and
//! `[forcing]` build, usable from Rust without a spec file.
//!
//! ```
//! use hb_core::{FirstOrder, HbProblem};
//! use hb_systems::mechanical::{Element, Matrix, MechanicalSystem};
//!
//! let structure = MechanicalSystem::builder("two_dof")
//!     .dofs(["q1", "q2"])
//!     .parameter("F", 0.2)
//!     .parameter("Omega", 1.1)
//!     .mass(Matrix::identity(2))
//!     .stiffness(Matrix::dense(vec![vec![2.0.into(), (-1.0).into()], vec![(-1.0).into(), 2.0.into()]]))
//!     .rayleigh(0.0, 0.02)
//!     .element(Element::cubic_spring(["q1"], 0.5))
//!     .forcing("q1", "F*cos(Omega*t)")
//!     .forced_by("Omega")
//!     .build()?;
//! // The first-order view is what problems take; they balance the second-order form.
//! let view = FirstOrder::new(structure);
//! let sol = HbProblem::new(&view, 5)?.solve(None)?;
//! assert!(sol.converged() && sol.orbit.dim() == 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Matrix entries may be numbers or expressions in the parameters; element values numbers or
//! parameter names; the forcing an expression in `t` and the parameters per dof; a `force`
//! element's law an expression in `d`, `dv`, `t` and the parameters. Every expression is
//! compiled by [`crate::equations`] (exmex, symbolic derivatives).
//!
//! # Sample count for non-smooth laws
//!
//! A kink (unilateral contact, the Jenkins slider) makes the force's spectrum decay slowly, so
//! aliasing rather than truncation dominates with few samples. A structure with a piecewise
//! element reports the polynomial degree [`KINK_DEGREE`] (15) to the sample-count rule, so
//! the default is `N >= 16 H + 1` (rounded up to a fast FFT size); smooth structures get the
//! alias-free `(d + 1) H + 1` of their degree (cubic: `4 H + 1`). The sample count of a problem
//! overrides it (`HbProblem::with_samples`, the spec's `[harmonics] samples`).
//!
//! # Checks
//!
//! [`MechanicalSystemBuilder::build`] refuses (as [`MechanicalError`]): no or repeated dofs;
//! matrices that are not `n x n` or have entries outside; a missing, non-symmetric or (at the
//! parameter defaults) not positive-definite `M`; elements on unknown dofs or on more than
//! two; negative gaps, non-positive contact or Jenkins stiffness or slip force (at the
//! defaults when given as parameters); forcing on unknown dofs; expressions that do not parse.

mod builder;
mod element;
mod error;
mod expressions;
pub mod matrix_market;
#[cfg(test)]
mod switch_tests;
mod switching;
#[cfg(test)]
mod tests;

pub use builder::{Matrix, MechanicalSystemBuilder};
pub use element::{Element, ElementKind, Value, KINK_DEGREE};
pub use error::MechanicalError;

use hb_core::{
    ForcePattern, JacobianEntry, MatrixPatterns, Mechanical, MemoryEntry, Motion, PointScratch,
    SystemInfo,
};

use element::{jenkins_march, Coef, Law};
use expressions::{Forcing, ParameterExpressions};

/// Values of one matrix: expression entries first (in pattern order), then constants.
#[derive(Clone, Debug)]
struct MatrixValues {
    expressions: ParameterExpressions,
    n_expr: usize,
    constants: Vec<f64>,
}

impl MatrixValues {
    fn eval(&self, p: &[f64], out: &mut [f64]) {
        self.expressions.eval(p, &mut out[..self.n_expr]);
        out[self.n_expr..].copy_from_slice(&self.constants);
    }
}

/// How `D` is given.
#[derive(Clone, Debug)]
enum DampingValues {
    /// As a matrix.
    Matrix(Box<MatrixValues>),
    /// `a M + b K` (pattern: `M`'s then `K`'s).
    Rayleigh(Coef, Coef),
}

/// A compiled element: its law, its dofs and where its Jacobian entries start.
#[derive(Clone, Debug)]
struct Compiled {
    law: Law,
    a: usize,
    b: Option<usize>,
    /// Offsets of this element's entries in `by_q` and `by_v` (2x2 or 1 entries each).
    q_offset: usize,
    v_offset: usize,
    /// Its switching function and mode in a time integration (contacts and sliders).
    switch: Option<usize>,
    /// Its internal state (a Jenkins slider's position).
    internal: Option<usize>,
}

impl Compiled {
    #[inline]
    fn relative(&self, x: &[f64], n: usize, j: usize) -> f64 {
        x[self.a * n + j] - self.b.map_or(0.0, |b| x[b * n + j])
    }

    /// The Jacobian entries of a law on `(a, b)`: `+g` on the diagonal, `-g` off it.
    fn entries(a: usize, b: Option<usize>) -> Vec<(JacobianEntry, f64)> {
        match b {
            None => vec![(JacobianEntry::varying(a, a), 1.0)],
            Some(b) => vec![
                (JacobianEntry::varying(a, a), 1.0),
                (JacobianEntry::varying(a, b), -1.0),
                (JacobianEntry::varying(b, a), -1.0),
                (JacobianEntry::varying(b, b), 1.0),
            ],
        }
    }

    /// Adds force `f` at sample `j` (and its reaction).
    #[inline]
    fn load(&self, out: &mut [f64], n: usize, j: usize, f: f64) {
        out[self.a * n + j] += f;
        if let Some(b) = self.b {
            out[b * n + j] -= f;
        }
    }

    /// Writes derivative `g` at sample `j` into the element's entries from `offset`.
    #[inline]
    fn write(&self, out: &mut [f64], offset: usize, n: usize, j: usize, g: f64) {
        out[offset * n + j] = g;
        if self.b.is_some() {
            out[(offset + 1) * n + j] = -g;
            out[(offset + 2) * n + j] = -g;
            out[(offset + 3) * n + j] = g;
        }
    }
}

/// A structure from matrices and local elements (see the module documentation).
#[derive(Clone, Debug)]
pub struct MechanicalSystem {
    info: SystemInfo,
    patterns: MatrixPatterns,
    mass: MatrixValues,
    damping: Option<DampingValues>,
    stiffness: MatrixValues,
    forcing: Forcing,
    excited: Vec<usize>,
    elements: Vec<Compiled>,
    force_pattern: ForcePattern,
    hysteretic: bool,
    /// The number of switching elements.
    switches: usize,
    /// `slider_<element index>` for each Jenkins element.
    internal_names: Vec<String>,
}

impl MechanicalSystem {
    /// The number of nonlinear elements.
    pub fn element_count(&self) -> usize {
        self.elements.len()
    }
}

impl Mechanical for MechanicalSystem {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn matrix_patterns(&self) -> &MatrixPatterns {
        &self.patterns
    }

    fn matrix_values(&self, p: &[f64], m: &mut [f64], d: &mut [f64], k: &mut [f64]) {
        self.mass.eval(p, m);
        self.stiffness.eval(p, k);
        match &self.damping {
            None => {}
            Some(DampingValues::Matrix(v)) => v.eval(p, d),
            Some(DampingValues::Rayleigh(a, b)) => {
                let (a, b) = (a.at(p), b.at(p));
                let (dm, dk) = d.split_at_mut(m.len());
                for (o, &v) in dm.iter_mut().zip(m.iter()) {
                    *o = a * v;
                }
                for (o, &v) in dk.iter_mut().zip(k.iter()) {
                    *o = b * v;
                }
            }
        }
    }

    fn excitation(&self, t: f64, p: &[f64], out: &mut [f64]) {
        self.forcing.eval(t, p, out);
    }

    fn excited_dofs(&self) -> Vec<usize> {
        self.excited.clone()
    }

    fn force_pattern(&self) -> ForcePattern {
        self.force_pattern.clone()
    }

    fn force(&self, t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for e in &self.elements {
            let (d, dv) = (e.relative(q, 1, 0), e.relative(v, 1, 0));
            let (f, _, _) = e.law.eval(d, dv, t, p);
            e.load(out, 1, 0, f);
        }
    }

    fn force_jacobian(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        p: &[f64],
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        for e in &self.elements {
            let (d, dv) = (e.relative(q, 1, 0), e.relative(v, 1, 0));
            let (_, gd, gv) = e.law.eval(d, dv, t, p);
            let (uq, uv) = e.law.uses();
            if uq {
                e.write(by_q, e.q_offset, 1, 0, gd);
            }
            if uv {
                e.write(by_v, e.v_offset, 1, 0, gv);
            }
        }
    }

    fn hysteretic(&self) -> bool {
        self.hysteretic
    }

    fn switch_count(&self) -> usize {
        self.switches
    }

    fn internal_names(&self) -> &[String] {
        &self.internal_names
    }

    fn initial_modes(
        &self,
        t: f64,
        q: &[f64],
        v: &[f64],
        w: &mut [f64],
        p: &[f64],
        modes: &mut [i8],
    ) {
        let _ = t;
        for e in &self.elements {
            if let Some(k) = e.switch {
                let (d, dv) = (e.relative(q, 1, 0), e.relative(v, 1, 0));
                let z = e.internal.map(|i| &mut w[i]);
                modes[k] = switching::initial(&e.law, d, dv, z, p);
            }
        }
    }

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
        out.iter_mut().for_each(|o| *o = 0.0);
        for e in &self.elements {
            let (d, dv) = (e.relative(q, 1, 0), e.relative(v, 1, 0));
            let f = match e.switch {
                Some(k) => {
                    let z = e.internal.map_or(0.0, |i| w[i]);
                    let (f, rate) = switching::force(&e.law, modes[k], d, dv, z, p);
                    if let Some(i) = e.internal {
                        dw[i] = rate;
                    }
                    f
                }
                None => e.law.eval(d, dv, t, p).0,
            };
            e.load(out, 1, 0, f);
        }
    }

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
        let _ = t;
        for e in &self.elements {
            if let Some(k) = e.switch {
                let (d, dv) = (e.relative(q, 1, 0), e.relative(v, 1, 0));
                let z = e.internal.map_or(0.0, |i| w[i]);
                out[k] = switching::function(&e.law, modes[k], d, dv, z, p);
            }
        }
    }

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
        let _ = (t, v);
        if let Some(e) = self.elements.iter().find(|e| e.switch == Some(k)) {
            let d = e.relative(q, 1, 0);
            let z = e.internal.map(|i| &mut w[i]);
            modes[k] = switching::next(&e.law, modes[k], d, z, p);
        }
    }

    fn periodic_forces(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut [f64],
    ) {
        self.march(motion, p, scratch, Some(out), None);
    }

    fn periodic_force_jacobians(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        self.march(motion, p, scratch, None, Some((by_q, by_v)));
    }

    fn periodic_memory_jacobian(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut Vec<MemoryEntry>,
    ) {
        self.memory(motion, p, scratch, out);
    }
}

impl MechanicalSystem {
    /// The sample couplings of every Jenkins element (see
    /// [`Mechanical::periodic_memory_jacobian`]), marched through `scratch.f` (grown once to
    /// `4 N`: relative motion, force, tangent, source sample).
    fn memory(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut Vec<MemoryEntry>,
    ) {
        out.clear();
        let n = motion.samples();
        if scratch.f.len() < 4 * n {
            scratch.f.resize(4 * n, 0.0);
        }
        for e in &self.elements {
            let Law::Jenkins { stiffness, slip } = &e.law else {
                continue;
            };
            let k = stiffness.at(p);
            let (d, rest) = scratch.f.split_at_mut(n);
            let (fs, rest) = rest.split_at_mut(n);
            let (gs, src) = rest.split_at_mut(n);
            for (j, dj) in d.iter_mut().enumerate() {
                *dj = e.relative(motion.q, n, j);
            }
            jenkins_march(d, k, slip.at(p), fs, gs, Some(&mut src[..n]));
            let signs: &[f64] = if e.b.is_some() {
                &[1.0, -1.0, -1.0, 1.0]
            } else {
                &[1.0]
            };
            for (j, &s) in src[..n].iter().enumerate() {
                if s < 0.0 {
                    continue;
                }
                for (w, &sg) in signs.iter().enumerate() {
                    out.push(MemoryEntry {
                        entry: e.q_offset + w,
                        sample: j,
                        source: s as usize,
                        value: -k * sg,
                    });
                }
            }
        }
    }

    /// Element by element over the period: forces into `forces` and/or Jacobian samples into
    /// `jacobians`. Jenkins elements march twice through `scratch.f`, grown once (at the
    /// first call of a balance) to `3 N` for the relative motion, force and tangent.
    fn march(
        &self,
        motion: Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        mut forces: Option<&mut [f64]>,
        mut jacobians: Option<(&mut [f64], &mut [f64])>,
    ) {
        let n = motion.samples();
        if let Some(f) = forces.as_deref_mut() {
            f.iter_mut().for_each(|v| *v = 0.0);
        }
        if scratch.f.len() < 3 * n {
            scratch.f.resize(3 * n, 0.0);
        }
        for e in &self.elements {
            if let Law::Jenkins { stiffness, slip } = &e.law {
                let (d, rest) = scratch.f.split_at_mut(n);
                let (fs, gs) = rest.split_at_mut(n);
                for (j, dj) in d.iter_mut().enumerate() {
                    *dj = e.relative(motion.q, n, j);
                }
                jenkins_march(d, stiffness.at(p), slip.at(p), fs, gs, None);
                for j in 0..n {
                    if let Some(f) = forces.as_deref_mut() {
                        e.load(f, n, j, fs[j]);
                    }
                    if let Some((jq, _)) = jacobians.as_mut() {
                        e.write(jq, e.q_offset, n, j, gs[j]);
                    }
                }
                continue;
            }
            let (uq, uv) = e.law.uses();
            for (j, &t) in motion.times.iter().enumerate() {
                let (d, dv) = (e.relative(motion.q, n, j), e.relative(motion.v, n, j));
                let (f, gd, gv) = e.law.eval(d, dv, t, p);
                if let Some(out) = forces.as_deref_mut() {
                    e.load(out, n, j, f);
                }
                if let Some((jq, jv)) = jacobians.as_mut() {
                    if uq {
                        e.write(jq, e.q_offset, n, j, gd);
                    }
                    if uv {
                        e.write(jv, e.v_offset, n, j, gv);
                    }
                }
            }
        }
    }
}
