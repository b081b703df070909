//! The harmonic-balance residual of a structure in second-order form,
//! `R(Q) = S(omega) Q + P f_nl(E Q, omega E D Q, t) - P f_ex(t)`, and its exact Jacobian.
//!
//! The unknowns are the harmonics `Q` of the displacements only. The linear part is exact per
//! harmonic, with no transform: for harmonic `k` the dynamic stiffness
//! `K - (k omega)^2 M + i k omega D` couples the cosine and sine coefficients of every pair of
//! dofs that `M`, `D` or `K` connects (mean rows see `K` only). It is kept as a list of terms
//! (row, column, value) whose values are recomputed only when the parameters or `omega` change,
//! into storage made once. The nonlinear part is alternating frequency-time as in
//! [`Balance`](crate::balance::residual::Balance): the same [`Collocation`] and the same
//! product-to-sum block formulas of [`crate::balance::jacobian`]. A `q`-entry `g = df_i/dq_j`
//! gives the block `+P_i diag(g) E_j`; a `q'`-entry `h = df_i/dq'_j` gives
//! `+omega P_i diag(h) E_j D`, the `q`-block with its columns swapped within each harmonic pair
//! and scaled by `-k omega` (cosine column) and `+k omega` (sine column). A hysteretic force's
//! couplings between samples ([`MemoryEntry`], `d f(t_j) / d q(t_s)`) add
//! `P_i[., j] value E_j[s, .]` to the block of their entry.
//! [`MechanicalBalance::residual`] and [`MechanicalBalance::jacobian`] do not allocate.

use num_complex::Complex64;

use crate::balance::jacobian::{entry_from_two_sided, two_sided_spectrum, JacobianLayout};
use crate::balance::samples::FiniteCheck;
use crate::error::HbError;
use crate::model::mechanical::{
    check_patterns, ForcePattern, Mechanical, MemoryEntry, Motion, PointScratch,
};
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::{Coefficient, SpectralBasis};
use crate::spectral::collocation::Collocation;

/// Which matrix a linear term reads.
#[derive(Clone, Copy, Debug)]
enum Source {
    Mass,
    Damping,
    Stiffness,
}

/// One entry of the per-harmonic dynamic stiffness: `value * Q[col]` adds to `R[row]`.
#[derive(Clone, Copy, Debug)]
struct Term {
    row: usize,
    col: usize,
    slot: usize,
    source: Source,
    /// Index into the source matrix's values.
    index: usize,
    /// `k` for mass and stiffness terms, `+-k` for damping terms (the sign of `k omega D`).
    k: f64,
}

/// A block of `dR/dQ` from one entry of a force Jacobian.
#[derive(Clone, Debug)]
enum Block {
    /// A varying entry: a full block, slots row-major. `velocity` marks a `q'`-entry.
    Full {
        entry: usize,
        velocity: bool,
        row: usize,
        col: usize,
        slots: Vec<usize>,
    },
    /// A constant `q`-entry: one slot per matching coefficient pair.
    ConstantQ { entry: usize, slots: Vec<usize> },
    /// A constant `q'`-entry: `(slot, +-k)` on the crossed harmonic pairs.
    ConstantV {
        entry: usize,
        slots: Vec<(usize, f64)>,
    },
}

