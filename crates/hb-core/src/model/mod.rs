//! Layer 2, the model: what a system is ([`info::SystemInfo`]), its equations
//! ([`dynamics::Dynamics`]) and the capabilities it may add ([`output::Outputs`],
//! [`simulation::SimulationExtras`]), plus the generic output functionals of a periodic
//! solution ([`output::Output`]) and the shared systems with known answers that tests use
//! ([`test_models`]).
//!
//! # The design: a small core, a description given once, capabilities found through the object
//!
//! [`Dynamics`](dynamics::Dynamics) has three required methods, `info`, `rhs` and `jacobian`,
//! one structural default, `jacobian_pattern` (dense), and two batched defaults,
//! `rhs_samples` and `jacobian_samples` (all collocation samples in one call, a
//! [`SampleBatch`](batch::SampleBatch); by default one per-sample call each). Everything a system *is* but does
//! not compute is one [`SystemInfo`](info::SystemInfo), built once and returned by reference:
//! name, state names, parameters with defaults and descriptions, how `omega` is fixed, and the
//! discretisation hints (harmonic selection per state, polynomial degree) that choose the
//! default basis. A unit-struct builtin keeps its description in a `static`
//! [`LazyLock`](std::sync::LazyLock):
//!
//! ```
//! use std::sync::LazyLock;
//! use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter, SystemInfo};
//!
//! /// x' = -a x + cos(Omega t).
//! struct Relax;
//!
//! static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
//!     SystemInfo::new(
//!         "relax",
//!         ["x"],
//!         vec![Parameter::new("a", 1.0, "decay rate"), Parameter::new("Omega", 1.0, "forcing")],
//!         FrequencyKind::Parameter(1),
//!     )
//!     .with_polynomial_degree(Some(1))
//! });
//!
//! impl Dynamics for Relax {
//!     fn info(&self) -> &SystemInfo {
//!         &INFO
//!     }
//!     fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
//!         out[0] = -p[0] * x[0] + (p[1] * t).cos();
//!     }
//!     fn jacobian(&self, _t: f64, _x: &[f64], p: &[f64], v: &mut [f64]) {
//!         v[0] = -p[0];
//!     }
//!     fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
//!         vec![JacobianEntry::constant(0, 0)]
//!     }
//! }
//!
//! let sol = hb_core::HbProblem::new(&Relax, 3)?.solve(None)?;
//! // x = (cos t + sin t) / 2 at a = Omega = 1.
//! assert!((sol.orbit.harmonic(0, 1).unwrap().0 - 0.5).abs() < 1e-12);
//! # Ok::<(), hb_core::HbError>(())
//! ```
//!
//! The optional capabilities are separate traits, the way argmin splits `CostFunction`,
//! `Gradient` and `Jacobian`; because the CLI's equation-defined systems are only known at
//! run time as `&dyn Dynamics`, a capability is discovered through the object by an accessor
//! that defaults to `None`:
//!
//! | capability | trait | accessor | used by |
//! | --- | --- | --- | --- |
//! | named outputs of a periodic solution (`v_net`) | [`output::Outputs`] | `Dynamics::outputs` | solutions, targets, branch tables |
//! | auxiliary quantities and outputs of a simulated period | [`simulation::SimulationExtras`] | `Dynamics::simulation` | `simulate`, validation, warm starts |
//!
//! A system that has one implements the trait and returns `Some(self)`. The helpers
//! [`output::names`], [`simulation::auxiliary_names`] and [`simulation::output_names`] give
//! the (possibly empty) name lists without matching on the option. There is no parameter
//! derivative `df/dp`: continuation and the inverse problems difference the whole
//! harmonic-balance residual.
//!
//! # The second-order (mechanical) form
//!
//! `M q'' + D q' + K q + f_nl(q, q', t, p) = f_ex(t, p)` with the harmonics of `q` the only
//! unknowns is the second core trait, [`mechanical::Mechanical`], beside `Dynamics` (not a
//! variant of it); [`first_order::FirstOrder`] is its first-order view and
//! `balance::mechanical::MechanicalBalance` its residual. It reuses every other piece of this
//! layer and the layers below, as designed:
//!
//! - its description is the same [`SystemInfo`](info::SystemInfo) (states are the
//!   coordinates `q`; parameters, frequency rule and hints mean the same);
//! - `f_nl` has two exact Jacobians, by `q` and by `q'`, each with a pattern of the same
//!   [`JacobianEntry`](dynamics::JacobianEntry) type;
//! - the capabilities [`output::Outputs`] and [`simulation::SimulationExtras`] read an
//!   [`Orbit`](crate::Orbit) or simulated samples and do not care which form produced them,
//!   so `Mechanical` gets the same two accessors;
//! - in time (layer 3, `time/`) a mechanical system is integrated through its first-order view
//!   `x = (q, q')`, a small adapter that implements `Dynamics`; simulation, shooting, warm
//!   starts and validation then serve both forms unchanged.
//!
//! In the balance (layer 3, `balance/`), the spectral machinery is already form-free: the
//! collocation `E`/`P` (`spectral::collocation`) and the block assembly from a pattern
//! (`balance::jacobian::JacobianLayout`, which turns any list of `JacobianEntry` into full or
//! diagonal blocks from the DFT of sampled entries) take no `Dynamics`. What is first-order in
//! `balance::residual::Balance` is only (a) the sampled inputs, `x = E X` there and `q = E Q`,
//! `q' = omega E D Q` for the mechanical form, (b) the pointwise call (`rhs` versus `f_nl`) and
//! (c) the linear part, `omega D` versus `-omega^2 M D^2 + omega D_damp D + K` (block diagonal
//! per harmonic, no transform). The `q'`-blocks of `df_nl/dq'` are the same
//! `-P diag(g) E` blocks multiplied on the right by `omega D`, which is a column scaling and
//! swap within each harmonic pair. So the mechanical balance is a second small residual type
//! beside `Balance` that calls the same collocation and `JacobianLayout`, not a copy of them.

pub mod batch;
pub mod dynamics;
pub mod first_order;
pub mod info;
pub mod mechanical;
pub mod output;
pub mod simulation;
pub mod switched;
pub mod test_models;
