//! The monodromy matrix of the linearisation about a harmonic-balance orbit: `Phi' = J(t) Phi`,
//! `Phi(0) = I`, integrated over one period with `J(t) = df/dx(x(t), t, p)` evaluated on the
//! orbit's own Fourier series (no nonlinear flow is integrated, so nothing drifts off an
//! unstable orbit).
//!
//! # Method
//! Gauss-Legendre collocation with four stages (order 8, A-stable) on a uniform step grid:
//! each step solves the `4n x 4n` linear stage system `K_i - h sum_j a_ij J(t_i) K_j =
//! J(t_i) Phi` by LU with partial pivoting ([`crate::solver::small_lu`]). The period is
//! integrated with `m` and `2m` steps; their difference over `2^8 - 1` estimates the error of
//! the finer one, which is then extrapolated (Richardson). The estimate must be below
//! [`MONODROMY_TOLERANCE`] relative to `max(1, |Phi|)`; when it is not, `m` grows to the count
//! that the estimate's eighth-order law says brings it to half the tolerance (at least a
//! quarter more, at most four times). The next orbit starts from the count this one needed
//! by that law (the points of a branch are alike), never below 8. The nodes' cosines and
//! sines are rotated from step to step (computed afresh every 64 steps). This is the
//! infinite-truncation limit
//! of Hill's method on the same orbit, without the sorting of a truncated spectrum, and its
//! cost does not grow with `H` beyond the evaluation of the orbit.
//!
//! Every buffer is made by [`OrbitMonodromy::new`]; [`OrbitMonodromy::monodromy`] allocates
//! nothing.

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::solver::small_lu::{lu_in_place, lu_solve};
use crate::spectral::orbit::Orbit;

/// The estimated error (relative to `max(1, max |Phi_ij|)`) of the finer of the two
/// integrations that the result is extrapolated from; the extrapolated matrix is more accurate
/// still (order 8 in the step: on the Duffing orbits of the tests, `1e-12` and below).
pub const MONODROMY_TOLERANCE: f64 = 1e-9;

/// The most steps per period before the integration gives up.
pub const MAX_STEPS: usize = 1 << 16;

/// The fewest steps per period.
const FIRST_STEPS: usize = 8;

/// Stages of the Gauss-Legendre rule.
const S: usize = 4;

/// Steps between fresh evaluations of the nodes' cosines and sines (rotated in between).
const RESYNC: usize = 64;

/// What the integration of one period needs, made once per system and reused for every orbit.
pub struct OrbitMonodromy {
    /// States of the system (the first-order view's for a structure).
    n: usize,
    /// The row-major offset `row * n + col` of each value the system's Jacobian writes, and
    /// whether an offset repeats (values then add up).
    offsets: Vec<usize>,
    repeated: bool,
    /// The Gauss-Legendre nodes, weights and matrix (row-major `S x S`).
    c: [f64; S],
    b: [f64; S],
    a: [f64; S * S],
    /// The state at a node, the Jacobian's values there and the dense Jacobians of the stages
    /// (`S` blocks of `n x n`, row-major).
    x: Vec<f64>,
    values: Vec<f64>,
    jac: Vec<f64>,
    /// The stage matrix (`Sn x Sn`) and the stage right-hand sides (`Sn x n`), both
    /// column-major, and the pivots.
    stage: Vec<f64>,
    pivots: Vec<usize>,
    k: Vec<f64>,
    /// For each harmonic `k`, `cos(k theta_i)` then `sin(k theta_i)` at the `S` nodes of a
    /// step (the nodes' recurrences interleaved, so they run in parallel).
    trig: Vec<[f64; 2 * S]>,
    /// The propagator of the coarse and of the fine integration (`n x n`, row-major) and a
    /// step's result.
    coarse: Vec<f64>,
    fine: Vec<f64>,
    next: Vec<f64>,
    /// The orbit's harmonics `(k, a_k, b_k)` of every state, each state's span of them and
    /// its mean (gathered once per orbit), and the states at a step's nodes.
    terms: Vec<(usize, f64, f64)>,
    spans: Vec<(usize, usize)>,
    means: Vec<f64>,
    nodes: Vec<[f64; S]>,
    /// The coarse step count the next orbit starts from.
    first: usize,
    /// The accepted estimated error ([`MONODROMY_TOLERANCE`] unless set).
    tolerance: f64,
}

