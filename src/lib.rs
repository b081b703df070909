//! # hb: harmonic balance for periodic steady states of nonlinear ODEs
//!
//! A facade over [`hb_core`] (the method) and [`hb_systems`] (concrete systems), so that one
//! dependency brings both.
//!
//! ```
//! use hb::{HbProblem, systems::Sleigh};
//!
//! let sol = HbProblem::new(&Sleigh, 2)?.solve(None)?;
//! let (cos_w1, sin_w1) = sol.orbit.harmonic(1, 1).unwrap();
//! assert!((sin_w1 - 0.2069).abs() < 5e-5 && (cos_w1 + 0.7689).abs() < 5e-5);
//! # Ok::<(), hb::HbError>(())
//! ```
#![warn(missing_docs)]

pub use hb_core::*;
/// Concrete systems (the sleigh, Duffing, ...).
pub use hb_systems as systems;
