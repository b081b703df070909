//! # hb-core: harmonic balance for periodic steady states
//!
//! A periodic system `x' = f(x, t, p)` implements [`Dynamics`]. [`HbProblem`] holds it with
//! its parameters and a [`SpectralBasis`] (harmonics `k <= H` per state, FFT sample count).
//! The residual of the Galerkin projection `R(X) = omega D X - P f(E X, t)` is evaluated by
//! FFT collocation ([`Balance`]), its exact Jacobian is assembled block by block into a sparse
//! pattern ([`balance::jacobian`]), and damped [`Newton`] solves `R(X) = 0` with dense or sparse LU.
//! [`simulate()`] integrates any system in time for validation.
//!
//! The modules are the method's layers; each imports only from the layers below it:
//!
//! | layer | modules | holds |
//! | --- | --- | --- |
//! | 0 | [`error`] | [`HbError`], self-contained |
//! | 1 | [`spectral`], [`solver`] | the basis, collocation and orbits; patterns, LU and Newton (no harmonics) |
//! | 2 | [`model`] | [`SystemInfo`], the [`Dynamics`] trait, its capabilities ([`Outputs`], [`SimulationExtras`]) and output functionals |
//! | 3 | [`balance`], [`time`] | the AFT residual and exact Jacobian; simulation, shooting, measures |
//! | 4 | [`problem`] | [`HbProblem`], its Newton systems (forced, autonomous, bordered, extended), solving |
//! | 5 | [`branch`] | continuation, Hill stability, sweeps, inverse problems |
//! | 6 | [`resources`], [`check`] | memory estimates before building; the conformance harness |
//!
//! See docs/method.md and docs/architecture.md in the repository for the mathematics in the
//! notation of the code and for where each concept lives.
#![warn(missing_docs)]

pub mod balance;
pub mod branch;
pub mod check;
pub mod error;
pub mod model;
pub mod problem;
pub mod resources;
pub mod solver;
pub mod spectral;
pub mod time;

pub use balance::mechanical::MechanicalBalance;
pub use balance::residual::Balance;
pub use branch::continuation::{
    continuation, continuation_from, continuation_resolved, resume_continuation, Branch, BranchEnd,
    BranchPoint, ContinuationOptions, Event, EventKind, OnPoint,
};
pub use branch::floquet::{floquet_stability, Floquet, StabilityMethod};
pub use branch::stability::{hill_stability, Hill, Stability};
pub use branch::target::TargetSolution;
pub use error::{HbError, Stage};
pub use model::batch::{SampleBatch, SampleScratch, Samples};
pub use model::dynamics::{Dynamics, JacobianEntry};
pub use model::first_order::{balanced_info, FirstOrder};
pub use model::info::{FrequencyKind, Hints, Parameter, SystemInfo};
pub use model::mechanical::{
    ForcePattern, MatrixPatterns, Mechanical, MemoryEntry, Motion, PointScratch,
};
pub use model::output::{Output, Outputs};
pub use model::simulation::SimulationExtras;
pub use model::switched::Switched;
pub use model::test_models;
pub use problem::forced::ForcedBalance;
pub use problem::solution::{Fallback, FallbackMethod, HbSolution};
pub use problem::HbProblem;
pub use resources::{MemoryEstimate, Workload};
pub use solver::condensed::Condense;
pub use solver::linear::LinearSolverKind;
pub use solver::newton::{
    Newton, NewtonOptions, NewtonReport, NewtonSystem, StepOutcome, StepReport, StopReason,
};
pub use solver::pattern::SparsityPattern;
pub use spectral::basis::{Coefficient, SpectralBasis, StateBasis};
pub use spectral::orbit::Orbit;
pub use spectral::selection::HarmonicSelection;
pub use time::simulate::{simulate, SimulationOptions, Trajectory};
