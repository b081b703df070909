//! The monodromy matrix of the linearisation about a harmonic-balance orbit: `Phi' = J(t) Phi`,
//! `Phi(0) = I`, integrated over one period with `J(t) = df/dx(x(t), t, p)` evaluated on the
//! orbit's own Fourier series (no nonlinear flow is integrated, so nothing drifts off an
//! unstable orbit).
//!
//! # Method
//! Gauss-Legendre collocation with four stages (order 8, A-stable) on a uniform step grid:
//! each step solves the `4n x 4n` linear stage system `K_i - h sum_j a_ij J(t_i) K_j =
//! J(t_i) Phi` by LU with partial pivoting. The period is integrated with `m` and `2m` steps;
//! their difference over `2^8 - 1` estimates the error of the finer one, which is then
//! extrapolated (Richardson). `m` doubles until the estimate is below
//! [`MONODROMY_TOLERANCE`] relative to `max(1, |Phi|)`; it starts at 8 and then at what the
//! previous orbit needed (the points of a branch are alike), halved when that orbit would
//! have passed with half as many steps. This is the infinite-truncation limit
//! of Hill's method on the same orbit, without the sorting of a truncated spectrum, and its
//! cost does not grow with `H` beyond the evaluation of the orbit.
//!
//! Every buffer is made by [`OrbitMonodromy::new`]; [`OrbitMonodromy::monodromy`] allocates
//! nothing.

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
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

/// What the integration of one period needs, made once per system and reused for every orbit.
pub struct OrbitMonodromy {
    /// States of the system (the first-order view's for a structure).
    n: usize,
    /// `(row, col)` of each value the system's Jacobian writes.
    pattern: Vec<(usize, usize)>,
    /// The Gauss-Legendre nodes, weights and matrix (row-major `S x S`).
    c: [f64; S],
    b: [f64; S],
    a: [f64; S * S],
    /// The state at a node, the Jacobian's values there and the dense Jacobians of the stages
    /// (`S` blocks of `n x n`, row-major).
    x: Vec<f64>,
    values: Vec<f64>,
    jac: Vec<f64>,
    /// The stage matrix (`Sn x Sn`, row-major), its pivots and the stage right-hand sides
    /// (`Sn x n`, row-major).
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
    /// The coarse step count the next orbit starts from.
    first: usize,
}

impl OrbitMonodromy {
    /// The set-up for orbits of `system`.
    pub fn new(system: &dyn Dynamics) -> Self {
        let n = system.info().dim();
        let pattern: Vec<(usize, usize)> = system
            .jacobian_pattern()
            .iter()
            .map(|e| (e.row, e.col))
            .collect();
        let (c, b, a) = gauss_legendre();
        Self {
            n,
            values: vec![0.0; pattern.len()],
            pattern,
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
            first: FIRST_STEPS,
        }
    }

