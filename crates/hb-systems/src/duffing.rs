//! The forced, damped Duffing oscillator
//! `x'' + 2 zeta x' + alpha x + gamma x^3 = F cos(Omega t)`, as the first-order system
//! `x' = v`, `v' = -2 zeta v - alpha x - gamma x^3 + F cos(Omega t)`.
//!
//! `alpha = 1` (the default) is the classical hardening oscillator; `alpha = -1, gamma = 1` is
//! the two-well (Ueda-Holmes) oscillator, whose in-well orbits period-double as `F` grows.

use std::sync::LazyLock;

use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter, SampleBatch, SystemInfo};

/// Parameter indices, in the order of Duffing's [`SystemInfo::parameters`].
pub mod param {
    /// Damping ratio `zeta`.
    pub const ZETA: usize = 0;
    /// Cubic stiffness `gamma`.
    pub const GAMMA: usize = 1;
    /// Forcing amplitude `F`.
    pub const F: usize = 2;
    /// Forcing frequency `Omega`.
    pub const OMEGA: usize = 3;
    /// Linear stiffness `alpha`.
    pub const ALPHA: usize = 4;
}

/// The forced Duffing oscillator (states `x`, `v`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Duffing;

static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "duffing",
        ["x", "v"],
        vec![
            Parameter::new("zeta", 0.05, "damping ratio"),
            Parameter::new("gamma", 0.1, "cubic stiffness"),
            Parameter::new("F", 0.5, "forcing amplitude: force = F cos(Omega t)"),
            Parameter::new("Omega", 1.0, "forcing angular frequency"),
            Parameter::new(
                "alpha",
                1.0,
                "linear stiffness (-1 with gamma = 1: two-well)",
            ),
        ],
        FrequencyKind::Parameter(param::OMEGA),
    )
    .with_polynomial_degree(Some(3))
});

impl Dynamics for Duffing {
    fn info(&self) -> &SystemInfo {
        &INFO
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = acceleration(t, x[0], x[1], p);
    }

    /// One loop over the samples, the same arithmetic as [`Dynamics::rhs`].
    fn rhs_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let (dq, dv) = out.split_at_mut(at.len());
        dq.copy_from_slice(at.state(1));
        let samples = at.times().iter().zip(at.state(0)).zip(at.state(1));
        for (o, ((&t, &q), &v)) in dv.iter_mut().zip(samples) {
            *o = acceleration(t, q, v, at.parameters());
        }
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        vec![
            JacobianEntry::constant(0, 1),
            JacobianEntry::varying(1, 0),
            JacobianEntry::constant(1, 1),
        ]
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
        v[0] = 1.0;
        v[1] = stiffness(x[0], p);
        v[2] = -2.0 * p[param::ZETA];
    }

    /// The two constant entries filled, the varying one in one loop.
    fn jacobian_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let p = at.parameters();
        let n = at.len();
        let (dq, rest) = out.split_at_mut(n);
        let (dvq, dvv) = rest.split_at_mut(n);
        dq.fill(1.0);
        for (o, &q) in dvq.iter_mut().zip(at.state(0)) {
            *o = stiffness(q, p);
        }
        dvv.fill(-2.0 * p[param::ZETA]);
    }
}

/// `v' = -2 zeta v - alpha x - gamma x^3 + F cos(Omega t)`.
#[inline(always)]
fn acceleration(t: f64, q: f64, v: f64, p: &[f64]) -> f64 {
    -2.0 * p[param::ZETA] * v - p[param::ALPHA] * q - p[param::GAMMA] * q * q * q
        + p[param::F] * (p[param::OMEGA] * t).cos()
}

/// `d v' / d x = -alpha - 3 gamma x^2`.
#[inline(always)]
fn stiffness(q: f64, p: &[f64]) -> f64 {
    -p[param::ALPHA] - 3.0 * p[param::GAMMA] * q * q
}
