//! The subcommands: [`solve`], [`branch`] (`hb continue`), [`simulate`], [`validate`],
//! [`target`], [`sweep`], [`modes`], [`merge`], [`systems`], and for shells and editors [`completions`]
//! and [`schema`].

pub mod branch;
pub mod completions;
pub mod merge;
pub mod modes;
pub mod outputs;
pub mod schema;
pub mod simulate;
pub mod solve;
pub mod sweep;
pub mod switch;
pub mod systems;
pub mod target;
pub mod track;
pub mod validate;
pub mod warnings;

use std::path::PathBuf;

use crate::cli::{Cli, Command, GlobalArgs};
use crate::interrupt::Ended;
use crate::output::report::SolveReport;
use crate::output::{OutFormat, PlotFormat};
use hb_cli::error::CliError;
use hb_cli::load::{Loaded, Overrides};

/// Runs the parsed command line.
pub fn run(cli: &Cli) -> Result<(), Ended> {
    // The outputs are claimed (checked, locked, links resolved) and held until the command
    // ends: see [`outputs`]. The commands then read the claimed flags.
    let mut claimed_flags = cli.command.global().cloned();
    let _claimed = match claimed_flags.as_mut() {
        Some(g) => Some(outputs::claim(g, &cli.command.inputs())?),
        None => None,
    };
    let flags = |own: &'_ GlobalArgs| -> GlobalArgs {
        claimed_flags.clone().unwrap_or_else(|| own.clone())
    };
    let failed = |r: Result<(), CliError>| r.map_err(Ended::Failed);
    match &cli.command {
        Command::Solve(a) => failed(solve::run(&a.spec, &flags(&a.global))),
        Command::Continue(a) => branch::run(a, &flags(&a.global)),
        Command::Validate(a) => failed(validate::run(a, &flags(&a.global))),
        Command::Simulate(a) => failed(simulate::run(a, &flags(&a.global))),
        Command::Target(a) => failed(target::run(a, &flags(&a.global))),
        Command::Sweep(a) => sweep::run(a, &flags(&a.global)),
        Command::Modes(a) => modes::run(&a.spec, &flags(&a.global)),
        Command::Merge(a) => failed(merge::run(a, &flags(&a.global))),
        Command::Systems(a) => failed(systems::run(a)),
        Command::Completions(a) => failed(completions::run(a.shell)),
        Command::Schema => failed(schema::run()),
    }
}

/// The overrides every spec command takes from the global flags.
pub fn overrides(g: &GlobalArgs) -> Overrides {
    Overrides {
        set: g.set.clone(),
        harmonics: g.harmonics,
        force: g.force,
        ..Overrides::default()
    }
}

/// The `--set` and `--harmonics` flags as text, for the fingerprints of a branch's journal
/// and a map's first line ([`crate::journal::fingerprint`]).
pub fn flags_text(g: &GlobalArgs) -> String {
    // `Some(7)` as before `auto` existed, so that older journals and maps still match.
    let h = g.harmonics.map(|h| h.to_string());
    let mut t = format!(
        "harmonics={}",
        h.map_or("None".into(), |h| format!("Some({h})"))
    );
    for a in &g.set {
        t.push_str(&format!(";{}={:e}", a.name, a.value));
    }
    t
}

/// Prints warnings to stderr, one `warning: ...` line each.
pub fn warn(warnings: &[String]) {
    for w in warnings {
        crate::stderr::line(&format!("warning: {w}"));
    }
}

/// Checks the extensions of `--out` and `--plot` before any computation (a usage error);
/// the `--out` file with its format.
pub fn check_files(g: &GlobalArgs) -> Result<Option<(&PathBuf, OutFormat)>, CliError> {
    let out = match &g.out {
        Some(p) => Some((p, OutFormat::of(p)?)),
        None => None,
    };
    if let Some(p) = &g.plot {
        PlotFormat::of(p)?;
    }
    Ok(out)
}

/// The error of an HB solve that did not converge.
pub fn not_converged(report: &SolveReport) -> CliError {
    CliError::NotConverged {
        iterations: report.iterations,
        residual_norm: report.residual_norm,
        reason: report.stop_reason,
    }
}

/// Warns that an autonomous system's `[solve] guess` is unused without a `[frequency] guess`.
pub fn warn_unused_guess(loaded: &Loaded, autonomous: bool) {
    if autonomous && loaded.guess.is_some() && loaded.frequency_guess.is_none() {
        warn(&[format!(
            "{}: system `{}` is autonomous: a `[solve] guess` is used only together with a \
             `[frequency] guess`; starting from a time integration instead",
            loaded.source.name,
            loaded.system.info().name()
        )]);
    }
}