impl OrbitMonodromy {
    /// The set-up for orbits of `system`.
    pub fn new(system: &dyn Dynamics) -> Self {
        let n = system.info().dim();
        let offsets: Vec<usize> = system
            .jacobian_pattern()
            .iter()
            .map(|e| e.row * n + e.col)
            .collect();
        let mut sorted = offsets.clone();
        sorted.sort_unstable();
        let repeated = sorted.windows(2).any(|w| w[0] == w[1]);
        let (c, b, a) = gauss_legendre();
        Self {
            n,
            values: vec![0.0; offsets.len()],
            offsets,
            repeated,
            c,
            b,
            a,
            x: vec![0.0; n],
            jac: vec![0.0; S * n * n],
            stage: vec![0.0; S * n * S * n],
            pivots: vec![0; S * n],
            k: vec![0.0; S * n * n],
            trig: Vec::new(),
            coarse: vec![0.0; n * n],
            fine: vec![0.0; n * n],
            next: vec![0.0; n * n],
            terms: Vec::new(),
            spans: Vec::with_capacity(n),
            means: Vec::with_capacity(n),
            nodes: vec![[0.0; S]; n],
            first: FIRST_STEPS,
            tolerance: MONODROMY_TOLERANCE,
        }
    }

    /// The coarse step count the next orbit's integration starts from (carried from orbit to
    /// orbit).
    pub fn start(&self) -> usize {
        self.first
    }

    /// Sets the coarse step count the next orbit's integration starts from (at least the
    /// fewest, 8).
    pub fn set_start(&mut self, coarse: usize) {
        self.first = coarse.clamp(FIRST_STEPS, MAX_STEPS / 2);
    }

    /// Sets the accepted estimated error of the finer integration, relative to
    /// `max(1, max |Phi_ij|)` (default [`MONODROMY_TOLERANCE`]).
    pub fn set_tolerance(&mut self, tolerance: f64) {
        self.tolerance = tolerance;
    }

    /// Makes the trigonometric tables long enough for orbits with `harmonics` harmonics (the
    /// only allocation, once per basis).
    pub fn reserve(&mut self, harmonics: usize) {
        if self.trig.len() < harmonics + 1 {
            self.trig.resize(harmonics + 1, [0.0; 2 * S]);
        }
        let terms = self.n * harmonics;
        if self.terms.capacity() < terms {
            self.terms.reserve(terms - self.terms.len());
        }
    }

    /// The monodromy matrix over one period of `orbit` (row-major `n x n`, in the returned
    /// slice) of `system` at parameters `p`, and the steps per period it took. For the
    /// first-order view of a structure (`system` has twice the orbit's states), the velocities
    /// are the orbit's time derivatives.
    pub fn monodromy(
        &mut self,
        system: &dyn Dynamics,
        orbit: &Orbit,
        p: &[f64],
    ) -> Result<(&[f64], usize), HbError> {
        let fail = |what: &str| HbError::numerical(Stage::new("the monodromy of the orbit"), what);
        if orbit.dim() != self.n && 2 * orbit.dim() != self.n {
            return Err(HbError::InvalidInput(format!(
                "an orbit of {} states for a system of {}",
                orbit.dim(),
                self.n
            )));
        }
        self.reserve(orbit.basis().harmonics());
        self.terms.clear();
        self.spans.clear();
        self.means.clear();
        for i in 0..orbit.dim() {
            let start = self.terms.len();
            self.terms.extend(orbit.harmonics(i));
            self.spans.push((start, self.terms.len()));
            self.means.push(orbit.mean(i));
        }
        let period = orbit.period();
        let factor = ((1usize << (2 * S)) - 1) as f64;
        let mut m = self.first;
        loop {
            self.propagate(system, orbit, p, period, m)?;
            std::mem::swap(&mut self.coarse, &mut self.fine);
            self.propagate(system, orbit, p, period, 2 * m)?;
            let scale = self.fine.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
            let mut err = 0.0_f64;
            for (f, c) in self.fine.iter().zip(&self.coarse) {
                err = err.max((f - c).abs());
            }
            if !(scale.is_finite() && err.is_finite()) {
                return Err(fail("the variational equations overflowed over one period"));
            }
            // The finer integration's error, and the coarse count that would bring it to
            // half the tolerance (the error goes as the step to the eighth power).
            let estimate = err / factor;
            let wanted = m as f64 * (estimate / (0.5 * self.tolerance * scale)).powf(0.125);
            let passed = estimate <= self.tolerance * scale;
            if passed {
                // The next orbit of a branch is alike: it starts from the count this one
                // needed, never below the fewest.
                self.first = (wanted.ceil() as usize).clamp(FIRST_STEPS, m.max(FIRST_STEPS));
                for (f, c) in self.fine.iter_mut().zip(&self.coarse) {
                    *f += (*f - *c) / factor;
                }
                return Ok((&self.fine, 2 * m));
            }
            if 2 * m >= MAX_STEPS {
                return Err(fail(
                    "the variational equations did not converge within 65536 steps per period",
                ));
            }
            // At least a quarter more steps, at most four times as many.
            m = (wanted.ceil() as usize)
                .clamp(m + m.div_ceil(4), 4 * m)
                .min(MAX_STEPS / 2);
        }
    }

