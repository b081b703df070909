//! The forced, damped Duffing oscillator
//! `x'' + 2 zeta x' + alpha x + gamma x^3 = F cos(Omega t)`, as the first-order system
//! `x' = v`, `v' = -2 zeta v - alpha x - gamma x^3 + F cos(Omega t)`.
//!
//! `alpha = 1` (the default) is the classical hardening oscillator; `alpha = -1, gamma = 1` is
//! the two-well (Ueda-Holmes) oscillator, whose in-well orbits period-double as `F` grows.

use std::sync::LazyLock;

use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter, SystemInfo};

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
        let (q, v) = (x[0], x[1]);
        out[0] = v;
        out[1] = -2.0 * p[param::ZETA] * v - p[param::ALPHA] * q - p[param::GAMMA] * q * q * q
            + p[param::F] * (p[param::OMEGA] * t).cos();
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
        v[1] = -p[param::ALPHA] - 3.0 * p[param::GAMMA] * x[0] * x[0];
        v[2] = -2.0 * p[param::ZETA];
    }
}
