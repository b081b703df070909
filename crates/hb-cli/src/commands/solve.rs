//! `hb solve SPEC`: one periodic solution, as a table or JSON, optionally written to a file.

use std::path::Path;

use hb_core::{hill_stability, HbProblem, HbSolution, Stability};

use crate::cli::GlobalArgs;
use crate::commands::{check_files, not_converged, overrides, warn, warn_unused_guess};
use crate::output::report::SolveReport;
use crate::output::{csv, json, plots, print_stdout, table, write_file, OutFormat};
use hb_cli::error::CliError;
use hb_cli::load::{load, Loaded, Purpose};

/// Runs `hb solve`. Not converging prints and writes what was computed, then returns
/// [`CliError::NotConverged`] (exit 1).
pub fn run(spec: &Path, g: &GlobalArgs) -> Result<(), CliError> {
    let out = check_files(g)?;
    let loaded = load(spec, &overrides(g), Purpose::Solve)?;
    warn(&loaded.warnings);
    let problem = loaded.problem()?;
    let autonomous = problem.is_autonomous();
    warn_unused_guess(&loaded, autonomous);
    let (solution, report) = solve_problem(&loaded, &problem)?;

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
        plots::render_solution(loaded.system.info().name(), &solution, path)?;
    }
    if !report.converged {
        return Err(not_converged(&report));
    }
    Ok(())
}

/// Solves `problem` (of `loaded`) from the spec's guess: the solution, and its report with
/// the stability of a converged solution.
pub fn solve_problem(
    loaded: &Loaded,
    problem: &HbProblem<'_>,
) -> Result<(HbSolution, SolveReport), CliError> {
    let solution = problem
        .solve(loaded.guess.as_deref())
        .map_err(|e| loaded.core_error(e))?;
    // The stability of an iterate that is not a solution means nothing.
    let stability = if solution.converged() {
        stability_of(problem, &solution)
    } else {
        None
    };
    let report = SolveReport::new(
        loaded.system.info(),
        &solution,
        problem.is_autonomous(),
        stability.as_ref(),
    );
    Ok((solution, report))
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
