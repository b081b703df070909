//! Layer 5, what is done with solutions: following them through a parameter
//! ([`continuation`]), judging their stability ([`floquet`]: the orbit's monodromy
//! matrix for small systems, Hill's method ([`stability`]) for large ones), maps over
//! parameter grids ([`sweep`]) and inverse problems ([`target`]).

pub mod closest;
pub mod continuation;
pub mod floquet;
pub mod hopf;
pub mod modes;
pub mod stability;
pub mod sweep;
pub mod switch;
pub mod target;
pub mod track;
