//! Layer 5, what is done with solutions: following them through a parameter
//! ([`continuation`]), judging their stability by Hill's method ([`stability`]), maps over
//! parameter grids ([`sweep`]) and inverse problems ([`target`]).

pub mod closest;
pub mod continuation;
pub mod hopf;
pub mod modes;
pub mod stability;
pub mod sweep;
pub mod switch;
pub mod target;
pub mod track;
