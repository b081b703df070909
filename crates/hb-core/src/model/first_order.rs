//! The first-order view `x = (q, q')` of a [`Mechanical`] structure, as a [`Dynamics`]:
//! `q' = v`, `v' = M^-1 (f_ex - D v - K q - f_nl)`.
//!
//! It serves every first-order tool unchanged: time integration, shooting, warm starts,
//! validation and Hill's stability. Its states are the dofs followed by their velocities, named
//! `v_<dof>`. [`Dynamics::mechanical`] hands the structure back, so that an
//! [`HbProblem`](crate::problem::HbProblem) made from the view balances the second-order form
//! (the harmonics of `q` only) while the time-domain tools integrate this view.
//!
//! `M` is factored (Cholesky) when the parameters change; the factor, the dense `D` and `K` and
//! every buffer live behind a mutex made once, so evaluations allocate nothing after the first
//! one at a parameter vector. The Jacobian is dense in the velocity rows, so the view suits
//! structures of up to a few hundred dofs in time; the second-order balance itself has no such
//! limit.

use std::sync::Mutex;

use crate::model::dynamics::{Dynamics, JacobianEntry};
use crate::model::info::SystemInfo;
use crate::model::mechanical::{Mechanical, PointScratch};
use crate::model::output::Outputs;
use crate::model::simulation::SimulationExtras;
use crate::model::switched::Switched;

impl<T: Mechanical + ?Sized> Mechanical for &T {
    fn info(&self) -> &SystemInfo {
        (**self).info()
    }
    fn matrix_patterns(&self) -> &crate::model::mechanical::MatrixPatterns {
        (**self).matrix_patterns()
    }
    fn matrix_values(&self, p: &[f64], m: &mut [f64], d: &mut [f64], k: &mut [f64]) {
        (**self).matrix_values(p, m, d, k)
    }
    fn excitation(&self, t: f64, p: &[f64], out: &mut [f64]) {
        (**self).excitation(t, p, out)
    }
    fn excited_dofs(&self) -> Vec<usize> {
        (**self).excited_dofs()
    }
    fn force_pattern(&self) -> crate::model::mechanical::ForcePattern {
        (**self).force_pattern()
    }
    fn force(&self, t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        (**self).force(t, q, v, p, out)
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
        (**self).force_jacobian(t, q, v, p, by_q, by_v)
    }
    fn hysteretic(&self) -> bool {
        (**self).hysteretic()
    }
    fn periodic_forces(
        &self,
        motion: crate::model::mechanical::Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut [f64],
    ) {
        (**self).periodic_forces(motion, p, scratch, out)
    }
    fn periodic_force_jacobians(
        &self,
        motion: crate::model::mechanical::Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        by_q: &mut [f64],
        by_v: &mut [f64],
    ) {
        (**self).periodic_force_jacobians(motion, p, scratch, by_q, by_v)
    }
    fn periodic_memory_jacobian(
        &self,
        motion: crate::model::mechanical::Motion<'_>,
        p: &[f64],
        scratch: &mut PointScratch,
        out: &mut Vec<crate::model::mechanical::MemoryEntry>,
    ) {
        (**self).periodic_memory_jacobian(motion, p, scratch, out)
    }
    fn switch_count(&self) -> usize {
        (**self).switch_count()
    }
    fn internal_names(&self) -> &[String] {
        (**self).internal_names()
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
        (**self).initial_modes(t, q, v, w, p, modes)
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
        (**self).mode_force(t, q, v, w, modes, p, out, dw)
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
        (**self).switching(t, q, v, w, modes, p, out)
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
        (**self).switch(k, t, q, v, w, modes, p)
    }
    fn outputs(&self) -> Option<&dyn Outputs> {
        (**self).outputs()
    }
    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        (**self).simulation()
    }
}

/// The description of what an [`HbProblem`](crate::problem::HbProblem) of `system` balances by
/// default: the structure's (dofs as states) when `system` views one, the system's otherwise.
/// Orbits, selections and state names of solutions follow it.
pub fn balanced_info(system: &dyn Dynamics) -> &SystemInfo {
    match system.mechanical() {
        Some(structure) => structure.info(),
        None => system.info(),
    }
}

