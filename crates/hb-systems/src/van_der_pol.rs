//! The Van der Pol oscillator `x'' - mu (1 - x^2) x' + x = 0`, a self-excited system whose
//! limit cycle's frequency is an unknown: `x' = v`, `v' = mu (1 - x^2) v - x`.
//!
//! Reference data: at `mu = 1` the period is 6.6632868593 and the amplitude (max of x)
//! 2.0086198609 (classical values, e.g. Strogatz, *Nonlinear Dynamics and Chaos*, and the
//! tables of Urabe; reproduced by shooting in this project's tests).

use std::sync::LazyLock;

use hb_core::{
    Dynamics, FrequencyKind, HarmonicSelection, JacobianEntry, Parameter, SampleBatch, SystemInfo,
};

/// The period at `mu = 1` (literature).
pub const PERIOD_MU1: f64 = 6.6632868593;
/// The amplitude (maximum of `x`) at `mu = 1` (literature).
pub const AMPLITUDE_MU1: f64 = 2.0086198609;

/// The Van der Pol oscillator (states `x`, `v`; parameter `mu`).
#[derive(Clone, Copy, Debug, Default)]
pub struct VanDerPol;

static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "van_der_pol",
        ["x", "v"],
        vec![Parameter::new("mu", 1.0, "nonlinear damping")],
        FrequencyKind::Autonomous,
    )
    // x(t + T/2) = -x(t): the limit cycle carries odd harmonics only.
    .with_harmonics(vec![HarmonicSelection::Odd, HarmonicSelection::Odd])
    .with_polynomial_degree(Some(3))
});

impl Dynamics for VanDerPol {
    fn info(&self) -> &SystemInfo {
        &INFO
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = acceleration(x[0], x[1], p[0]);
    }

    /// One loop over the samples, the same arithmetic as [`Dynamics::rhs`].
    fn rhs_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let (dq, dv) = out.split_at_mut(at.len());
        dq.copy_from_slice(at.state(1));
        let mu = at.parameters()[0];
        for (o, (&q, &v)) in dv.iter_mut().zip(at.state(0).iter().zip(at.state(1))) {
            *o = acceleration(q, v, mu);
        }
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        vec![
            JacobianEntry::constant(0, 1),
            JacobianEntry::varying(1, 0),
            JacobianEntry::varying(1, 1),
        ]
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], v: &mut [f64]) {
        v[0] = 1.0;
        v[1] = by_position(x[0], x[1], p[0]);
        v[2] = by_velocity(x[0], p[0]);
    }

    /// The constant entry filled, the varying ones in one loop each.
    fn jacobian_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        let (n, mu) = (at.len(), at.parameters()[0]);
        let (dq, rest) = out.split_at_mut(n);
        let (dvq, dvv) = rest.split_at_mut(n);
        dq.fill(1.0);
        for (o, (&q, &v)) in dvq.iter_mut().zip(at.state(0).iter().zip(at.state(1))) {
            *o = by_position(q, v, mu);
        }
        for (o, &q) in dvv.iter_mut().zip(at.state(0)) {
            *o = by_velocity(q, mu);
        }
    }
}

/// `v' = mu (1 - x^2) v - x`.
#[inline(always)]
fn acceleration(q: f64, v: f64, mu: f64) -> f64 {
    mu * (1.0 - q * q) * v - q
}

/// `d v' / d x = -2 mu x v - 1`.
#[inline(always)]
fn by_position(q: f64, v: f64, mu: f64) -> f64 {
    -2.0 * mu * q * v - 1.0
}

/// `d v' / d v = mu (1 - x^2)`.
#[inline(always)]
fn by_velocity(q: f64, mu: f64) -> f64 {
    mu * (1.0 - q * q)
}