    /// Makes the trigonometric tables long enough for orbits with `harmonics` harmonics (the
    /// only allocation, once per basis).
    pub fn reserve(&mut self, harmonics: usize) {
        if self.trig.len() < harmonics + 1 {
            self.trig.resize(harmonics + 1, [0.0; 2 * S]);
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
        let period = orbit.period();
        let mut m = self.first;
        self.propagate(system, orbit, p, period, m)?;
        std::mem::swap(&mut self.coarse, &mut self.fine);
        let factor = ((1usize << (2 * S)) - 1) as f64;
        loop {
            self.propagate(system, orbit, p, period, 2 * m)?;
            let scale = self.fine.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
            let mut err = 0.0_f64;
            for (f, c) in self.fine.iter().zip(&self.coarse) {
                err = err.max((f - c).abs());
            }
            if !(scale.is_finite() && err.is_finite()) {
                return Err(fail("the variational equations overflowed over one period"));
            }
            if err / factor <= MONODROMY_TOLERANCE * scale {
                // The coarse integration's own error is about `err`: when even that passes,
                // the next orbit starts from half the steps.
                self.first = if err <= MONODROMY_TOLERANCE * scale {
                    (m / 2).max(FIRST_STEPS)
                } else {
                    m
                };
                for (f, c) in self.fine.iter_mut().zip(&self.coarse) {
                    *f += (*f - *c) / factor;
                }
                return Ok((&self.fine, 2 * m));
            }
            m *= 2;
            if 2 * m > MAX_STEPS {
                return Err(fail(
                    "the variational equations did not converge within 65536 steps per period",
                ));
            }
            std::mem::swap(&mut self.coarse, &mut self.fine);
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
        for step in 0..m {
            let t0 = step as f64 * h;
            self.tables(orbit.omega(), t0, h);
            for i in 0..S {
                let t = t0 + self.c[i] * h;
                self.state_at(orbit, i);
                system.jacobian(t, &self.x, p, &mut self.values);
                let block = &mut self.jac[i * n * n..(i + 1) * n * n];
                block.iter_mut().for_each(|v| *v = 0.0);
                for (&(r, c), &v) in self.pattern.iter().zip(&self.values) {
                    block[r * n + c] += v;
                }
            }
            // The stage matrix I - h (a_ij J_i) and the right-hand sides J_i Phi.
            let nn = n * n;
            for (i, (jac, rows)) in self
                .jac
                .chunks_exact(nn)
                .zip(self.stage.chunks_exact_mut(n * sn))
                .enumerate()
            {
                for (r, (jrow, row)) in jac
                    .chunks_exact(n)
                    .zip(rows.chunks_exact_mut(sn))
                    .enumerate()
                {
                    for (aij, block) in self.a[i * S..(i + 1) * S]
                        .iter()
                        .zip(row.chunks_exact_mut(n))
                    {
                        let f = -h * aij;
                        for (out, &v) in block.iter_mut().zip(jrow) {
                            *out = f * v;
                        }
                    }
                    row[i * n + r] += 1.0;
                    let krow = &mut self.k[(i * n + r) * n..(i * n + r + 1) * n];
                    krow.iter_mut().for_each(|v| *v = 0.0);
                    for (&v, phi_row) in jrow.iter().zip(self.fine.chunks_exact(n)) {
                        for (kq, &f) in krow.iter_mut().zip(phi_row) {
                            *kq += v * f;
                        }
                    }
                }
            }
            if !lu_in_place(&mut self.stage, &mut self.pivots, sn) {
                return Err(HbError::numerical(
                    Stage::new("the monodromy of the orbit"),
                    "a singular collocation step (the Jacobian is too large for the step)",
                ));
            }
            lu_solve(&self.stage, &self.pivots, sn, &mut self.k, n);
            self.next.copy_from_slice(&self.fine);
            for (bi, ki) in self.b.iter().zip(self.k.chunks_exact(nn)) {
                let f = h * bi;
                for (out, &v) in self.next.iter_mut().zip(ki) {
                    *out += f * v;
                }
            }
            std::mem::swap(&mut self.fine, &mut self.next);
        }
        Ok(())
    }

    /// The trigonometric tables of the step from `t0` of length `h` at base frequency `omega`.
    fn tables(&mut self, omega: f64, t0: f64, h: f64) {
        let mut first = [0.0; 2 * S];
        for i in 0..S {
            let (s, c) = (omega * (t0 + self.c[i] * h)).sin_cos();
            first[i] = c;
            first[S + i] = s;
        }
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

    /// The system's state on `orbit` at node `node` of the step whose [`Self::tables`] are
    /// made, into `self.x` (with the velocities of a structure's first-order view).
    #[inline(always)]
    fn state_at(&mut self, orbit: &Orbit, node: usize) {
        let dofs = orbit.dim();
        let velocities = 2 * dofs == self.n && dofs != self.n;
        let omega = orbit.omega();
        for i in 0..dofs {
            let (mut x, mut v) = (orbit.mean(i), 0.0);
            for (k, a, b) in orbit.harmonics(i) {
                let (c, s) = (self.trig[k][node], self.trig[k][S + node]);
                x += a * c + b * s;
                v += k as f64 * (b * c - a * s);
            }
            self.x[i] = x;
            if velocities {
                self.x[dofs + i] = omega * v;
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

/// LU with partial pivoting of the row-major `n x n` matrix `a` in place; `false` when a
/// pivot is zero or not finite.
#[inline(always)]
fn lu_in_place(a: &mut [f64], pivots: &mut [usize], n: usize) -> bool {
    for col in 0..n {
        let mut best = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[best * n + col].abs() {
                best = r;
            }
        }
        pivots[col] = best;
        if best != col {
            let (upper, lower) = a.split_at_mut(best * n);
            upper[col * n..(col + 1) * n].swap_with_slice(&mut lower[..n]);
        }
        let (upper, lower) = a.split_at_mut((col + 1) * n);
        let pivot_row = &upper[col * n..];
        let pivot = pivot_row[col];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        let inverse = 1.0 / pivot;
        for row in lower.chunks_exact_mut(n) {
            let f = row[col] * inverse;
            row[col] = f;
            if f != 0.0 {
                for (x, &u) in row[col + 1..].iter_mut().zip(&pivot_row[col + 1..]) {
                    *x -= f * u;
                }
            }
        }
    }
    true
}

/// Solves `A X = B` in place for the `n x cols` row-major `b`, with `a` and `pivots` from
/// [`lu_in_place`].
#[inline(always)]
fn lu_solve(a: &[f64], pivots: &[usize], n: usize, b: &mut [f64], cols: usize) {
    for (col, &p) in pivots.iter().enumerate().take(n) {
        if p != col {
            let (upper, lower) = b.split_at_mut(p * cols);
            upper[col * cols..(col + 1) * cols].swap_with_slice(&mut lower[..cols]);
        }
    }
    for r in 1..n {
        let (done, rest) = b.split_at_mut(r * cols);
        let target = &mut rest[..cols];
        for (c, &f) in a[r * n..r * n + r].iter().enumerate() {
            if f != 0.0 {
                for (x, &y) in target.iter_mut().zip(&done[c * cols..(c + 1) * cols]) {
                    *x -= f * y;
                }
            }
        }
    }
    for r in (0..n).rev() {
        let (head, solved) = b.split_at_mut((r + 1) * cols);
        let target = &mut head[r * cols..];
        for (c, &f) in a[r * n + r + 1..(r + 1) * n].iter().enumerate() {
            if f != 0.0 {
                for (x, &y) in target.iter_mut().zip(&solved[c * cols..(c + 1) * cols]) {
                    *x -= f * y;
                }
            }
        }
        let inverse = 1.0 / a[r * n + r];
        target.iter_mut().for_each(|x| *x *= inverse);
    }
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

    #[test]
    fn the_small_lu_solves_a_system_that_needs_pivoting() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 2.0, 0.0, 3.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|r| (0..3).map(|c| a[r * 3 + c] * x[c]).sum())
            .collect();
        let mut piv = vec![0; 3];
        assert!(lu_in_place(&mut a, &mut piv, 3));
        lu_solve(&a, &piv, 3, &mut b, 1);
        for (u, v) in b.iter().zip(x) {
            assert!((u - v).abs() < 1e-15);
        }
    }
}
