//! `hb`: harmonic balance from TOML system specs. See docs/cli.md (commands, JSON keys, exit
//! codes), docs/spec.md (every spec key) and `hb --help`.

mod cli;
mod commands;
mod interrupt;
mod journal;
mod output;
mod progress;
mod stderr;
mod timed;

use std::process::ExitCode;

use clap::Parser;

use crate::interrupt::Ended;

fn main() -> ExitCode {
    // clap prints help/version (exit 0) and usage errors (exit 2) itself.
    let cli = cli::Cli::parse();
    match commands::run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Ended::Failed(e)) => {
            stderr::line(&format!("error: {e}"));
            ExitCode::from(e.exit_code())
        }
        Err(Ended::Interrupted(how)) => {
            stderr::line(&format!(
                "interrupted by {}: {how}",
                interrupt::signal_name()
            ));
            ExitCode::from(interrupt::exit_code())
        }
    }
}
