//! `hb target SPEC`: the inverse problem of `[target]` (or `--free/--output/--value`): free
//! `k` parameters and solve for the periodic orbit whose `k` outputs have the wanted values,
//! by Newton on the HB equations bordered with the goals
//! ([`hb_core::HbProblem::solve_target`]). When a single goal is out of reach, the free
//! parameter is followed by continuation across a range and the closest reachable value is
//! reported ([`hb_core::HbProblem::closest_reachable`]).

use hb_core::branch::closest::Closest;
use hb_core::{FrequencyKind, HbError, HbProblem, Output, TargetSolution};

use crate::cli::{GlobalArgs, TargetArgs};
use crate::commands::solve::stability_of;
use crate::commands::{check_files, not_converged, overrides, warn, warnings};
use crate::output::report::SolveReport;
use crate::output::target::{self, ClosestReport, TargetReport};
use crate::output::{plots, print_stdout, write_file, OutFormat};
use hb_cli::error::CliError;
use hb_cli::load::{load, Overrides, Purpose, Target};

/// Runs `hb target`. A goal not met prints and writes the last iterate (with the closest
/// reachable value for a single goal), then exits 1.
pub fn run(a: &TargetArgs, g: &GlobalArgs) -> Result<(), CliError> {
    let out = check_files(g)?;
    let o = Overrides {
        free: a.free.clone(),
        output: a.output.clone(),
        value: a.value.clone(),
        ..overrides(g)
    };
    let loaded = load(&a.spec, &o, Purpose::Target)?;
    warn(&loaded.warnings);
    let Some(t) = loaded.target.clone() else {
        // The loader requires a complete target for `hb target`.
        return Err(CliError::Usage(format!(
            "{}: `hb target` needs [target] free, output and value",
            loaded.source.name
        )));
    };
    let core = |e| loaded.core_error(e);
    let mut problem = loaded.problem()?;
    for ((i, _), v) in t.free.iter().zip(&t.guess) {
        problem = problem.with_parameter_index(*i, *v).map_err(core)?;
    }
    let free: Vec<usize> = t.free.iter().map(|(i, _)| *i).collect();
    let goals: Vec<(Output, f64)> = t
        .output
        .iter()
        .map(|(o, _)| o.clone())
        .zip(t.value.iter().copied())
        .collect();
    let guess = loaded.guess.as_deref();
    let (problem, found, resolved) = match &loaded.resolution {
        None => {
            let found = problem.solve_target(&free, &goals, guess);
            (problem, found, None)
        }
        Some(resolution) => {
            let r = problem.resolve_with(
                resolution,
                |p, previous: Option<&TargetSolution>| match previous {
                    None => p.solve_target(&free, &goals, guess),
                    // The raised problem starts where the last one ended.
                    Some(t) => {
                        let mut q = p.clone();
                        for &(i, v) in &t.free {
                            q = q.with_parameter_index(i, v)?;
                        }
                        let start = t.solution.orbit.coefficients_on(q.basis());
                        q.solve_target(&free, &goals, Some(&start))
                    }
                },
                |t| &t.solution,
                |t| t.free.iter().map(|&(_, v)| v).collect(),
            );
            match r {
                Ok(r) => (r.problem.clone(), Ok(r.solution.clone()), Some(r)),
                Err(e) => (problem, Err(e), None),
            }
        }
    };
    let found = found.map_err(|e| match e {
        // The forward solve at the starting parameters failed: a numerical failure.
        HbError::NoConvergence { .. } => CliError::Numerical(e),
        other => core(other),
    })?;
    // A single goal Newton did not reach: follow the branch; the goal may be reached along
    // it (then that is the answer), else the closest value is reported.
    let (found, closest, along) = if found.converged() || t.free.len() != 1 {
        (found, None, None)
    } else {
        match closest(&problem, &t) {
            Some((c, Some(reached))) => {
                let start = t
                    .free
                    .first()
                    .and_then(|(i, _)| problem.parameters().get(*i))
                    .copied()
                    .unwrap_or(f64::NAN);
                let note = format!(
                    "Newton did not reach {} = {} from the starting value {} = {}; the goal \
                     was reached by following {} along the branch, at {} = {}",
                    c.output, c.goal, c.free, start, c.free, c.free, c.parameter
                );
                (reached, None, Some(note))
            }
            Some((c, None)) => (found, Some(c), None),
            None => (found, None, None),
        }
    };
    let converged = found.converged();
    let stability = if converged && loaded.solve_stability {
        stability_of(&problem, &found.solution)
    } else {
        None
    };
    let report = TargetReport {
        solve: SolveReport::new(
            loaded.system.info(),
            &found.solution,
            problem.is_autonomous(),
            stability.as_ref(),
        ),
        free: t
            .free
            .iter()
            .zip(&found.free)
            .map(|((_, name), &(_, v))| (name.clone(), v))
            .collect(),
        goals: t
            .output
            .iter()
            .zip(&found.goals)
            .map(|((_, name), (_, goal, reached))| (name.clone(), *goal, *reached))
            .collect(),
        closest,
    };
    let mut report = report;
    let mut computed = warnings::of_solution(
        &loaded,
        &found.solution,
        resolved.is_some(),
        stability.as_ref(),
    );
    computed.extend(along);
    report.solve.warnings = warnings::report(&loaded, computed);

    let text = if g.json {
        target::json(&report)?
    } else {
        target::table(&report)
    };
    print_stdout(&text)?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => target::json(&report)?,
            OutFormat::Csv => target::csv(&report),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        plots::render_solution(loaded.system.info().name(), &found.solution, path)?;
    }
    if converged {
        return Ok(());
    }
    match &report.closest {
        Some(c) => Err(CliError::Numerical(HbError::no_convergence(
            hb_core::Stage::newton("the inverse problem", report.solve.iterations),
            c.sentence(),
        ))),
        None => Err(not_converged(&report.solve)),
    }
}

