//! A chain of `N` forced Duffing oscillators coupled by linear springs, the scaling benchmark
//! of issue 7:
//!
//! ```text
//! x_i'' + 2 zeta x_i' + k (2 x_i - x_{i-1} - x_{i+1}) + x_i + gamma x_i^3 = F cos(Omega t) delta_{i0}
//! ```
//!
//! for `i = 0 .. N-1` with fixed ends `x_{-1} = x_N = 0`, as the first-order system
//! `x_i' = v_i`, `v_i' = -2 zeta v_i - k (2 x_i - x_{i-1} - x_{i+1}) - x_i - gamma x_i^3 + ...`.
//! The state order is `x_0, v_0, x_1, v_1, ...` (`x_i` is state `2 i`, `v_i` state `2 i + 1`).
//!
//! `df/dx` has `5 N - 2` structural non-zeros: per mass `dx_i'/dv_i = 1`, `dv_i'/dv_i = -2 zeta`
//! and the couplings `dv_i'/dx_{i +- 1} = k` are constant (they are filled into the HB
//! Jacobian without a Fourier transform); only the self term
//! `dv_i'/dx_i = -2 k - 1 - 3 gamma x_i^2` varies. So the HB Jacobian is block tridiagonal
//! with one full `(2H+1) x (2H+1)` block per mass and diagonal blocks elsewhere.
//!
//! With one mass the spring term is `2 k x_0`: the chain is [`crate::Duffing`] with
//! `alpha = 1 + 2 k`.

use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter, SampleBatch, SystemInfo};

/// Parameter indices, in the order of the chain's [`SystemInfo::parameters`].
pub mod param {
    /// Damping ratio `zeta`.
    pub const ZETA: usize = 0;
    /// Coupling spring stiffness `k`.
    pub const K: usize = 1;
    /// Cubic stiffness `gamma` of each spring to ground.
    pub const GAMMA: usize = 2;
    /// Forcing amplitude `F` on the first mass.
    pub const F: usize = 3;
    /// Forcing frequency `Omega`.
    pub const OMEGA: usize = 4;
}

/// `N` Duffing oscillators in a line, neighbours coupled by linear springs, ends fixed, the
/// first mass forced (states `x0, v0, x1, v1, ...`).
#[derive(Clone, Debug, PartialEq)]
pub struct DuffingChain {
    n: usize,
    info: SystemInfo,
}

impl DuffingChain {
    /// A chain of `n` masses.
    ///
    /// # Panics
    /// If `n == 0`.
    pub fn new(n: usize) -> Self {
        assert!(n >= 1, "a Duffing chain needs at least one mass");
        let info = SystemInfo::new(
            "duffing_chain",
            (0..n).flat_map(|i| [format!("x{i}"), format!("v{i}")]),
            vec![
                Parameter::new("zeta", 0.02, "damping ratio of every mass"),
                Parameter::new(
                    "k",
                    1.0,
                    "stiffness of the linear springs between neighbours",
                ),
                Parameter::new("gamma", 0.1, "cubic stiffness of each spring to ground"),
                Parameter::new(
                    "F",
                    0.5,
                    "forcing amplitude on the first mass: F cos(Omega t)",
                ),
                Parameter::new("Omega", 1.0, "forcing angular frequency"),
            ],
            FrequencyKind::Parameter(param::OMEGA),
        )
        .with_polynomial_degree(Some(3));
        Self { n, info }
    }

    /// The number of masses `N`.
    pub fn masses(&self) -> usize {
        self.n
    }
}

impl Default for DuffingChain {
    /// The registered default, `N = 10`.
    fn default() -> Self {
        Self::new(10)
    }
}

