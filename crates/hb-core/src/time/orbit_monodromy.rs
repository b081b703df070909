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
//! # Half the period when the orbit is symmetric
//! When each state of the orbit has odd harmonics only or even harmonics only, and the
//! Jacobian at every node of the first half shifted by `T/2` is `S J S` (`S` the diagonal of
//! signs, `-1` for the odd states), both integrations of the pair run over the first half only
//! and square it: `Phi(T) = (S Phi(T/2))^2` ([`crate::time::half_wave`]). The step counts are
//! then even, and the result is the whole integration's up to rounding; the Jacobian is still
//! evaluated at every node of the period (for the check), the rest of a step's work is halved.
//! [`OrbitMonodromy::halved`] says whether the last orbit was.
//!
//! # A step's arithmetic
//! The orbit's states at a step's four nodes come from one pass over its harmonics (harmonic
//! after harmonic, each node's cosine and sine rotated on), the four Jacobians are scattered
//! into column-major blocks, and the stage matrix and the `n` right-hand sides `J_i Phi` are
//! written into one column-major `Sn x (Sn + n)` array that [`eliminate`] reduces in one pass
//! (the forward substitution rides along) before [`upper_solve`] and the update of `Phi`, kept
//! column-major while it is integrated. The sizes are constants for `n <= 4` ([`Fixed`]: the
//! same code instantiated per size, its loops unrolled), and the whole integration runs under
//! `pulp`'s runtime dispatch, so that on a CPU with AVX2 it is compiled 4-wide (no fused
//! multiply-adds: the same operations in the same order, and on the Duffing curve the same
//! matrices to the last bit as the scalar build's).
//!
//! Every buffer is made by [`OrbitMonodromy::new`]; [`OrbitMonodromy::monodromy`] allocates
//! nothing.

use crate::error::{HbError, Stage};
use crate::model::dynamics::Dynamics;
use crate::solver::small_lu::{eliminate, upper_solve, Dim, Fixed};
use crate::spectral::orbit::Orbit;
use crate::time::half_wave::HalfWave;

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
    /// The column-major offset `col * n + row` of each value the system's Jacobian writes, and
    /// whether an offset repeats (values then add up).
    offsets: Vec<usize>,
    repeated: bool,
    /// The Gauss-Legendre nodes, weights and matrix (row-major `S x S`).
    c: [f64; S],
    b: [f64; S],
    a: [f64; S * S],
    /// The state at a node, the Jacobian's values there and the dense Jacobians of the stages
    /// (`S` blocks of `n x n`, column-major).
    x: Vec<f64>,
    values: Vec<f64>,
    jac: Vec<f64>,
    /// The stage matrix (`Sn x Sn`) with the stage right-hand sides (`Sn x n`) appended as
    /// further columns, column-major, and the pivots.
    stage: Vec<f64>,
    pivots: Vec<usize>,
    /// The propagator of the coarse and of the fine integration (`n x n`, column-major while
    /// they run; the result is returned row-major).
    coarse: Vec<f64>,
    fine: Vec<f64>,
    /// The half-period maps `S Phi(T/2)` of the two integrations when they were halved (the
    /// fine one extrapolated and row-major after a halved orbit).
    half_coarse: Vec<f64>,
    half_fine: Vec<f64>,
    /// The orbit's harmonics, harmonic-major: `(a_k, b_k)` of state `i` at `k * dofs + i`
    /// (`k = 0`: the mean), zero where a state does not keep harmonic `k` (gathered once per
    /// orbit), and the states at a step's nodes.
    coefficients: Vec<[f64; 2]>,
    nodes: Vec<[f64; S]>,
    /// For each harmonic `k >= 1`, `cos(k theta_i)` then `sin(k theta_i)` at the `S` nodes of
    /// a step.
    trig: Vec<[f64; 2 * S]>,
    /// The coarse step count the next orbit starts from.
    first: usize,
    /// The accepted estimated error ([`MONODROMY_TOLERANCE`] unless set).
    tolerance: f64,
    /// The half-wave symmetry of the current orbit and its check.
    half_wave: HalfWave,
}

