//! Layer 1, the numerical solvers: a fixed sparsity pattern ([`pattern`]), dense or sparse LU on
//! it ([`linear`]) with the sparse analysis shared while the pattern is unchanged
//! ([`analysis`]), condensation by a Schur complement ([`condensed`]), damped Newton on any
//! square system ([`newton`]), null vectors by inverse iteration ([`null_vector`]), the LU
//! of small dense matrices ([`small_lu`]) and a branch-free finiteness test ([`finite`]). Knows nothing of
//! harmonics.

pub mod analysis;
pub mod condensed;
pub mod finite;
pub mod linear;
pub mod newton;
pub mod null_vector;
pub mod pattern;
pub mod small_lu;