impl Dynamics for DuffingChain {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.n;
        let (zeta, k, gamma) = (p[param::ZETA], p[param::K], p[param::GAMMA]);
        for i in 0..n {
            let q = x[2 * i];
            let v = x[2 * i + 1];
            let left = if i > 0 { x[2 * i - 2] } else { 0.0 };
            let right = if i + 1 < n { x[2 * i + 2] } else { 0.0 };
            out[2 * i] = v;
            out[2 * i + 1] = -2.0 * zeta * v - k * (2.0 * q - left - right) - q - gamma * q * q * q;
        }
        out[1] += p[param::F] * (p[param::OMEGA] * t).cos();
    }

    /// One loop over the samples per mass, the same arithmetic as [`Dynamics::rhs`].
    fn rhs_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let (n, p) = (at.len(), at.parameters());
        let (zeta, k, gamma) = (p[param::ZETA], p[param::K], p[param::GAMMA]);
        for (i, pair) in out.chunks_exact_mut(2 * n).enumerate() {
            let (q, v) = (at.state(2 * i), at.state(2 * i + 1));
            let left = (i > 0).then(|| at.state(2 * i - 2));
            let right = (i + 1 < self.n).then(|| at.state(2 * i + 2));
            let (dq, dv) = pair.split_at_mut(n);
            dq.copy_from_slice(v);
            let side = |c: Option<&[f64]>, j: usize| c.map_or(0.0, |c| c[j]);
            for (j, o) in dv.iter_mut().enumerate() {
                let (qj, vj) = (q[j], v[j]);
                let coupling = 2.0 * qj - side(left, j) - side(right, j);
                *o = -2.0 * zeta * vj - k * coupling - qj - gamma * qj * qj * qj;
            }
        }
        let (f, omega) = (p[param::F], p[param::OMEGA]);
        for (o, &t) in out[n..2 * n].iter_mut().zip(at.times()) {
            *o += f * (omega * t).cos();
        }
    }

    /// Per mass `i`, in this order: `(x_i, v_i)` constant, `(v_i, x_{i-1})` constant (if
    /// `i > 0`), `(v_i, x_i)` varying, `(v_i, v_i)` constant, `(v_i, x_{i+1})` constant (if
    /// `i < N - 1`).
    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        let n = self.n;
        let mut entries = Vec::with_capacity(5 * n);
        for i in 0..n {
            let (xi, vi) = (2 * i, 2 * i + 1);
            entries.push(JacobianEntry::constant(xi, vi));
            if i > 0 {
                entries.push(JacobianEntry::constant(vi, xi - 2));
            }
            entries.push(JacobianEntry::varying(vi, xi));
            entries.push(JacobianEntry::constant(vi, vi));
            if i + 1 < n {
                entries.push(JacobianEntry::constant(vi, xi + 2));
            }
        }
        entries
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        let n = self.n;
        let (zeta, k, gamma) = (p[param::ZETA], p[param::K], p[param::GAMMA]);
        let mut e = 0;
        for i in 0..n {
            let q = x[2 * i];
            values[e] = 1.0;
            e += 1;
            if i > 0 {
                values[e] = k;
                e += 1;
            }
            values[e] = -2.0 * k - 1.0 - 3.0 * gamma * q * q;
            values[e + 1] = -2.0 * zeta;
            e += 2;
            if i + 1 < n {
                values[e] = k;
                e += 1;
            }
        }
    }

    /// The constant entries filled, the varying one per mass in one loop; the pattern's
    /// order as in [`Dynamics::jacobian`].
    fn jacobian_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let (n, p) = (at.len(), at.parameters());
        let (zeta, k, gamma) = (p[param::ZETA], p[param::K], p[param::GAMMA]);
        let mut entries = out.chunks_exact_mut(n);
        let fill = |c: Option<&mut [f64]>, v: f64| c.into_iter().for_each(|c| c.fill(v));
        for i in 0..self.n {
            fill(entries.next(), 1.0);
            if i > 0 {
                fill(entries.next(), k);
            }
            if let Some(c) = entries.next() {
                for (o, &q) in c.iter_mut().zip(at.state(2 * i)) {
                    *o = -2.0 * k - 1.0 - 3.0 * gamma * q * q;
                }
            }
            fill(entries.next(), -2.0 * zeta);
            if i + 1 < self.n {
                fill(entries.next(), k);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::duffing::param as dp;
    use crate::Duffing;
    use hb_core::check::check_dynamics;
    use hb_core::{simulate, HbProblem, SimulationOptions};
    use std::f64::consts::PI;

    fn defaults(s: &dyn Dynamics) -> Vec<f64> {
        s.info().defaults()
    }

    #[test]
    fn jacobian_is_exact_and_pattern_is_tight() {
        for n in [1, 3, 7] {
            let chain = DuffingChain::new(n);
            check_dynamics(&chain, &defaults(&chain), 2.0, 30)
                .unwrap_or_else(|e| panic!("n = {n}: {e}"));
            assert_eq!(chain.jacobian_pattern().len(), 5 * n - 2);
        }
    }

    #[test]
    fn one_mass_is_duffing_with_alpha_one_plus_two_k() {
        let chain = DuffingChain::new(1);
        let pc = defaults(&chain);
        let mut pd = defaults(&Duffing);
        pd[dp::ZETA] = pc[param::ZETA];
        pd[dp::GAMMA] = pc[param::GAMMA];
        pd[dp::F] = pc[param::F];
        pd[dp::OMEGA] = pc[param::OMEGA];
        pd[dp::ALPHA] = 1.0 + 2.0 * pc[param::K];
        let mut rng = hb_core::check::SplitMix::new(11);
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        for _ in 0..200 {
            let x = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
            let t = rng.uniform(0.0, 20.0);
            chain.rhs(t, &x, &pc, &mut a);
            Duffing.rhs(t, &x, &pd, &mut b);
            for i in 0..2 {
                assert!(
                    (a[i] - b[i]).abs() <= 1e-14 * (1.0 + b[i].abs()),
                    "f{i} at x = {x:?}, t = {t}: chain {} vs duffing {}",
                    a[i],
                    b[i]
                );
            }
        }
    }

    #[test]
    fn registered_as_builtin() {
        let s = crate::builtin("duffing_chain").expect("registered");
        assert_eq!(s.info().dim(), 20);
        assert!(crate::BUILTINS.contains(&"duffing_chain"));
        assert_eq!(crate::duffing_chain(4).info().dim(), 8);
    }

    /// HB at H = 5 against a DOP853 integration from rest, 60 forcing periods with
    /// `zeta = 0.1` (transients decay like `exp(-zeta t)`, `exp(-37.7)` here), in the first
    /// harmonic of `x_0` from a DFT of the last period.
    #[test]
    fn hb_matches_time_integration() {
        let chain = DuffingChain::new(3);
        let problem = HbProblem::new(&chain, 5)
            .unwrap()
            .with_parameter("zeta", 0.1)
            .unwrap();
        let sol = problem.solve(None).unwrap();
        assert!(sol.converged(), "{:?}", sol.report);
        let (c_hb, s_hb) = sol.orbit.harmonic(0, 1).unwrap();

        let p = problem.parameters();
        let period = 2.0 * PI / p[param::OMEGA];
        let samples = 64;
        let periods = 60.0;
        let traj = simulate(
            &chain,
            p,
            &[0.0; 6],
            &[],
            0.0,
            periods * period,
            period / samples as f64,
            &SimulationOptions::default(),
        )
        .unwrap();
        let last = &traj.values[traj.values.len() - 1 - samples..traj.values.len() - 1];
        let (mut c, mut s) = (0.0, 0.0);
        for (j, v) in last.iter().enumerate() {
            let tau = 2.0 * PI * j as f64 / samples as f64;
            c += 2.0 * v[0] * tau.cos() / samples as f64;
            s += 2.0 * v[0] * tau.sin() / samples as f64;
        }
        assert!(
            (c - c_hb).abs() < 1e-6 && (s - s_hb).abs() < 1e-6,
            "HB ({c_hb}, {s_hb}) vs time ({c}, {s})"
        );
    }
}
