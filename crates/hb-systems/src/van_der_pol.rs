//! The Van der Pol oscillator `x'' - mu (1 - x^2) x' + x = 0`, a self-excited system whose
//! limit cycle's frequency is an unknown: `x' = v`, `v' = mu (1 - x^2) v - x`.
//!
//! Reference data: at `mu = 1` the period is 6.6632868593 and the amplitude (max of x)
//! 2.0086198609 (classical values, e.g. Strogatz, *Nonlinear Dynamics and Chaos*, and the
//! tables of Urabe; reproduced by shooting in this project's tests).

use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter};

/// The period at `mu = 1` (literature).
pub const PERIOD_MU1: f64 = 6.6632868593;
/// The amplitude (maximum of `x`) at `mu = 1` (literature).
pub const AMPLITUDE_MU1: f64 = 2.0086198609;

/// The Van der Pol oscillator (states `x`, `v`; parameter `mu`).
#[derive(Clone, Copy, Debug, Default)]
pub struct VanDerPol;

impl Dynamics for VanDerPol {
    fn name(&self) -> &str {
        "van_der_pol"
    }

    fn state_names(&self) -> Vec<String> {
        vec!["x".into(), "v".into()]
    }

    fn dim(&self) -> usize {
        2
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![Parameter::new("mu", 1.0, "nonlinear damping")]
    }

    fn frequency(&self) -> FrequencyKind {
        FrequencyKind::Autonomous
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = p[0] * (1.0 - x[0] * x[0]) * x[1] - x[0];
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
        v[1] = -2.0 * p[0] * x[0] * x[1] - 1.0;
        v[2] = p[0] * (1.0 - x[0] * x[0]);
    }

    fn harmonics(&self, _state: usize) -> hb_core::HarmonicSelection {
        // x(t + T/2) = -x(t): the limit cycle carries odd harmonics only.
        hb_core::HarmonicSelection::Odd
    }

    fn polynomial_degree(&self) -> Option<u32> {
        Some(3)
    }
}
