//! The builtin systems by name, as the CLI and specs refer to them.

use hb_core::Dynamics;

use crate::{Duffing, Sleigh, VanDerPol};

/// The names of every builtin system.
pub const BUILTINS: &[&str] = &["sleigh", "duffing", "van_der_pol"];

/// The builtin system called `name`.
pub fn builtin(name: &str) -> Option<Box<dyn Dynamics>> {
    match name {
        "sleigh" => Some(Box::new(Sleigh)),
        "duffing" => Some(Box::new(Duffing)),
        "van_der_pol" => Some(Box::new(VanDerPol)),
        _ => None,
    }
}

/// A one-line description of builtin `name`.
pub fn describe(name: &str) -> Option<&'static str> {
    match name {
        "sleigh" => Some("dissipative Chaplygin sleigh driven by a rotor torque A sin(Omega t) (Fedonyuk et al.)"),
        "duffing" => Some("forced Duffing oscillator x'' + 2 zeta x' + alpha x + gamma x^3 = F cos(Omega t)"),
        "van_der_pol" => Some("self-excited Van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0"),
        _ => None,
    }
}