/// The second-order AFT evaluator of one structure on one basis (states = dofs), with all its
/// buffers.
pub struct MechanicalBalance<'a> {
    system: &'a dyn Mechanical,
    basis: SpectralBasis,
    col: Collocation,
    pattern: SparsityPattern,
    force: ForcePattern,
    terms: Vec<Term>,
    term_values: Vec<f64>,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    cached_p: Vec<f64>,
    cached_omega: f64,
    fresh: bool,
    blocks: Vec<Block>,
    /// The dofs the force reads (columns of its patterns).
    read: Vec<usize>,
    /// The dofs the force or the excitation loads (rows).
    loaded: Vec<usize>,
    times: Vec<f64>,
    qs: Vec<f64>,
    vs: Vec<f64>,
    fs: Vec<f64>,
    jq: Vec<f64>,
    jv: Vec<f64>,
    ex_at: Vec<f64>,
    dx: Vec<f64>,
    coeff: Vec<f64>,
    two_sided: Vec<Complex64>,
    scratch: PointScratch,
    kinds: Vec<Vec<Coefficient>>,
    /// The block of each `by_q` entry (index into `blocks`), for memory entries.
    q_blocks: Vec<usize>,
    memory: Vec<MemoryEntry>,
    /// The coefficients of the dofs no force reads or loads (sorted).
    eliminable: Vec<usize>,
}