    /// Integrates `Phi` over `[0, period]` with `m` equal steps into `self.fine`.
    fn propagate(
        &mut self,
        system: &dyn Dynamics,
        orbit: &Orbit,
        p: &[f64],
        period: f64,
        m: usize,
    ) -> Result<(), HbError> {
        // The state count as a constant for the smallest systems, so that the loops over it
        // unroll: the same code, instantiated per size.
        match self.n {
            1 => self.propagate_sized(Fixed::<1>, system, orbit, p, period, m),
            2 => self.propagate_sized(Fixed::<2>, system, orbit, p, period, m),
            3 => self.propagate_sized(Fixed::<3>, system, orbit, p, period, m),
            4 => self.propagate_sized(Fixed::<4>, system, orbit, p, period, m),
            n => self.propagate_sized(n, system, orbit, p, period, m),
        }
    }

    /// [`Self::propagate`] with the state count `dim`.
    fn propagate_sized(
        &mut self,
        dim: impl Dim,
        system: &dyn Dynamics,
        orbit: &Orbit,
        p: &[f64],
        period: f64,
        m: usize,
    ) -> Result<(), HbError> {
        let n = dim.get();
        let sn = S * n;
        let h = period / m as f64;
        self.fine.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.fine[i * n + i] = 1.0;
        }
        // The nodes' angles advance by `omega h` from step to step: their cosines and sines
        // are rotated, and computed afresh every `RESYNC` steps against the rotations' drift.
        let omega = orbit.omega();
        let (advance_sin, advance_cos) = (omega * h).sin_cos();
        let mut first = [0.0; 2 * S];
        for step in 0..m {
            let t0 = step as f64 * h;
            if step % RESYNC == 0 {
                for i in 0..S {
                    let (s, c) = (omega * (t0 + self.c[i] * h)).sin_cos();
                    first[i] = c;
                    first[S + i] = s;
                }
            } else {
                for i in 0..S {
                    let (c, s) = (first[i], first[S + i]);
                    first[i] = c * advance_cos - s * advance_sin;
                    first[S + i] = s * advance_cos + c * advance_sin;
                }
            }
            self.tables(&first);
            self.node_states(orbit.dim(), omega);
            for i in 0..S {
                let t = t0 + self.c[i] * h;
                for (x, node) in self.x.iter_mut().zip(&self.nodes) {
                    *x = node[i];
                }
                system.jacobian(t, &self.x, p, &mut self.values);
                let block = &mut self.jac[i * n * n..(i + 1) * n * n];
                if self.repeated {
                    block.iter_mut().for_each(|v| *v = 0.0);
                    for (&o, &v) in self.offsets.iter().zip(&self.values) {
                        block[o] += v;
                    }
                } else {
                    // Entries outside the pattern stay at the zero they were made with.
                    for (&o, &v) in self.offsets.iter().zip(&self.values) {
                        block[o] = v;
                    }
                }
            }
            // The stage matrix I - h (a_ij J_i) and the right-hand sides J_i Phi, both
            // column-major: entry (i n + r, j n + c) at (j n + c) sn + i n + r, and column q
            // of the right-hand sides at q sn.
            let nn = n * n;
            for (i, jac) in self.jac.chunks_exact(nn).enumerate() {
                for (j, &aij) in self.a[i * S..(i + 1) * S].iter().enumerate() {
                    let f = -h * aij;
                    for c in 0..n {
                        let column = &mut self.stage[(j * n + c) * sn + i * n..][..n];
                        for (r, out) in column.iter_mut().enumerate() {
                            *out = f * jac[r * n + c];
                        }
                    }
                }
                for r in 0..n {
                    self.stage[(i * n + r) * sn + i * n + r] += 1.0;
                }
                for q in 0..n {
                    let column = &mut self.k[q * sn + i * n..][..n];
                    for (r, kq) in column.iter_mut().enumerate() {
                        *kq = (0..n).map(|c| jac[r * n + c] * self.fine[c * n + q]).sum();
                    }
                }
            }
            if lu_in_place(&mut self.stage, &mut self.pivots, sn).is_none() {
                return Err(HbError::numerical(
                    Stage::new("the monodromy of the orbit"),
                    "a singular collocation step (the Jacobian is too large for the step)",
                ));
            }
            lu_solve(&self.stage, &self.pivots, sn, &mut self.k, n);
            self.next.copy_from_slice(&self.fine);
            for (i, bi) in self.b.iter().enumerate() {
                let f = h * bi;
                for q in 0..n {
                    let column = &self.k[q * sn + i * n..][..n];
                    for (r, &v) in column.iter().enumerate() {
                        self.next[r * n + q] += f * v;
                    }
                }
            }
            std::mem::swap(&mut self.fine, &mut self.next);
        }
        Ok(())
    }

    /// The trigonometric tables of a step whose nodes' `cos` and `sin` (of the base frequency
    /// times the node's time) are `first`.
    fn tables(&mut self, first: &[f64; 2 * S]) {
        let mut row = [0.0; 2 * S];
        row[..S].fill(1.0);
        for entry in self.trig.iter_mut() {
            *entry = row;
            let prev = row;
            for i in 0..S {
                let (c, s) = (prev[i], prev[S + i]);
                row[i] = c * first[i] - s * first[S + i];
                row[S + i] = s * first[i] + c * first[S + i];
            }
        }
    }

    /// The orbit's states (and, for a structure's first-order view, velocities) at the `S`
    /// nodes of the step whose [`Self::tables`] are made, into `self.nodes` (row `i` for state
    /// `i`, `dofs + i` for its velocity), from the terms [`Self::monodromy`] gathered.
    #[inline(always)]
    fn node_states(&mut self, dofs: usize, omega: f64) {
        let velocities = 2 * dofs == self.n && dofs != self.n;
        for i in 0..dofs {
            let (start, end) = self.spans[i];
            let mut x = [self.means[i]; S];
            let mut v = [0.0; S];
            for &(k, a, b) in &self.terms[start..end] {
                let row = &self.trig[k];
                for j in 0..S {
                    let (c, s) = (row[j], row[S + j]);
                    x[j] += a * c + b * s;
                    if velocities {
                        v[j] += k as f64 * (b * c - a * s);
                    }
                }
            }
            self.nodes[i] = x;
            if velocities {
                self.nodes[dofs + i] = v.map(|d| omega * d);
            }
        }
    }
}

