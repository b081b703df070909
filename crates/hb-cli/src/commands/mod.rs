//! The subcommands: [`solve`], [`branch`] (`hb continue`), [`simulate`], [`validate`],
//! [`target`], [`sweep`] and [`systems`].

pub mod branch;
pub mod simulate;
pub mod solve;
pub mod sweep;
pub mod systems;
pub mod target;
pub mod validate;

use crate::cli::{Cli, Command, GlobalArgs};
use crate::error::CliError;
use crate::load::Overrides;

/// Runs the parsed command line.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    let g = &cli.global;
    match &cli.command {
        Command::Solve(a) => solve::run(&a.spec, g),
        Command::Continue(a) => branch::run(&a.spec, g),
        Command::Validate(a) => validate::run(a, g),
        Command::Simulate(a) => simulate::run(a, g),
        Command::Target(a) => target::run(a, g),
        Command::Sweep(a) => sweep::run(a, g),
        Command::Systems => systems::run(g),
    }
}

/// The overrides every spec command takes from the global flags.
pub fn overrides(g: &GlobalArgs) -> Overrides {
    Overrides {
        set: g.set.clone(),
        harmonics: g.harmonics,
        ..Overrides::default()
    }
}

/// Prints the loader's warnings to stderr.
pub fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