impl OrbitMonodromy {
    /// The set-up for orbits of `system`.
    pub fn new(system: &dyn Dynamics) -> Self {
        let n = system.info().dim();
        let pattern = system.jacobian_pattern();
        let offsets: Vec<usize> = pattern.iter().map(|e| e.col * n + e.row).collect();
        let half_wave = HalfWave::new(n, pattern.iter().map(|e| (e.row, e.col)).collect());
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
            stage: vec![0.0; S * n * (S * n + n)],
            pivots: vec![0; S * n],
            coarse: vec![0.0; n * n],
            fine: vec![0.0; n * n],
            half_coarse: vec![0.0; n * n],
            half_fine: vec![0.0; n * n],
            coefficients: Vec::new(),
            nodes: vec![[0.0; S]; n],
            trig: Vec::new(),
            first: FIRST_STEPS,
            tolerance: MONODROMY_TOLERANCE,
            half_wave,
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

    /// Whether the last orbit's integration covered half the period and squared it (the
    /// orbit and its Jacobian have a half-wave symmetry, [`crate::time::half_wave`]).
    pub fn halved(&self) -> bool {
        self.half_wave.active()
    }

    /// The half-period map `S Phi(T/2)` of the last orbit (row-major `n x n`, extrapolated
    /// like the monodromy matrix, whose square it is) when its integration was halved. On a
    /// basis that keeps, per state, only the harmonics of that state's sign (odd for `-1`,
    /// mean and even for `+1`), its eigenvalues are the multipliers of the harmonic-balance
    /// problem's own linearisation: their squares are the monodromy's.
    pub fn half_map(&self) -> Option<&[f64]> {
        self.halved().then_some(&self.half_fine[..])
    }

    /// Makes the table of harmonics long enough for orbits with `harmonics` harmonics (the
    /// only allocation, once per basis).
    pub fn reserve(&mut self, harmonics: usize) {
        let len = (harmonics + 1) * self.n;
        if self.coefficients.len() < len {
            self.coefficients.resize(len, [0.0; 2]);
        }
        if self.trig.len() < harmonics {
            self.trig.resize(harmonics, [0.0; 2 * S]);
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
        let dofs = orbit.dim();
        if dofs != self.n && 2 * dofs != self.n {
            return Err(HbError::InvalidInput(format!(
                "an orbit of {} states for a system of {}",
                dofs, self.n
            )));
        }
        let harmonics = orbit.basis().harmonics();
        self.reserve(harmonics);
        let table = &mut self.coefficients[..(harmonics + 1) * dofs];
        table.fill([0.0; 2]);
        for i in 0..dofs {
            table[i] = [orbit.mean(i), 0.0];
            for (k, a, b) in orbit.harmonics(i) {
                table[k * dofs + i] = [a, b];
            }
        }
        let period = orbit.period();
        let factor = ((1usize << (2 * S)) - 1) as f64;
        // A symmetric orbit integrates half of each grid, which must then have an even count.
        let even = usize::from(self.half_wave.detect(orbit));
        let mut m = self.first;
        loop {
            m += m & even;
            self.propagate(system, orbit, p, period, m)?;
            std::mem::swap(&mut self.coarse, &mut self.fine);
            std::mem::swap(&mut self.half_coarse, &mut self.half_fine);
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
                extrapolate_row_major(&mut self.fine, &self.coarse, factor, self.n);
                if self.half_wave.active() {
                    extrapolate_row_major(&mut self.half_fine, &self.half_coarse, factor, self.n);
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

    /// Integrates `Phi` over `[0, period]` with `m` equal steps into `self.fine`
    /// (column-major).
    fn propagate(
        &mut self,
        system: &dyn Dynamics,
        orbit: &Orbit,
        p: &[f64],
        period: f64,
        m: usize,
    ) -> Result<(), HbError> {
        // The sizes as constants for the smallest systems, so that the loops over them unroll
        // (the same code, instantiated per size): the states `n`, the stage system's `S n`
        // unknowns and its `S n + n` columns with the right-hand sides. All of it compiled
        // for AVX2 and FMA where the CPU has them (`pulp`'s runtime dispatch).
        let run = Run {
            system,
            orbit,
            p,
            period,
            m,
        };
        pulp::Arch::new().dispatch(Propagate { this: self, run })
    }

    /// [`Self::propagate`] in the instruction set `pulp` chose: the sizes as constants.
    #[inline(always)]
    fn propagate_dispatched(&mut self, run: Run) -> Result<(), HbError> {
        match self.n {
            1 => self.propagate_sized((Fixed::<1>, Fixed::<4>, Fixed::<5>), run),
            2 => self.propagate_sized((Fixed::<2>, Fixed::<8>, Fixed::<10>), run),
            3 => self.propagate_sized((Fixed::<3>, Fixed::<12>, Fixed::<15>), run),
            4 => self.propagate_sized((Fixed::<4>, Fixed::<16>, Fixed::<20>), run),
            n => self.propagate_sized((n, S * n, S * n + n), run),
        }
    }

    /// [`Self::propagate`] with the sizes `(n, S n, S n + n)`.
    #[inline(always)]
    fn propagate_sized<SN: Dim>(
        &mut self,
        (dim, stage_dim, width): (impl Dim, SN, impl Dim),
        run: Run,
    ) -> Result<(), HbError> {
        let Run {
            system,
            orbit,
            p,
            period,
            m,
        } = run;
        let n = dim.get();
        let sn = stage_dim.get();
        let nn = n * n;
        debug_assert!(sn == S * n && width.get() == sn + n);
        let h = period / m as f64;
        let phi = &mut self.fine[..nn];
        phi.fill(0.0);
        for i in 0..n {
            phi[i * n + i] = 1.0;
        }
        let stage = &mut self.stage[..sn * width.get()];
        let jac = &mut self.jac[..S * nn];
        let pivots = &mut self.pivots[..sn];
        // The nodes' angles advance by `omega h` from step to step: their cosines and sines
        // are rotated, and computed afresh every `RESYNC` steps against the rotations' drift.
        let omega = orbit.omega();
        let (advance_sin, advance_cos) = (omega * h).sin_cos();
        let (mut cos, mut sin) = ([0.0; S], [0.0; S]);
        let harmonics = orbit.basis().harmonics();
        // A symmetric orbit's first half, checked node by node, squared (`HalfWave`).
        let half = if self.half_wave.active() && m % 2 == 0 {
            m / 2
        } else {
            m
        };
        for step in 0..m {
            if step == half && self.half_wave.active() {
                self.half_wave.square(phi, &mut self.half_fine);
                return Ok(());
            }
            let t0 = step as f64 * h;
            if step % RESYNC == 0 {
                for i in 0..S {
                    (sin[i], cos[i]) = (omega * (t0 + self.c[i] * h)).sin_cos();
                }
            } else {
                for i in 0..S {
                    let (c, s) = (cos[i], sin[i]);
                    cos[i] = c * advance_cos - s * advance_sin;
                    sin[i] = s * advance_cos + c * advance_sin;
                }
            }
            node_states(
                &self.coefficients[..(harmonics + 1) * orbit.dim()],
                &mut self.trig[..harmonics],
                &mut self.nodes[..n],
                orbit.dim(),
                (&cos, &sin),
                omega,
            );
            for (i, block) in jac.chunks_exact_mut(nn).enumerate() {
                let t = t0 + self.c[i] * h;
                for (x, node) in self.x.iter_mut().zip(&self.nodes) {
                    *x = node[i];
                }
                system.jacobian(t, &self.x, p, &mut self.values);
                if step < half && self.half_wave.active() {
                    self.half_wave
                        .check(system, (t, &self.x, p), 0.5 * period, &self.values);
                }
                if self.repeated {
                    block.fill(0.0);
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
            // The stage matrix I - h (a_ij J_i) and, appended, the right-hand sides J_i Phi,
            // all column-major: entry (i n + r, j n + c) at (j n + c) sn + i n + r, and row
            // i n + r of right-hand side q at (sn + q) sn + i n + r. Every entry is written.
            // A column is made whole in `scratch` for the constant sizes (a store that a
            // wider load overlaps stalls that load), in place otherwise.
            let mut scratch = stage_dim.column();
            let (matrix, rhs) = stage.split_at_mut(sn * sn);
            for (j, columns) in matrix.chunks_exact_mut(n * sn).enumerate() {
                for (c, column) in columns.chunks_exact_mut(sn).enumerate() {
                    let out = if SN::WHOLE {
                        scratch.as_mut()
                    } else {
                        &mut *column
                    };
                    for (i, (out, block)) in out
                        .chunks_exact_mut(n)
                        .zip(jac.chunks_exact(nn))
                        .enumerate()
                    {
                        let f = -h * self.a[i * S + j];
                        for (o, &v) in out.iter_mut().zip(&block[c * n..(c + 1) * n]) {
                            *o = f * v;
                        }
                    }
                    out[j * n + c] += 1.0;
                    if SN::WHOLE {
                        column.copy_from_slice(scratch.as_mut());
                    }
                }
            }
            for (q, column) in rhs.chunks_exact_mut(sn).enumerate() {
                let out = if SN::WHOLE {
                    scratch.as_mut()
                } else {
                    &mut *column
                };
                for (out, block) in out.chunks_exact_mut(n).zip(jac.chunks_exact(nn)) {
                    out.fill(0.0);
                    for (c, jc) in block.chunks_exact(n).enumerate() {
                        let v = phi[q * n + c];
                        for (o, &j) in out.iter_mut().zip(jc) {
                            *o += j * v;
                        }
                    }
                }
                if SN::WHOLE {
                    column.copy_from_slice(scratch.as_mut());
                }
            }
            if eliminate(stage, pivots, stage_dim, width).is_none() {
                return Err(HbError::numerical(
                    Stage::new("the monodromy of the orbit"),
                    "a singular collocation step (the Jacobian is too large for the step)",
                ));
            }
            let (matrix, rhs) = stage.split_at_mut(sn * sn);
            upper_solve(matrix, stage_dim, rhs, dim);
            // Phi += h sum_i b_i K_i, column q of Phi from right-hand side q.
            for (column, k) in phi.chunks_exact_mut(n).zip(rhs.chunks_exact(sn)) {
                for (bi, ki) in self.b.iter().zip(k.chunks_exact(n)) {
                    let f = h * bi;
                    for (o, &v) in column.iter_mut().zip(ki) {
                        *o += f * v;
                    }
                }
            }
        }
        Ok(())
    }
}

/// `fine += (fine - coarse) / factor` (Richardson), then `fine` (column-major `n x n`, as
/// integrated) transposed to row-major.
fn extrapolate_row_major(fine: &mut [f64], coarse: &[f64], factor: f64, n: usize) {
    for (f, c) in fine.iter_mut().zip(coarse) {
        *f += (*f - *c) / factor;
    }
    for r in 0..n {
        for c in r + 1..n {
            fine.swap(r * n + c, c * n + r);
        }
    }
}

/// What [`OrbitMonodromy::propagate`] integrates: the system, the orbit, the parameters, the
/// period and the step count.
#[derive(Clone, Copy)]
struct Run<'a> {
    system: &'a dyn Dynamics,
    orbit: &'a Orbit,
    p: &'a [f64],
    period: f64,
    m: usize,
}

/// [`OrbitMonodromy::propagate`]'s call, for `pulp`'s dispatch (a closure would be compiled
/// outside the function that enables the instruction set).
struct Propagate<'a> {
    this: &'a mut OrbitMonodromy,
    run: Run<'a>,
}

impl pulp::WithSimd for Propagate<'_> {
    type Output = Result<(), HbError>;

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) -> Self::Output {
        self.this.propagate_dispatched(self.run)
    }
}

/// The orbit's states (and, for a structure's first-order view, velocities) at the `S` nodes
/// of a step, into `nodes` (row `i` for state `i`, `dofs + i` for its velocity), from the
/// harmonic-major `coefficients` and the `cos` and `sin` of the base frequency times the
/// nodes' times: first the table `trig` of `cos` then `sin` of `k` times the nodes' angles
/// (row `k - 1`, by rotation), then each state summed in registers (a sum kept in memory
/// would wait on its own stores).
#[inline(always)]
fn node_states(
    coefficients: &[[f64; 2]],
    trig: &mut [[f64; 2 * S]],
    nodes: &mut [[f64; S]],
    dofs: usize,
    (cos, sin): (&[f64; S], &[f64; S]),
    omega: f64,
) {
    let velocities = nodes.len() == 2 * dofs;
    let (mut ck, mut sk) = (*cos, *sin);
    for (k, entry) in trig.iter_mut().enumerate() {
        if k > 0 {
            let (c, s) = (ck, sk);
            for j in 0..S {
                ck[j] = c[j] * cos[j] - s[j] * sin[j];
                sk[j] = s[j] * cos[j] + c[j] * sin[j];
            }
        }
        entry[..S].copy_from_slice(&ck);
        entry[S..].copy_from_slice(&sk);
    }
    let (means, terms) = coefficients.split_at(dofs);
    for (i, mean) in means.iter().enumerate() {
        let mut x = [mean[0]; S];
        let mut v = [0.0; S];
        for (k, (entry, row)) in trig.iter().zip(terms.chunks_exact(dofs)).enumerate() {
            let [a, b] = row[i];
            for j in 0..S {
                let (c, s) = (entry[j], entry[S + j]);
                x[j] += a * c + b * s;
                if velocities {
                    v[j] += (k + 1) as f64 * (b * c - a * s);
                }
            }
        }
        nodes[i] = x;
        if velocities {
            nodes[dofs + i] = v.map(|d| omega * d);
        }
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
    use crate::model::dynamics::JacobianEntry;
    use crate::model::info::{FrequencyKind, Parameter, SystemInfo};
    use crate::spectral::basis::SpectralBasis;
    use crate::spectral::selection::HarmonicSelection;

    /// `u' = -u + w^2 + eps cos(Omega t) u`, `w' = -(1 + u) w + cos(Omega t)`: with
    /// `eps = 0` the Jacobian along an orbit with `u` even and `w` odd has the half-wave
    /// symmetry `S = diag(1, -1)` (its `(0, 1)` and `(1, 0)` entries change sign); the
    /// parametric term at `Omega` breaks it.
    struct Pair {
        info: SystemInfo,
        eps: f64,
    }

    impl Pair {
        fn new(eps: f64) -> Self {
            let info = SystemInfo::new(
                "pair",
                ["u", "w"],
                vec![Parameter::new("Omega", 1.0, "forcing frequency")],
                FrequencyKind::Parameter(0),
            );
            Self { info, eps }
        }
    }

    impl Dynamics for Pair {
        fn info(&self) -> &SystemInfo {
            &self.info
        }

        fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
            let c = (p[0] * t).cos();
            out[0] = -x[0] + x[1] * x[1] + self.eps * c * x[0];
            out[1] = -(1.0 + x[0]) * x[1] + c;
        }

        fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
            JacobianEntry::dense(2)
        }

        fn jacobian(&self, t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
            v[0] = -1.0 + self.eps * (p[0] * t).cos();
            v[1] = 2.0 * x[1];
            v[2] = -x[1];
            v[3] = -(1.0 + x[0]);
        }
    }

    /// An orbit at `Omega = 1.3` (not a solution: the monodromy is that of the linearisation
    /// about whatever orbit it is given) with `u` even and `w` odd, and `junk` added to `w`'s
    /// second harmonic.
    fn orbit(junk: f64) -> Orbit {
        let basis = SpectralBasis::new(
            3,
            &[HarmonicSelection::All, HarmonicSelection::All],
            Some(2),
            None,
        )
        .expect("basis");
        // Per state: mean, (cos, sin) of harmonics 1, 2, 3.
        let u = [0.5, 0.0, 0.0, 0.2, -0.1, 0.0, 0.0];
        let w = [0.0, 0.8, 0.3, junk, 0.0, 0.05, -0.02];
        Orbit::new(basis, [u, w].concat(), 1.3)
    }

    /// The propagator (row-major) over `periods` periods by classical Runge-Kutta with 8000
    /// steps per period, the orbit evaluated from its series at every stage.
    fn runge_kutta(system: &dyn Dynamics, orbit: &Orbit, p: &[f64], periods: f64) -> Vec<f64> {
        let steps = (8000.0 * periods) as usize;
        let h = periods * orbit.period() / steps as f64;
        let product = |t: f64, phi: &[f64; 4]| {
            let x = [orbit.eval(0, t, 0), orbit.eval(1, t, 0)];
            let mut j = [0.0; 4];
            system.jacobian(t, &x, p, &mut j);
            let mut out = [0.0; 4];
            for r in 0..2 {
                for c in 0..2 {
                    out[r * 2 + c] = j[r * 2] * phi[c] + j[r * 2 + 1] * phi[2 + c];
                }
            }
            out
        };
        let axpy = |phi: &[f64; 4], k: &[f64; 4], f: f64| {
            let mut out = *phi;
            for (o, v) in out.iter_mut().zip(k) {
                *o += f * v;
            }
            out
        };
        let mut phi = [1.0, 0.0, 0.0, 1.0];
        for step in 0..steps {
            let t = step as f64 * h;
            let k1 = product(t, &phi);
            let k2 = product(t + h / 2.0, &axpy(&phi, &k1, h / 2.0));
            let k3 = product(t + h / 2.0, &axpy(&phi, &k2, h / 2.0));
            let k4 = product(t + h, &axpy(&phi, &k3, h));
            for i in 0..4 {
                phi[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        phi.to_vec()
    }

    /// The monodromy of `system` about `orbit`, whether it was halved, and its largest
    /// difference from Runge-Kutta's.
    fn against_runge_kutta(system: &Pair, orbit: &Orbit) -> (bool, f64) {
        let p = [orbit.omega()];
        let reference = runge_kutta(system, orbit, &p, 1.0);
        let mut mono = OrbitMonodromy::new(system);
        let (phi, _) = mono.monodromy(system, orbit, &p).expect("monodromy");
        let error = phi
            .iter()
            .zip(&reference)
            .fold(0.0_f64, |e, (a, b)| e.max((a - b).abs()));
        (mono.halved(), error)
    }

    #[test]
    fn a_half_wave_symmetric_linearisation_integrates_half_the_period() {
        let (halved, error) = against_runge_kutta(&Pair::new(0.0), &orbit(0.0));
        assert!(halved);
        assert!(error < 1e-10, "{error:e}");
        // The half-period map S Phi(T/2), S = diag(1, -1): Runge-Kutta over half the period.
        let (system, orbit) = (Pair::new(0.0), orbit(0.0));
        let p = [orbit.omega()];
        let mut half = runge_kutta(&system, &orbit, &p, 0.5);
        half[2] = -half[2];
        half[3] = -half[3];
        let mut mono = OrbitMonodromy::new(&system);
        mono.monodromy(&system, &orbit, &p).expect("monodromy");
        let map = mono.half_map().expect("halved");
        for (a, b) in map.iter().zip(&half) {
            assert!((a - b).abs() < 1e-10, "{a} against {b}");
        }
    }

    #[test]
    fn a_term_that_breaks_the_symmetry_is_caught_at_the_nodes() {
        // The orbit is symmetric, the system is not: the comparison of the Jacobians fails
        // and the whole period is integrated (the squared half would be wrong by O(eps)).
        let (halved, error) = against_runge_kutta(&Pair::new(0.3), &orbit(0.0));
        assert!(!halved);
        let system = Pair::new(0.3);
        let mut mono = OrbitMonodromy::new(&system);
        mono.monodromy(&system, &orbit(0.0), &[1.3])
            .expect("monodromy");
        assert!(mono.half_map().is_none());
        assert!(error < 1e-10, "{error:e}");
    }

    #[test]
    fn an_orbit_with_both_parities_in_a_state_is_integrated_whole() {
        let (halved, error) = against_runge_kutta(&Pair::new(0.0), &orbit(1e-6));
        assert!(!halved);
        assert!(error < 1e-10, "{error:e}");
        // Rounding-sized harmonics of the other parity still count as symmetric.
        let (halved, error) = against_runge_kutta(&Pair::new(0.0), &orbit(1e-15));
        assert!(halved);
        assert!(error < 1e-10, "{error:e}");
    }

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
