//! Layer 1, the spectral side of the method: which harmonics each state keeps
//! ([`selection`]), where their coefficients live and how many time samples the collocation
//! uses ([`basis`]), the transforms between coefficients and samples ([`collocation`]), and a
//! solution as a truncated Fourier series ([`orbit`]). Knows nothing of systems or Newton.

pub mod basis;
pub mod collocation;
pub mod orbit;
pub mod selection;
pub mod tail;
