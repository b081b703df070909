//! `hb simulate`, `validate` and `target` until their issues land: the spec
//! (including the command's own section and flags) is checked completely, then the command
//! reports that it is not available yet and exits 2.

use std::path::Path;

use crate::cli::GlobalArgs;
use crate::commands::warn;
use crate::error::CliError;
use crate::load::{load, Overrides, Purpose};
use crate::output::{OutFormat, PlotFormat};

/// Checks the spec for `purpose`, then reports the command as not available.
pub fn run(spec: &Path, g: &GlobalArgs, o: Overrides, purpose: Purpose) -> Result<(), CliError> {
    if let Some(p) = &g.out {
        OutFormat::of(p)?;
    }
    if let Some(p) = &g.plot {
        PlotFormat::of(p)?;
    }
    let loaded = load(spec, &o, purpose)?;
    warn(&loaded.warnings);
    let (command, issue) = match purpose {
        // Not routed here: `hb solve` and `hb continue` have their own commands.
        Purpose::Continue => ("continue", 0),
        Purpose::Simulate => ("simulate", 5),
        Purpose::Validate => ("validate", 5),
        Purpose::Target => ("target", 6),
        Purpose::Solve => ("solve", 0),
    };
    Err(CliError::NotYetAvailable { command, issue })
}
