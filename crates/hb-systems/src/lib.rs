//! # hb-systems: concrete periodic systems for hb
//!
//! Each system implements [`hb_core::Dynamics`] with an exact Jacobian and ships the reference
//! data its tests use (with the source cited).
//!
//! | name | system | states |
//! | --- | --- | --- |
//! | `sleigh` | [`Sleigh`]: dissipative Chaplygin sleigh with a rotor | `u`, `w` |
//! | `duffing` | [`Duffing`]: forced Duffing oscillator | `x`, `v` |
//! | `van_der_pol` | [`VanDerPol`]: self-excited Van der Pol oscillator | `x`, `v` |
//! | `duffing_chain` | [`DuffingChain`]: `N` coupled Duffing oscillators (default `N = 10`) | `x0`, `v0`, `x1`, ... |
//!
//! Beside the builtins, [`EquationSystem`] ([`equations`]) is a system written as equation
//! strings (`x' = v`, `v' = -x - gamma*x^3 + ...`), parsed and differentiated symbolically
//! once: what a spec's `[system] states = [...]`, `equations = {...}` builds.
//!
//! ```
//! use hb_core::HbProblem;
//! use hb_systems::Sleigh;
//!
//! // The paper's one-harmonic balance (u even, w odd, H = 2) at A = 2, Omega = 1.
//! let sol = HbProblem::new(&Sleigh, 2)?.solve(None)?;
//! assert!(sol.converged());
//! assert!((sol.orbit.mean(0) - 0.6341).abs() < 5e-5);
//! # Ok::<(), hb_core::HbError>(())
//! ```
#![warn(missing_docs)]

pub mod chain;
pub mod duffing;
pub mod equations;
pub mod mechanical;
pub mod registry;
pub mod sleigh;
pub mod van_der_pol;

pub use chain::DuffingChain;
pub use duffing::Duffing;
pub use equations::EquationSystem;
pub use mechanical::MechanicalSystem;
pub use registry::{builtin, duffing_chain, BUILTINS};
pub use sleigh::Sleigh;
pub use van_der_pol::VanDerPol;
