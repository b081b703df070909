//! Layer 3, the time domain: integration of any system ([`simulate`]), first guesses from a
//! simulation ([`warmstart`]), measures of one period ([`measure`]), independent references by
//! shooting and monodromy matrices ([`shooting`]), the
//! monodromy of the linearisation about an HB orbit ([`orbit_monodromy`]), and harmonic balance checked against a
//! simulation ([`validation`]). Uses the model and the spectral basis, never the HB solvers.

pub mod half_wave;
mod integrator_error;
pub mod measure;
pub mod orbit_monodromy;
pub mod period;
pub mod shooting;
pub mod simulate;
pub mod switched;
pub mod validation;
pub mod warmstart;