/// A state count, known at compile time ([`Fixed`]) or not (`usize`).
trait Dim: Copy {
    /// The count.
    fn get(self) -> usize;
}

/// A state count known at compile time.
#[derive(Clone, Copy)]
struct Fixed<const N: usize>;

impl<const N: usize> Dim for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

impl Dim for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// The nodes, weights and matrix (row-major) of four-stage Gauss-Legendre collocation on
/// `[0, 1]`: `a_ij = integral_0^{c_i} l_j`, with the Lagrange polynomials `l_j` of the nodes
/// integrated exactly by the same Gauss rule mapped onto `[0, c_i]`.
fn gauss_legendre() -> ([f64; S], [f64; S], [f64; S * S]) {
    let r = (6.0_f64 / 5.0).sqrt();
    let inner = (3.0 / 7.0 - 2.0 / 7.0 * r).sqrt() / 2.0;
    let outer = (3.0 / 7.0 + 2.0 / 7.0 * r).sqrt() / 2.0;
    let w_inner = (18.0 + 30.0_f64.sqrt()) / 72.0;
    let w_outer = (18.0 - 30.0_f64.sqrt()) / 72.0;
    let c = [0.5 - outer, 0.5 - inner, 0.5 + inner, 0.5 + outer];
    let b = [w_outer, w_inner, w_inner, w_outer];
    let lagrange = |j: usize, x: f64| {
        (0..S)
            .filter(|&q| q != j)
            .map(|q| (x - c[q]) / (c[j] - c[q]))
            .product::<f64>()
    };
    let mut a = [0.0; S * S];
    for i in 0..S {
        for j in 0..S {
            a[i * S + j] = c[i] * (0..S).map(|q| b[q] * lagrange(j, c[i] * c[q])).sum::<f64>();
        }
    }
    (c, b, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gauss_legendre_rule_integrates_polynomials_to_degree_seven() {
        let (c, b, a) = gauss_legendre();
        for d in 0..8 {
            let quad: f64 = (0..S).map(|q| b[q] * c[q].powi(d)).sum();
            assert!((quad - 1.0 / (d as f64 + 1.0)).abs() < 1e-15, "degree {d}");
        }
        // Collocation: sum_j a_ij c_j^d = c_i^(d+1) / (d+1) for d < 4.
        for i in 0..S {
            for d in 0..S as i32 {
                let s: f64 = (0..S).map(|j| a[i * S + j] * c[j].powi(d)).sum();
                assert!((s - c[i].powi(d + 1) / (d as f64 + 1.0)).abs() < 1e-15);
            }
        }
    }
}
