//! The builtin systems by name, as the CLI and specs refer to them.

use hb_core::Dynamics;

use crate::{Duffing, DuffingChain, Sleigh, VanDerPol};

/// The names of every builtin system.
pub const BUILTINS: &[&str] = &["sleigh", "duffing", "van_der_pol", "duffing_chain"];

/// The builtin system called `name`.
pub fn builtin(name: &str) -> Option<Box<dyn Dynamics>> {
    match name {
        "sleigh" => Some(Box::new(Sleigh)),
        "duffing" => Some(Box::new(Duffing)),
        "van_der_pol" => Some(Box::new(VanDerPol)),
        "duffing_chain" => Some(duffing_chain(10)),
        _ => None,
    }
}

/// A [`DuffingChain`] of `n` masses (the builtin `duffing_chain` has `n = 10`).
///
/// # Panics
/// If `n == 0`.
pub fn duffing_chain(n: usize) -> Box<dyn Dynamics> {
    Box::new(DuffingChain::new(n))
}

/// A one-line description of builtin `name`.
pub fn describe(name: &str) -> Option<&'static str> {
    match name {
        "sleigh" => Some("dissipative Chaplygin sleigh driven by a rotor torque A sin(Omega t) (Fedonyuk et al.)"),
        "duffing" => Some("forced Duffing oscillator x'' + 2 zeta x' + alpha x + gamma x^3 = F cos(Omega t)"),
        "van_der_pol" => Some("self-excited Van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0"),
        "duffing_chain" => Some("10 Duffing oscillators in a line coupled by springs k, ends fixed, the first forced by F cos(Omega t)"),
        _ => None,
    }
}
