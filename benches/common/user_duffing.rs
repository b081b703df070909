//! The Duffing oscillator written as equations, with the builtin's parameters and defaults:
//! shared by `benches/user_defined.rs` and `examples/user_defined_count.rs`.

use hb::systems::equations::{EquationError, EquationSystem};
use hb::systems::Duffing;
use hb::{Dynamics, FrequencyKind};

/// `x' = v`, `v' = -2*zeta*v - alpha*x - gamma*x^3 + F*cos(Omega*t)` (exmex, symbolic
/// Jacobian), forced at `Omega` as the builtin [`Duffing`] is.
pub fn user_duffing() -> Result<EquationSystem, EquationError> {
    let params = Duffing
        .info()
        .parameters()
        .iter()
        .map(|p| (p.name.clone(), p.default))
        .collect();
    EquationSystem::new(
        "duffing_user",
        vec!["x".into(), "v".into()],
        [
            ("x", "v"),
            ("v", "-2*zeta*v - alpha*x - gamma*x^3 + F*cos(Omega*t)"),
        ],
        params,
        FrequencyKind::Parameter(3),
    )
}
