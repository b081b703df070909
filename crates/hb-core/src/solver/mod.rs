//! Layer 1, the numerical solvers: a fixed sparsity pattern ([`pattern`]), dense or sparse LU on
//! it ([`linear`]) and damped Newton on any square system ([`newton`]). Knows nothing of
//! harmonics.

pub mod linear;
pub mod newton;
pub mod pattern;
