//! Layer 2, the model: the [`dynamics::Dynamics`] trait a system implements, and the named
//! output functionals computed from its periodic solutions ([`output`]).

pub mod dynamics;
pub mod output;