/// Dense `M` (Cholesky factor), `D`, `K` at one parameter vector and the evaluation buffers.
struct Cache {
    p: Option<Vec<f64>>,
    /// Lower Cholesky factor of `M`, row-major `n x n`.
    chol: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    m_vals: Vec<f64>,
    d_vals: Vec<f64>,
    k_vals: Vec<f64>,
    rhs: Vec<f64>,
    ex: Vec<f64>,
    f: Vec<f64>,
    jq: Vec<f64>,
    jv: Vec<f64>,
    /// `n x 2n` work matrix for the Jacobian rows.
    work: Vec<f64>,
}

/// The first-order view of a structure `S` (owned, or a reference: `&dyn Mechanical` works).
pub struct FirstOrder<S: Mechanical> {
    system: S,
    info: SystemInfo,
    /// The structure's force pattern, read once.
    pattern: crate::model::mechanical::ForcePattern,
    /// The internal states' names then the structure's own auxiliary quantities' (the
    /// auxiliary quantities of a simulation when the structure has internal states).
    auxiliary: Vec<String>,
    cache: Mutex<Cache>,
}

/// Why `M` has no Cholesky factor.
#[derive(Clone, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    /// The pivot (dof index) where the factorisation broke down.
    pub pivot: usize,
    /// The value found there (not positive).
    pub value: f64,
}

/// Factors the symmetric `n x n` row-major matrix `a` in place into its lower Cholesky factor
/// (the upper triangle is zeroed). Fails at the first non-positive pivot.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), NotPositiveDefinite> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite { pivot: j, value: d });
        }
        let l = d.sqrt();
        a[j * n + j] = l;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / l;
        }
        for k in j + 1..n {
            a[j * n + k] = 0.0;
        }
    }
    Ok(())
}

/// Solves `L L^T y = b` in place, `L` the lower factor of [`cholesky_in_place`].
fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

impl<S: Mechanical> FirstOrder<S> {
    /// The view of `system`: states `q` then `v_q`, the same parameters, frequency rule and
    /// polynomial degree, and each dof's harmonic selection for its velocity too.
    pub fn new(system: S) -> Self {
        let inner = system.info();
        let n = inner.dim();
        let mut states: Vec<String> = inner.state_names().to_vec();
        states.extend(inner.state_names().iter().map(|s| format!("v_{s}")));
        let sels = inner.hints().selections(n);
        let mut harmonics = sels.clone();
        harmonics.extend(sels);
        let info = SystemInfo::new(
            inner.name(),
            states,
            inner.parameters().to_vec(),
            inner.frequency(),
        )
        .with_harmonics(harmonics)
        .with_polynomial_degree(inner.hints().polynomial_degree);
        let mats = system.matrix_patterns();
        let pat = system.force_pattern();
        let cache = Cache {
            p: None,
            chol: vec![0.0; n * n],
            damping: vec![0.0; n * n],
            stiffness: vec![0.0; n * n],
            m_vals: vec![0.0; mats.mass.len()],
            d_vals: vec![0.0; mats.damping.len()],
            k_vals: vec![0.0; mats.stiffness.len()],
            rhs: vec![0.0; n],
            ex: vec![0.0; n],
            f: vec![0.0; n],
            jq: vec![0.0; pat.by_q.len()],
            jv: vec![0.0; pat.by_v.len()],
            work: vec![0.0; n * 2 * n],
        };
        let mut auxiliary = system.internal_names().to_vec();
        if let Some(extras) = system.simulation() {
            auxiliary.extend_from_slice(extras.auxiliary_names());
        }
        Self {
            system,
            info,
            pattern: pat,
            auxiliary,
            cache: Mutex::new(cache),
        }
    }

    /// The structure.
    pub fn structure(&self) -> &S {
        &self.system
    }

