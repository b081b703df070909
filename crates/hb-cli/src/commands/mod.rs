//! The subcommands: [`solve`], [`branch`] (`hb continue`) and [`systems`] work; the others
//! check their spec completely and then report that they are not available yet ([`pending`]).

pub mod branch;
pub mod pending;
pub mod solve;
pub mod systems;

use crate::cli::{Cli, Command, GlobalArgs};
use crate::error::CliError;
use crate::load::{Overrides, Purpose};

/// Runs the parsed command line.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    let g = &cli.global;
    match &cli.command {
        Command::Solve(a) => solve::run(&a.spec, g),
        Command::Continue(a) => branch::run(&a.spec, g),
        Command::Validate(a) => pending::run(&a.spec, g, overrides(g), Purpose::Validate),
        Command::Simulate(a) => {
            let o = Overrides {
                periods: a.periods,
                ..overrides(g)
            };
            pending::run(&a.spec, g, o, Purpose::Simulate)
        }
        Command::Target(a) => {
            let o = Overrides {
                free: a.free.clone(),
                output: a.output.clone(),
                value: a.value,
                ..overrides(g)
            };
            pending::run(&a.spec, g, o, Purpose::Target)
        }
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