impl<'a> MechanicalBalance<'a> {
    /// Sets up the evaluator: checks the patterns, plans the FFTs, lays out the linear terms
    /// and the force blocks and allocates every buffer.
    pub fn new(system: &'a dyn Mechanical, basis: SpectralBasis) -> Result<Self, HbError> {
        let n_dofs = system.info().dim();
        if basis.states().len() != n_dofs {
            return Err(HbError::InvalidInput(format!(
                "the basis has {} states but the structure `{}` has {n_dofs} dofs",
                basis.states().len(),
                system.info().name()
            )));
        }
        check_patterns(system).map_err(HbError::InvalidInput)?;
        let mats = system.matrix_patterns();
        let force = system.force_pattern();
        let states = basis.states();
        let mut positions: Vec<(usize, usize)> = (0..basis.len()).map(|a| (a, a)).collect();
        // Linear terms, harmonic by harmonic.
        let mut raw_terms = Vec::new();
        for (source, pos) in [
            (Source::Mass, &mats.mass),
            (Source::Damping, &mats.damping),
            (Source::Stiffness, &mats.stiffness),
        ] {
            for (index, &(i, j)) in pos.iter().enumerate() {
                let (si, sj) = (&states[i], &states[j]);
                let mut push = |ra: Coefficient, cb: Coefficient, k: f64| {
                    if let (Some(a), Some(b)) = (si.index(ra), sj.index(cb)) {
                        raw_terms.push((si.offset + a, sj.offset + b, source, index, k));
                    }
                };
                match source {
                    Source::Stiffness => push(Coefficient::Mean, Coefficient::Mean, 0.0),
                    Source::Mass | Source::Damping => {}
                }
                for &k in &si.harmonics {
                    let kf = k as f64;
                    match source {
                        Source::Mass | Source::Stiffness => {
                            push(Coefficient::Cos(k), Coefficient::Cos(k), kf);
                            push(Coefficient::Sin(k), Coefficient::Sin(k), kf);
                        }
                        Source::Damping => {
                            push(Coefficient::Cos(k), Coefficient::Sin(k), kf);
                            push(Coefficient::Sin(k), Coefficient::Cos(k), -kf);
                        }
                    }
                }
            }
        }
        positions.extend(raw_terms.iter().map(|t| (t.0, t.1)));
        // Force blocks.
        let mut raw_blocks = Vec::new();
        for (velocity, entries) in [(false, &force.by_q), (true, &force.by_v)] {
            for (e, entry) in entries.iter().enumerate() {
                let (si, sj) = (&states[entry.row], &states[entry.col]);
                let mut pos = Vec::new();
                let mut factors = Vec::new();
                if entry.varies {
                    for a in 0..si.len() {
                        for b in 0..sj.len() {
                            pos.push((si.offset + a, sj.offset + b));
                        }
                    }
                } else if !velocity {
                    for a in 0..si.len() {
                        if let Some(b) = sj.index(si.describe(a)) {
                            pos.push((si.offset + a, sj.offset + b));
                        }
                    }
                } else {
                    for &k in &si.harmonics {
                        for (ra, cb, f) in [
                            (Coefficient::Cos(k), Coefficient::Sin(k), k as f64),
                            (Coefficient::Sin(k), Coefficient::Cos(k), -(k as f64)),
                        ] {
                            if let (Some(a), Some(b)) = (si.index(ra), sj.index(cb)) {
                                pos.push((si.offset + a, sj.offset + b));
                                factors.push(f);
                            }
                        }
                    }
                }
                positions.extend_from_slice(&pos);
                raw_blocks.push((velocity, e, *entry, pos, factors));
            }
        }
        let pattern = SparsityPattern::from_positions(basis.len(), positions);
        let slot = |p: (usize, usize)| pattern.slot(p.0, p.1).unwrap_or(usize::MAX);
        let terms: Vec<Term> = raw_terms
            .into_iter()
            .map(|(row, col, source, index, k)| Term {
                row,
                col,
                slot: slot((row, col)),
                source,
                index,
                k,
            })
            .collect();
        let blocks = raw_blocks
            .into_iter()
            .map(|(velocity, e, entry, pos, factors)| {
                let slots: Vec<usize> = pos.into_iter().map(slot).collect();
                if entry.varies {
                    Block::Full {
                        entry: e,
                        velocity,
                        row: entry.row,
                        col: entry.col,
                        slots,
                    }
                } else if velocity {
                    Block::ConstantV {
                        entry: e,
                        slots: slots.into_iter().zip(factors).collect(),
                    }
                } else {
                    Block::ConstantQ { entry: e, slots }
                }
            })
            .collect();
        let q_blocks: Vec<usize> = (0..force.by_q.len()).collect();
        let mut read: Vec<usize> = force
            .by_q
            .iter()
            .chain(&force.by_v)
            .map(|e| e.col)
            .collect();
        read.sort_unstable();
        read.dedup();
        let mut loaded = force.rows();
        loaded.extend(system.excited_dofs().into_iter().filter(|&i| i < n_dofs));
        loaded.sort_unstable();
        loaded.dedup();
        let mut touched = force.rows();
        touched.extend_from_slice(&read);
        let eliminable = states
            .iter()
            .enumerate()
            .filter(|(i, _)| !touched.contains(i))
            .flat_map(|(_, sb)| sb.offset..sb.offset + sb.len())
            .collect();
        let n = basis.samples();
        let max_len = states.iter().map(|s| s.len()).max().unwrap_or(0);
        let kinds = states
            .iter()
            .map(|sb| (0..sb.len()).map(|a| sb.describe(a)).collect())
            .collect();
        Ok(Self {
            system,
            col: Collocation::new(n),
            pattern,
            term_values: vec![0.0; terms.len()],
            terms,
            mass: vec![0.0; mats.mass.len()],
            damping: vec![0.0; mats.damping.len()],
            stiffness: vec![0.0; mats.stiffness.len()],
            cached_p: vec![0.0; system.info().parameters().len()],
            cached_omega: f64::NAN,
            fresh: false,
            blocks,
            read,
            loaded,
            times: vec![0.0; n],
            qs: vec![0.0; n_dofs * n],
            vs: vec![0.0; n_dofs * n],
            fs: vec![0.0; n_dofs * n],
            jq: vec![0.0; force.by_q.len() * n],
            jv: vec![0.0; force.by_v.len() * n],
            ex_at: vec![0.0; n_dofs],
            dx: vec![0.0; basis.len()],
            coeff: vec![0.0; max_len],
            two_sided: vec![Complex64::new(0.0, 0.0); JacobianLayout::scratch_len(&basis)],
            scratch: PointScratch::new(n_dofs, &force),
            q_blocks,
            memory: Vec::new(),
            eliminable,
            force,
            kinds,
            basis,
        })
    }

    /// The spectral basis (states = dofs).
    pub fn basis(&self) -> &SpectralBasis {
        &self.basis
    }

