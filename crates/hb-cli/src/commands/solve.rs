//! `hb solve SPEC`: one periodic solution, as a table or JSON, optionally written to a file.

use std::path::Path;

use hb_core::{floquet_stability, HbProblem, HbSolution, Stability};

use crate::cli::GlobalArgs;
use crate::commands::{check_files, not_converged, overrides, warn, warn_unused_guess, warnings};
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
    let solved = solve_problem(&loaded, &problem)?;
    let report = &solved.report;

    let text = if g.json {
        json::solve(report)?
    } else {
        table::solve(report)
    };
    print_stdout(&text)?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => json::solve(report)?,
            OutFormat::Csv => csv::solve(report),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        plots::render_solution(loaded.system.info().name(), &solved.solution, path)?;
    }
    if !report.converged {
        return Err(not_converged(report));
    }
    Ok(())
}

/// A solve of a spec: the solution (at the spec's `H`, or raised from it by `auto`) and its
/// report.
pub struct Solved {
    /// The solution.
    pub solution: HbSolution,
    /// Its report, with its stability (when converged) and warnings.
    pub report: SolveReport,
}

/// Solves `problem` (of `loaded`) from the spec's guess, raising `H` when the spec asks for
/// `auto`: the solution and its report with the stability of a converged solution and every
/// warning (the computed ones are printed to stderr here).
pub fn solve_problem(loaded: &Loaded, problem: &HbProblem<'_>) -> Result<Solved, CliError> {
    let guess = loaded.guess.as_deref();
    let (problem, solution, auto) = match &loaded.resolution {
        Some(resolution) => {
            let r = problem
                .solve_resolved(guess, resolution, |_| Vec::new())
                .map_err(|e| loaded.core_error(e))?;
            (r.problem, r.solution, true)
        }
        None => {
            let s = problem.solve(guess).map_err(|e| loaded.core_error(e))?;
            (problem.clone(), s, false)
        }
    };
    // The stability of an iterate that is not a solution means nothing.
    let stability = if solution.converged() && loaded.solve_stability {
        stability_of(&problem, &solution)
    } else {
        None
    };
    let mut report = SolveReport::new(
        loaded.system.info(),
        &solution,
        problem.is_autonomous(),
        stability.as_ref(),
    );
    let computed = warnings::of_solution(loaded, &solution, auto, stability.as_ref());
    report.warnings = warnings::report(loaded, computed);
    Ok(Solved { solution, report })
}

/// Hill stability of `solution`; a failure is a warning on stderr and `None`, not an error.
pub fn stability_of(problem: &HbProblem<'_>, solution: &HbSolution) -> Option<Stability> {
    match floquet_stability(problem.system(), &solution.orbit, &solution.parameters) {
        Ok(s) => Some(s),
        Err(e) => {
            warn(&[format!("the stability could not be computed: {e}")]);
            None
        }
    }
}
