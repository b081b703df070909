//! The library behind the `hb` command: reading and checking TOML system specs ([`load`]),
//! which builds user-defined systems as [`hb_systems::equations::EquationSystem`], the figures
//! ([`plot`]), output names such as `amplitude(x)` ([`output_name`]), sizes in bytes ([`size`]) and the memory limit with its refusals ([`memory`]).
//! The binary (src/main.rs) holds the commands; everything here is reachable from the fuzz
//! targets and the tests.

#![warn(missing_docs)]

pub mod assignment;
pub mod error;
pub mod harmonic_count;
pub mod load;
pub mod memory;
pub mod number;
pub mod output_name;
pub mod plot;
pub mod size;
pub mod source;
pub mod spec;