/// The range searched for the closest reachable value: `[target] range`, else
/// `guess -+ 10 (1 + |guess|)` around the starting value, kept positive for the base
/// frequency.
pub fn search_range(problem: &HbProblem<'_>, t: &Target) -> Option<(f64, f64)> {
    if let Some(r) = t.range {
        return Some(r);
    }
    let (index, _) = t.free.first()?;
    let start = problem.parameters().get(*index).copied()?;
    let half = 10.0 * (1.0 + start.abs());
    let (mut lo, hi) = (start - half, start + half);
    let is_frequency = matches!(problem.system().info().frequency(), FrequencyKind::Parameter(i)
        if i == *index);
    if is_frequency {
        // omega must stay positive: go down to a hundredth of the start.
        lo = lo.max(start / 100.0);
    }
    Some((lo, hi))
}

/// Follows the single free parameter across the search range and reports where its goal
/// comes closest, with the inverse problem's solution when the goal is crossed along the
/// branch; a failure of that search is a warning and `None`.
///
/// The branch starts where the forward problem is known to be solvable, at the starting
/// value, and is followed from there to each end of the range (a start inside the range) or
/// across it (a start outside); the two halves are merged.
fn closest(problem: &HbProblem<'_>, t: &Target) -> Option<(ClosestReport, Option<TargetSolution>)> {
    let ((index, free), (out, output), goal) =
        (t.free.first()?, t.output.first()?, *t.value.first()?);
    let range = search_range(problem, t)?;
    let start = problem.parameters().get(*index).copied()?;
    let legs: Vec<(f64, f64)> = if start > range.0 && start < range.1 {
        vec![(start, range.1), (start, range.0)]
    } else {
        vec![range]
    };
    let mut best: Option<Closest> = None;
    let mut errors = Vec::new();
    for leg in legs {
        match problem.closest_reachable(*index, out, goal, leg) {
            Ok(c) => {
                best = Some(match best {
                    None => c,
                    // A leg that reached the goal wins.
                    Some(b) if b.reached.is_some() => b,
                    Some(b) => {
                        let seen = (b.seen.0.min(c.seen.0), b.seen.1.max(c.seen.1));
                        let nearer = if c.reached.is_some()
                            || (c.value - goal).abs() < (b.value - goal).abs()
                        {
                            c
                        } else {
                            b
                        };
                        Closest { seen, ..nearer }
                    }
                })
            }
            Err(e) => errors.push(e.to_string()),
        }
    }
    match best {
        Some(c) => Some((
            ClosestReport {
                free: free.clone(),
                output: output.clone(),
                goal,
                range,
                parameter: c.parameter,
                value: c.value,
                seen: c.seen,
            },
            c.reached,
        )),
        None => {
            warn(&[format!(
                "the goal {output} = {goal} was not reached, and no closest value was found \
                 along {free} in [{}, {}]: {}",
                range.0,
                range.1,
                errors.join("; ")
            )]);
            None
        }
    }
}