    /// The structure.
    pub fn system(&self) -> &'a dyn Mechanical {
        self.system
    }

    /// The sparsity pattern of `dR/dQ`.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }

    /// The coefficients of the dofs that no nonlinear force reads or loads (sorted): their
    /// rows and columns of `dR/dQ` are the dynamic stiffness alone, which changes only with
    /// `omega` and the parameters, so a Schur complement may eliminate them
    /// ([`crate::solver::condensed`]).
    pub fn eliminable(&self) -> &[usize] {
        &self.eliminable
    }

    /// The number of unknown coefficients.
    pub fn len(&self) -> usize {
        self.basis.len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.basis.is_empty()
    }

    /// Re-reads the matrices when `p` changed and recomputes the dynamic stiffness terms when
    /// `p` or `omega` changed. Does not allocate.
    fn refresh(&mut self, omega: f64, p: &[f64]) {
        let p_changed = !self.fresh || self.cached_p.as_slice() != p;
        if p_changed {
            self.system
                .matrix_values(p, &mut self.mass, &mut self.damping, &mut self.stiffness);
            self.cached_p.copy_from_slice(p);
        }
        if p_changed || self.cached_omega != omega {
            for (v, t) in self.term_values.iter_mut().zip(&self.terms) {
                let kw = t.k * omega;
                *v = match t.source {
                    Source::Mass => -kw * kw * self.mass[t.index],
                    Source::Damping => kw * self.damping[t.index],
                    Source::Stiffness => self.stiffness[t.index],
                };
            }
            self.cached_omega = omega;
        }
        self.fresh = true;
    }

    /// Samples displacements and velocities of the dofs the force reads, and the times.
    fn synthesize(&mut self, x: &[f64], omega: f64) {
        let n = self.basis.samples();
        for (j, t) in self.times.iter_mut().enumerate() {
            *t = self.basis.tau(j) / omega;
        }
        if self.read.is_empty() {
            return;
        }
        self.basis.differentiate(x, &mut self.dx);
        for &i in &self.read {
            let sb = &self.basis.states()[i];
            let range = sb.offset..sb.offset + sb.len();
            self.col
                .to_time(sb, &x[range.clone()], &mut self.qs[i * n..(i + 1) * n]);
            self.col
                .to_time(sb, &self.dx[range], &mut self.vs[i * n..(i + 1) * n]);
            self.vs[i * n..(i + 1) * n]
                .iter_mut()
                .for_each(|v| *v *= omega);
        }
    }

    /// Samples both force Jacobians over the period into `jq`, `jv`.
    fn sample_jacobians(&mut self, p: &[f64]) {
        let motion = Motion {
            times: &self.times,
            q: &self.qs,
            v: &self.vs,
        };
        self.system.periodic_force_jacobians(
            motion,
            p,
            &mut self.scratch,
            &mut self.jq,
            &mut self.jv,
        );
    }

    /// Adds the projections `P fs` of the loaded dofs' samples in `fs` to `out`.
    fn project_loaded(&mut self, out: &mut [f64]) {
        let n = self.basis.samples();
        for &i in &self.loaded {
            let sb = &self.basis.states()[i];
            let len = sb.len();
            self.col
                .to_coeffs(sb, &self.fs[i * n..(i + 1) * n], &mut self.coeff[..len]);
            for (a, &c) in self.coeff[..len].iter().enumerate() {
                out[sb.offset + a] += c;
            }
        }
    }

    fn motion(&self) -> Motion<'_> {
        Motion {
            times: &self.times,
            q: &self.qs,
            v: &self.vs,
        }
    }

    /// Writes `R(Q)` into `r` at base frequency `omega` and parameters `p`.
    pub fn residual(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        r: &mut [f64],
    ) -> Result<(), HbError> {
        self.refresh(omega, p);
        self.synthesize(x, omega);
        let n = self.basis.samples();
        if self.force.by_q.is_empty() && self.force.by_v.is_empty() {
            self.fs.iter_mut().for_each(|f| *f = 0.0);
        } else {
            let motion = Motion {
                times: &self.times,
                q: &self.qs,
                v: &self.vs,
            };
            self.system
                .periodic_forces(motion, p, &mut self.scratch, &mut self.fs);
        }
        for (j, &t) in self.times.iter().enumerate() {
            self.system.excitation(t, p, &mut self.ex_at);
            for &i in &self.loaded {
                self.fs[i * n + j] -= self.ex_at[i];
            }
        }
        let check = FiniteCheck {
            what: "f_nl - f_ex",
            names: self.system.info().state_names(),
        };
        check.run(&self.times, self.loaded.iter().map(|&i| (i, i)), &self.fs)?;
        r.iter_mut().for_each(|v| *v = 0.0);
        self.project_loaded(r);
        for (t, &v) in self.terms.iter().zip(&self.term_values) {
            r[t.row] += v * x[t.col];
        }
        Ok(())
    }

    /// Writes the values of `dR/dQ` (in the order of [`MechanicalBalance::pattern`]) at `x`.
    pub fn jacobian(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        values: &mut [f64],
    ) -> Result<(), HbError> {
        self.refresh(omega, p);
        self.synthesize(x, omega);
        let n = self.basis.samples();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (t, &v) in self.terms.iter().zip(&self.term_values) {
            values[t.slot] += v;
        }
        if self.blocks.is_empty() {
            return Ok(());
        }
        self.sample_jacobians(p);
        for (what, samples, entries) in [
            ("df_nl/dq", &self.jq, &self.force.by_q),
            ("df_nl/dq'", &self.jv, &self.force.by_v),
        ] {
            if let Some(s) = samples.iter().position(|g| !g.is_finite()) {
                let (e, j) = (s / n, s % n);
                return Err(HbError::NonFinite {
                    what,
                    state: self.system.info().state_names()[entries[e].row].clone(),
                    sample: j,
                    time: self.times[j],
                });
            }
        }
        let h = self.basis.harmonics();
        for block in &self.blocks {
            match block {
                Block::ConstantQ { entry, slots } => {
                    let g = self.jq[entry * n];
                    for &s in slots {
                        values[s] += g;
                    }
                }
                Block::ConstantV { entry, slots } => {
                    let g = self.jv[entry * n];
                    for &(s, k) in slots {
                        values[s] += k * omega * g;
                    }
                }
                Block::Full {
                    entry,
                    velocity,
                    row,
                    col: cj,
                    slots,
                } => {
                    let samples = if *velocity { &self.jv } else { &self.jq };
                    let h2 = two_sided_spectrum(
                        &mut self.col,
                        &samples[entry * n..(entry + 1) * n],
                        h,
                        &mut self.two_sided,
                    );
                    let (ki, kj) = (&self.kinds[*row], &self.kinds[*cj]);
                    let nj = kj.len();
                    for (a, &ra) in ki.iter().enumerate() {
                        let out = &slots[a * nj..(a + 1) * nj];
                        for (&s, &cb) in out.iter().zip(kj) {
                            let g = |c| entry_from_two_sided(&self.two_sided, h2, ra, c);
                            values[s] += if *velocity {
                                match cb {
                                    Coefficient::Mean => 0.0,
                                    Coefficient::Cos(k) => {
                                        -(k as f64) * omega * g(Coefficient::Sin(k))
                                    }
                                    Coefficient::Sin(k) => {
                                        (k as f64) * omega * g(Coefficient::Cos(k))
                                    }
                                }
                            } else {
                                g(cb)
                            };
                        }
                    }
                }
            }
        }
        self.add_memory(p, values);
        Ok(())
    }

    /// Adds the hysteretic forces' couplings between samples:
    /// `P_row[a](t_j) value E_col[b](t_s)` into the block of each entry.
    fn add_memory(&mut self, p: &[f64], values: &mut [f64]) {
        let motion = Motion {
            times: &self.times,
            q: &self.qs,
            v: &self.vs,
        };
        self.system
            .periodic_memory_jacobian(motion, p, &mut self.scratch, &mut self.memory);
        if self.memory.is_empty() {
            return;
        }
        let n = self.basis.samples();
        let tau = |j: usize| 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        let project = |c: Coefficient, j: usize| match c {
            Coefficient::Mean => 1.0 / n as f64,
            Coefficient::Cos(k) => 2.0 / n as f64 * (k as f64 * tau(j)).cos(),
            Coefficient::Sin(k) => 2.0 / n as f64 * (k as f64 * tau(j)).sin(),
        };
        let synth = |c: Coefficient, s: usize| match c {
            Coefficient::Mean => 1.0,
            Coefficient::Cos(k) => (k as f64 * tau(s)).cos(),
            Coefficient::Sin(k) => (k as f64 * tau(s)).sin(),
        };
        for m in &self.memory {
            let Some(Block::Full {
                row, col, slots, ..
            }) = self.q_blocks.get(m.entry).and_then(|&b| self.blocks.get(b))
            else {
                continue;
            };
            let (ki, kj) = (&self.kinds[*row], &self.kinds[*col]);
            let nj = kj.len();
            for (a, &ra) in ki.iter().enumerate() {
                let pa = project(ra, m.sample) * m.value;
                for (b, &cb) in kj.iter().enumerate() {
                    values[slots[a * nj + b]] += pa * synth(cb, m.source);
                }
            }
        }
    }

    /// Writes `dR/domega` at `x` into `out`, for a structure without explicit time dependence
    /// (the autonomous case, where `omega` is an unknown): the derivative of the dynamic
    /// stiffness (`-2 k^2 omega M` and `k D` per harmonic) plus `P (df_nl/dq' . v / omega)`,
    /// since the velocity samples `v = omega E D Q` are linear in `omega`.
    pub fn frequency_derivative(
        &mut self,
        x: &[f64],
        omega: f64,
        p: &[f64],
        out: &mut [f64],
    ) -> Result<(), HbError> {
        self.refresh(omega, p);
        self.synthesize(x, omega);
        out.iter_mut().for_each(|v| *v = 0.0);
        for t in &self.terms {
            let dv = match t.source {
                Source::Mass => -2.0 * t.k * t.k * omega * self.mass[t.index],
                Source::Damping => t.k * self.damping[t.index],
                Source::Stiffness => 0.0,
            };
            out[t.row] += dv * x[t.col];
        }
        if self.force.by_v.is_empty() {
            return Ok(());
        }
        let n = self.basis.samples();
        self.sample_jacobians(p);
        self.fs.iter_mut().for_each(|f| *f = 0.0);
        for (e, entry) in self.force.by_v.iter().enumerate() {
            for j in 0..n {
                self.fs[entry.row * n + j] +=
                    self.jv[e * n + j] * self.vs[entry.col * n + j] / omega;
            }
        }
        self.project_loaded(out);
        Ok(())
    }

    /// The sampled motion of the last evaluation (times, displacements and velocities of the
    /// dofs the force reads; others are zero).
    pub fn last_motion(&self) -> Motion<'_> {
        self.motion()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::first_order::FirstOrder;
    use crate::model::test_models::CubicPair;
    use crate::problem::HbProblem;

    fn basis(h: usize) -> SpectralBasis {
        let sel = vec![crate::HarmonicSelection::All; 2];
        SpectralBasis::new(h, &sel, Some(3), None).unwrap()
    }

    #[test]
    fn the_jacobian_is_the_derivative_of_the_residual() {
        let sys = CubicPair::new();
        let p = sys.info().defaults();
        let mut b = MechanicalBalance::new(&sys, basis(3)).unwrap();
        let m = b.len();
        let x: Vec<f64> = (0..m).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
        let omega = 1.3;
        let mut values = vec![0.0; b.pattern().nnz()];
        b.jacobian(&x, omega, &p, &mut values).unwrap();
        let dense = b.pattern().to_dense(&values);
        let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
        let mut worst: f64 = 0.0;
        for c in 0..m {
            let h = 1e-6;
            let mut xp = x.clone();
            xp[c] += h;
            b.residual(&xp, omega, &p, &mut rp).unwrap();
            xp[c] -= 2.0 * h;
            b.residual(&xp, omega, &p, &mut rm).unwrap();
            for r in 0..m {
                let fd = (rp[r] - rm[r]) / (2.0 * h);
                worst = worst.max((fd - dense[r * m + c]).abs());
            }
        }
        assert!(worst < 1e-7, "worst Jacobian error {worst}");
        // dR/domega against a difference in omega (no explicit time: F = 0).
        let mut p0 = p.clone();
        p0[4] = 0.0;
        let mut d = vec![0.0; m];
        b.frequency_derivative(&x, omega, &p0, &mut d).unwrap();
        let h = 1e-6;
        b.residual(&x, omega + h, &p0, &mut rp).unwrap();
        b.residual(&x, omega - h, &p0, &mut rm).unwrap();
        for r in 0..m {
            assert!(((rp[r] - rm[r]) / (2.0 * h) - d[r]).abs() < 1e-7);
        }
    }

    #[test]
    fn the_linear_response_is_the_dynamic_stiffness_solve() {
        let sys = CubicPair::new();
        let view = FirstOrder::new(&sys);
        let sol = HbProblem::new(&view, 3)
            .and_then(|p| p.with_parameter("k3", 0.0))
            .and_then(|p| p.with_parameter("c2", 0.0))
            .unwrap()
            .solve(None)
            .unwrap();
        assert_eq!(sol.orbit.dim(), 2);
        // (K - w^2 M + i w D) Z = F e1, q = Re(Z e^{i w t}) = Re Z cos - Im Z sin.
        let (w, c, f) = (1.1, 0.05, 0.2);
        use num_complex::Complex64 as C;
        let a = [
            [C::new(2.0 - w * w, 2.0 * c * w), C::new(-1.0, -c * w)],
            [C::new(-1.0, -c * w), C::new(2.0 - w * w, 2.0 * c * w)],
        ];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let z = [a[1][1] * f / det, -a[1][0] * f / det];
        for (i, zi) in z.iter().enumerate() {
            let (cs, sn) = sol.orbit.harmonic(i, 1).unwrap();
            assert!((cs - zi.re).abs() < 1e-12 && (sn + zi.im).abs() < 1e-12);
        }
    }

    #[test]
    fn second_and_first_order_forms_agree() {
        let sys = CubicPair::new();
        let view = FirstOrder::new(&sys);
        let second = HbProblem::new(&view, 7).unwrap();
        assert!(second.is_second_order());
        let first = second.clone().with_first_order_form().unwrap();
        assert_eq!(first.basis().len(), 2 * second.basis().len());
        let s2 = second.solve(None).unwrap();
        let s1 = first.solve(None).unwrap();
        assert!(s2.converged() && s1.converged());
        for i in 0..2 {
            for k in 0..=7 {
                let a = s2.orbit.harmonic(i, k).unwrap_or((s2.orbit.mean(i), 0.0));
                let b = s1.orbit.harmonic(i, k).unwrap_or((s1.orbit.mean(i), 0.0));
                assert!((a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-10);
            }
        }
        // Hill on the view from the dofs' harmonics equals Hill on the first-order orbit.
        let st2 = crate::hill_stability(&view, &s2.orbit, &s2.parameters).unwrap();
        let st1 = crate::hill_stability(&view, &s1.orbit, &s1.parameters).unwrap();
        assert_eq!(st2.multipliers.len(), 4);
        for (a, b) in st2.multipliers.iter().zip(&st1.multipliers) {
            assert!((a - b).norm() < 1e-8, "{a} vs {b}");
        }
    }
}