    /// Checks that `M` is positive definite at parameters `p`.
    pub fn check_mass(&self, p: &[f64]) -> Result<(), NotPositiveDefinite> {
        let mut c = self.lock();
        self.refresh(&mut c, p)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Cache> {
        self.cache.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn refresh(&self, c: &mut Cache, p: &[f64]) -> Result<(), NotPositiveDefinite> {
        if c.p.as_deref() == Some(p) {
            return Ok(());
        }
        let n = self.system.info().dim();
        let Cache {
            chol,
            damping,
            stiffness,
            m_vals,
            d_vals,
            k_vals,
            ..
        } = c;
        self.system.matrix_values(p, m_vals, d_vals, k_vals);
        let mats = self.system.matrix_patterns();
        for (dense, pos, vals) in [
            (&mut *chol, &mats.mass, &*m_vals),
            (&mut *damping, &mats.damping, &*d_vals),
            (&mut *stiffness, &mats.stiffness, &*k_vals),
        ] {
            dense.iter_mut().for_each(|v| *v = 0.0);
            for (&(i, j), &v) in pos.iter().zip(vals) {
                dense[i * n + j] += v;
            }
        }
        let factored = cholesky_in_place(chol, n);
        c.p = if factored.is_ok() {
            Some(p.to_vec())
        } else {
            None
        };
        factored
    }
}

impl<S: Mechanical> FirstOrder<S> {
    /// Writes `x' = (v, M^-1 (f_ex - D v - K q - f_nl))` into `out`, `f_nl` already in `c.f`
    /// and the matrices refreshed at `p`.
    fn accelerate(&self, c: &mut Cache, t: f64, q: &[f64], v: &[f64], p: &[f64], out: &mut [f64]) {
        let n = q.len();
        self.system.excitation(t, p, &mut c.ex);
        for i in 0..n {
            let mut s = c.ex[i] - c.f[i];
            for j in 0..n {
                s -= c.damping[i * n + j] * v[j] + c.stiffness[i * n + j] * q[j];
            }
            c.rhs[i] = s;
        }
        cholesky_solve(&c.chol, n, &mut c.rhs);
        out[..n].copy_from_slice(v);
        out[n..2 * n].copy_from_slice(&c.rhs);
    }
}

/// The structure's switches (contacts, sliders) for a time integration that locates them; its
/// internal states are the first auxiliary quantities.
impl<S: Mechanical> Switched for FirstOrder<S> {
    fn switch_count(&self) -> usize {
        self.system.switch_count()
    }

    fn internal_count(&self) -> usize {
        self.system.internal_names().len()
    }

    fn initial_modes(&self, t: f64, x: &[f64], z: &mut [f64], p: &[f64], modes: &mut [i8]) {
        let (q, v) = x.split_at(self.system.info().dim());
        let ni = self.system.internal_names().len();
        self.system.initial_modes(t, q, v, &mut z[..ni], p, modes);
    }

    fn rhs(
        &self,
        t: f64,
        x: &[f64],
        z: &[f64],
        modes: &[i8],
        p: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let (q, v) = x.split_at(self.system.info().dim());
        let ni = self.system.internal_names().len();
        let mut guard = self.lock();
        let c = &mut *guard;
        if self.refresh(c, p).is_err() {
            dx.iter_mut()
                .chain(dz.iter_mut())
                .for_each(|o| *o = f64::NAN);
            return;
        }
        let (dw, rest) = dz.split_at_mut(ni);
        self.system
            .mode_force(t, q, v, &z[..ni], modes, p, &mut c.f, dw);
        self.accelerate(c, t, q, v, p, dx);
        drop(guard);
        if let (false, Some(extras)) = (rest.is_empty(), self.system.simulation()) {
            extras.auxiliary_rhs(t, x, &z[ni..], p, rest);
        }
    }

    fn switching(&self, t: f64, x: &[f64], z: &[f64], modes: &[i8], p: &[f64], out: &mut [f64]) {
        let (q, v) = x.split_at(self.system.info().dim());
        let ni = self.system.internal_names().len();
        self.system.switching(t, q, v, &z[..ni], modes, p, out);
    }

    fn switch(&self, k: usize, t: f64, x: &[f64], z: &mut [f64], modes: &mut [i8], p: &[f64]) {
        let (q, v) = x.split_at(self.system.info().dim());
        let ni = self.system.internal_names().len();
        self.system.switch(k, t, q, v, &mut z[..ni], modes, p);
    }
}

/// A structure with internal states: they are the first auxiliary quantities (their
/// derivatives come from [`Switched::rhs`]; written as zeros here), the structure's own ones
/// follow, and its simulation outputs see the states and its own quantities only.
impl<S: Mechanical> SimulationExtras for FirstOrder<S> {
    fn auxiliary_names(&self) -> &[String] {
        &self.auxiliary
    }

    fn auxiliary_rhs(&self, t: f64, x: &[f64], z: &[f64], p: &[f64], out: &mut [f64]) {
        let ni = self.system.internal_names().len();
        let (internal, rest) = out.split_at_mut(ni);
        internal.iter_mut().for_each(|o| *o = 0.0);
        if let (false, Some(extras)) = (rest.is_empty(), self.system.simulation()) {
            extras.auxiliary_rhs(t, x, &z[ni..], p, rest);
        }
    }

    fn simulation_output_names(&self) -> &[String] {
        self.system
            .simulation()
            .map_or(&[], |e| e.simulation_output_names())
    }

    fn simulation_output(
        &self,
        index: usize,
        times: &[f64],
        values: &[Vec<f64>],
        p: &[f64],
    ) -> f64 {
        let Some(extras) = self.system.simulation() else {
            return f64::NAN;
        };
        // Once per measured period: the internal columns are cut out of a copy.
        let (n, ni) = (self.info.dim(), self.system.internal_names().len());
        let own: Vec<Vec<f64>> = values
            .iter()
            .map(|v| [&v[..n.min(v.len())], v.get(n + ni..).unwrap_or(&[])].concat())
            .collect();
        extras.simulation_output(index, times, &own, p)
    }
}

impl<S: Mechanical> Dynamics for FirstOrder<S> {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.system.info().dim();
        let (q, v) = x.split_at(n);
        let mut guard = self.lock();
        let c = &mut *guard;
        if self.refresh(c, p).is_err() {
            out.iter_mut().for_each(|o| *o = f64::NAN);
            return;
        }
        self.system.force(t, q, v, p, &mut c.f);
        self.accelerate(c, t, q, v, p, out);
    }

    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        let n = self.system.info().dim();
        let (q, v) = x.split_at(n);
        let mut guard = self.lock();
        let c = &mut *guard;
        if self.refresh(c, p).is_err() {
            values.iter_mut().for_each(|o| *o = f64::NAN);
            return;
        }
        self.system.force_jacobian(t, q, v, p, &mut c.jq, &mut c.jv);
        // work = -[K + df/dq, D + df/dv], then M^-1 column by column.
        let w = 2 * n;
        for i in 0..n {
            for j in 0..n {
                c.work[i * w + j] = -c.stiffness[i * n + j];
                c.work[i * w + n + j] = -c.damping[i * n + j];
            }
        }
        let pat = &self.pattern;
        for (e, &g) in pat.by_q.iter().zip(&c.jq) {
            c.work[e.row * w + e.col] -= g;
        }
        for (e, &g) in pat.by_v.iter().zip(&c.jv) {
            c.work[e.row * w + n + e.col] -= g;
        }
        for j in 0..w {
            for i in 0..n {
                c.rhs[i] = c.work[i * w + j];
            }
            cholesky_solve(&c.chol, n, &mut c.rhs);
            for i in 0..n {
                c.work[i * w + j] = c.rhs[i];
            }
        }
        // Pattern order: identity rows first, then the n x 2n block row-major.
        values[..n].iter_mut().for_each(|v| *v = 1.0);
        values[n..n + n * w].copy_from_slice(&c.work);
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        let n = self.system.info().dim();
        let mut e: Vec<JacobianEntry> = (0..n).map(|i| JacobianEntry::constant(i, n + i)).collect();
        for i in 0..n {
            for j in 0..2 * n {
                e.push(JacobianEntry::varying(n + i, j));
            }
        }
        e
    }

    fn outputs(&self) -> Option<&dyn Outputs> {
        self.system.outputs()
    }

    fn simulation(&self) -> Option<&dyn SimulationExtras> {
        if self.system.internal_names().is_empty() {
            self.system.simulation()
        } else {
            Some(self)
        }
    }

    fn mechanical(&self) -> Option<&dyn Mechanical> {
        Some(&self.system)
    }

    fn switched(&self) -> Option<&dyn Switched> {
        if self.system.switch_count() > 0 {
            Some(self)
        } else {
            None
        }
    }
}
