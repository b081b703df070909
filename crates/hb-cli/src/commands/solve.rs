//! `hb solve SPEC`: one periodic solution, as a table or JSON, optionally written to a file.

use std::path::Path;

use hb_core::{hill_stability, HbProblem, HbSolution, Stability};

use crate::cli::GlobalArgs;
use crate::commands::{overrides, warn};
use crate::error::CliError;
use crate::load::{load, Purpose};
use crate::output::report::SolveReport;
use crate::output::{csv, json, plots, print_stdout, table, write_file, OutFormat, PlotFormat};

/// Runs `hb solve`. Not converging prints and writes what was computed, then returns
/// [`CliError::NotConverged`] (exit 1).
pub fn run(spec: &Path, g: &GlobalArgs) -> Result<(), CliError> {
    let out = match &g.out {
        Some(p) => Some((p, OutFormat::of(p)?)),
        None => None,
    };
    if let Some(p) = &g.plot {
        PlotFormat::of(p)?;
    }
    let loaded = load(spec, &overrides(g), Purpose::Solve)?;
    warn(&loaded.warnings);
    let problem = loaded.problem()?;
    let autonomous = problem.is_autonomous();
    if autonomous && loaded.guess.is_some() && loaded.frequency_guess.is_none() {
        warn(&[format!(
            "{}: system `{}` is autonomous: a `[solve] guess` is used only together with a \
             `[frequency] guess`; starting from a time integration instead",
            loaded.source.name,
            loaded.system.name()
        )]);
    }
    let solution = problem
        .solve(loaded.guess.as_deref())
        .map_err(|e| loaded.core_error(e))?;
    // The stability of an iterate that is not a solution means nothing.
    let stability = if solution.converged() {
        stability_of(&problem, &solution)
    } else {
        None
    };
    let report = SolveReport::new(
        loaded.system.name(),
        &solution,
        autonomous,
        stability.as_ref(),
    );

    let text = if g.json {
        json::solve(&report)?
    } else {
        table::solve(&report)
    };
    print_stdout(&text)?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => json::solve(&report)?,
            OutFormat::Csv => csv::solve(&report),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        let figures = plots::solve_figures(&solution.orbit, &solution.state_names);
        plots::render(&figures, (1, 2), path, (1400, 600))?;
    }
    if !report.converged {
        return Err(CliError::NotConverged {
            iterations: report.iterations,
            residual_norm: report.residual_norm,
            reason: report.stop_reason,
        });
    }
    Ok(())
}

/// Hill stability of `solution`; a failure is a warning on stderr and `None`, not an error.
pub fn stability_of(problem: &HbProblem<'_>, solution: &HbSolution) -> Option<Stability> {
    match hill_stability(problem.system(), &solution.orbit, &solution.parameters) {
        Ok(s) => Some(s),
        Err(e) => {
            warn(&[format!("the stability could not be computed: {e}")]);
            None
        }
    }
}
