//! Layer 3, the harmonic balance itself: the residual `R(X) = omega D X - P f(E X, t)` by
//! alternating frequency-time collocation ([`residual`]) and its exact block-sparse Jacobian
//! ([`jacobian`]).

pub mod form;
pub mod jacobian;
pub mod mechanical;
pub mod residual;
pub(crate) mod samples;
