//! `hb continue SPEC`: a branch of periodic solutions in the `[continuation]` parameter by
//! pseudo-arclength continuation, with Hill stability at every point and located events.
//!
//! The solution at `from` is solved first (from `[solve] guess`, or as `hb solve` would), so a
//! start that does not converge is reported like a failed solve (exit 1). Points are reported
//! as they arrive: a progress line on stderr when stderr is a terminal, and a CSV row written
//! and flushed per point with `--out FILE.csv`, so an interrupted run keeps its points; the
//! journal `FILE.journal` (see [`crate::journal`]) lets `--resume` go on from the last one.

use hb_cli::plot::{self, Figure};
use hb_core::{
    continuation_from, continuation_resolved, resume_continuation, BranchEnd, BranchPoint, Event,
    HbError,
};

use crate::cli::{ContinueArgs, GlobalArgs};
use crate::commands::{
    check_files, flags_text, overrides, switch, track, warn, warn_unused_guess, warnings,
};
use crate::interrupt::{self, Ended};
use crate::journal::{self, Journal};
use crate::output::branch::{self, BranchReport, EndReport, EventReport, PointReport};
use crate::output::stream::StreamFile;
use crate::output::{plots, print_stdout, write_file, OutFormat};
use crate::progress::Progress;
use hb_cli::error::CliError;
use hb_cli::load::{load, Purpose};

/// The progress line of point `index`.
fn progress_text(parameter: &str, index: usize, p: &PointReport) -> String {
    let stable = match p.stable() {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "",
    };
    format!(
        "point {index}, {parameter} = {:.6}, frequency = {:.6} {stable}",
        p.parameter, p.frequency
    )
}

/// Runs `hb continue`. A branch that stops early prints and writes what was computed, then
/// returns [`CliError::BranchStopped`] or [`CliError::Numerical`] (exit 1); Ctrl-C ends it
/// the same way with [`Ended::Interrupted`] (exit 130). With `--out FILE` the journal
/// `FILE.journal` records every point in full, and `--resume` goes on from it.
pub fn run(a: &ContinueArgs, g: &GlobalArgs) -> Result<(), Ended> {
    let out = check_files(g)?;
    if a.resume && out.is_none() {
        return Err(CliError::Usage(
            "--resume needs --out FILE: the output file of the run to resume (its journal is \
             FILE.journal)"
                .into(),
        )
        .into());
    }
    let loaded = load(&a.spec, &overrides(g), Purpose::Continue)?;
    warn(&loaded.warnings);
    if a.resume && !a.switch.is_empty() {
        return Err(CliError::Usage(
            "--switch cannot be combined with --resume: a switched branch starts from an \
             event of the spec's branch, which a journal does not keep; rerun it"
                .into(),
        )
        .into());
    }
    if a.resume && loaded.resolution.is_some() {
        return Err(CliError::Usage(
            "a branch with --harmonics auto (or `max = \"auto\"`) cannot be resumed: its H \
             was chosen at its first point; rerun it, or run with the fixed H it chose (its \
             output's `harmonics`)"
                .into(),
        )
        .into());
    }
    let file = loaded.source.name.as_str();
    let Some(mut c) = loaded.continuation.clone() else {
        return Err(CliError::Usage(format!(
            "{file}: the spec has no [continuation] section, which `hb continue` needs"
        ))
        .into());
    };
    let core = |e| CliError::from_core(file, e);
    let problem = loaded.problem()?;
    let index = c.parameter;
    let name = problem.parameter_name(index).map_err(core)?.to_string();
    let autonomous = problem.is_autonomous();
    warn_unused_guess(&loaded, autonomous);
    interrupt::catch();

    // `--switch K` shapes the branch too: its journal is not the spec branch's.
    let switch_text: String = a.switch.iter().map(|k| format!(";switch={k}")).collect();
    let fingerprint = journal::fingerprint(&loaded.source.text, &(flags_text(g) + &switch_text));
    let resumed = match out {
        Some((path, _)) if a.resume => {
            let r = Journal::resume(
                &journal::path_for(path),
                &fingerprint,
                &problem,
                index,
                (c.from, c.to),
            )?;
            if r.torn {
                warn(&[format!(
                    "{}: dropped a torn last record (the run was killed while writing it)",
                    journal::path_for(path).display()
                )]);
            }
            Some(r)
        }
        _ => None,
    };

    // The first point of a new branch, solved here (and only here: the branch starts from it)
    // so that a failed start reads like a failed solve.
    let (problem, first, mut journal, history) = match resumed {
        Some(r) => (problem, None, Some(r.journal), Some(r.branch)),
        None => {
            let start_problem = problem
                .clone()
                .with_parameter_index(index, c.from)
                .map_err(core)?;
            // With `--harmonics auto` the first point chooses H for the whole branch.
            let (start_problem, first) = match &loaded.resolution {
                Some(resolution) => {
                    let r = start_problem
                        .solve_resolved(loaded.guess.as_deref(), resolution, |_| Vec::new())
                        .map_err(|e| loaded.core_error(e))?;
                    (r.problem, r.solution)
                }
                None => {
                    let first = start_problem
                        .solve(loaded.guess.as_deref())
                        .map_err(|e| loaded.core_error(e))?;
                    (start_problem, first)
                }
            };
            if !first.converged() {
                warn(&[format!(
                    "{file}: no periodic solution found at the start of the branch, {} = {}",
                    name, c.from
                )]);
                return Err(CliError::NotConverged {
                    iterations: first.report.iterations,
                    residual_norm: first.report.residual_norm,
                    reason: first.report.reason.describe(),
                }
                .into());
            }
            // The branch's problem at the first point's H (the spec's, or auto's choice).
            let problem = start_problem;
            // `--switch K`: the branch from event K of this one instead.
            let (mut problem, mut first) = (problem, first);
            for &k in &a.switch {
                let (p, f, o) = switch::switched(&problem, &first, &c, k, file)?;
                (problem, first, c) = (p, f, o);
            }
            // `--track K`: the fold curve of event K in two parameters, not a branch.
            if let Some(k) = a.track {
                return track::run(&loaded, &problem, &first, &c, k, g, out).map_err(Into::into);
            }
            let problem = if autonomous {
                problem
                    .with_frequency_guess(first.orbit.omega())
                    .map_err(core)?
            } else {
                problem
            };
            let journal = match out {
                Some((path, _)) => Some(Journal::create(
                    &journal::path_for(path),
                    &fingerprint,
                    &name,
                )?),
                None => None,
            };
            (problem, Some(first), journal, None)
        }
    };

    let system = problem.system();
    let state_names = problem.balanced_info().state_names().to_vec();
    let output_names = hb_core::model::output::names(system).to_vec();
    // Only the JSON and the CSV show the states' extremes.
    let extremes = g.json || out.is_some();
    let mut points: Vec<PointReport> = history.as_ref().map_or_else(Vec::new, |h| {
        h.points
            .iter()
            .map(|bp| PointReport::new(&problem, bp, extremes))
            .collect()
    });
    let mut csv = match out {
        Some((path, OutFormat::Csv)) => {
            let mut start = branch::csv_header(&state_names, &output_names);
            for (i, p) in points.iter().enumerate() {
                start.push_str(&branch::csv_row(i, p));
            }
            Some(StreamFile::create(path, &start)?)
        }
        _ => None,
    };
    let mut write_error: Option<CliError> = None;
    // How far along `from -> to` the branch has got (the furthest point: a fold turns back).
    let progress = Progress::fraction(&format!(
        "{name} from {} to {}",
        hb_cli::number::exact(c.from),
        hb_cli::number::exact(c.to)
    ));
    let mut furthest = 0.0f64;
    let mut on_point = |bp: &BranchPoint, events: &[Event]| -> bool {
        let p = PointReport::new(&problem, bp, extremes);
        let i = points.len();
        furthest = furthest.max((p.parameter - c.from) / (c.to - c.from));
        progress.set_fraction(furthest, progress_text(&name, i, &p));
        // The journal first: a CSV row never exists without its journal record.
        let written = journal
            .as_mut()
            .map_or(Ok(()), |j| j.point(bp, events))
            .and_then(|()| {
                csv.as_mut()
                    .map_or(Ok(()), |s| s.append(&branch::csv_row(i, &p)))
            });
        points.push(p);
        if let Err(e) = written {
            write_error = Some(e);
            return false;
        }
        interrupt::finished_one();
        !interrupt::interrupted()
    };
    let was_ended = history.as_ref().is_some_and(|h| h.end.is_complete());
    let result = match (history, &first) {
        (Some(h), _) => resume_continuation(&problem, &c, h, &mut on_point),
        // `--harmonics auto`: H is raised along the branch where the orbits need it.
        (None, Some(first)) => match &loaded.resolution {
            Some(resolution) => {
                continuation_resolved(&problem, first, &c, resolution, &mut on_point)
                    .map(|(branch, _)| branch)
            }
            None => continuation_from(&problem, first, &c, &mut on_point),
        },
        (None, None) => Err(HbError::InvalidInput(
            "a branch needs a first point or a journal".into(),
        )),
    };
    progress.finish();
    let interrupted = interrupt::interrupted();

    let (events, end, failure) = match result {
        Ok(b) => {
            if b.end.is_complete() && !was_ended {
                if let Some(j) = journal.as_mut() {
                    if let Err(e) = j.reached_end() {
                        write_error.get_or_insert(e);
                    }
                }
            }
            let end = match &b.end {
                BranchEnd::Stopped if interrupted => EndReport::Interrupted,
                other => EndReport::new(other),
            };
            (b.events.iter().map(EventReport::new).collect(), end, None)
        }
        Err(e) => (Vec::new(), EndReport::Failed(e.to_string()), Some(e)),
    };
    let report = BranchReport {
        system: system.info().name().to_string(),
        parameter: name.clone(),
        from: c.from,
        to: c.to,
        harmonics: problem.basis().harmonics(),
        autonomous,
        first_harmonics: (0..state_names.len())
            .map(|i| problem.basis().state(i).harmonics.first().copied())
            .collect(),
        state_names,
        output_names,
        points,
        events,
        end,
        warnings: Vec::new(),
    };
    let mut report = report;
    let mut computed: Vec<String> = first
        .as_ref()
        .and_then(warnings::fallback)
        .into_iter()
        .collect();
    // With `auto`, H is raised only past RAISE_FACTOR times the tolerance: warn past that.
    let limit = match loaded.resolution {
        Some(_) => hb_core::branch::continuation::adaptive::RAISE_FACTOR * loaded.tolerance,
        None => loaded.tolerance,
    };
    computed.extend(under_resolved_points(&report, limit));
    let untrusted = report
        .points
        .iter()
        .filter(|p| {
            p.stability
                .as_ref()
                .is_some_and(|s| s.trusted == Some(false))
        })
        .count();
    computed.extend(warnings::untrusted_stability(
        untrusted,
        report.points.len(),
    ));
    report.warnings = warnings::report(&loaded, computed);

    let text = if g.json {
        branch::json(&report)?
    } else {
        branch::table(&report)
    };
    print_stdout(&text)?;
    if let Some((path, OutFormat::Json)) = out {
        write_file(path, &branch::json(&report)?)?;
    }
    if let Some(e) = write_error {
        return Err(e.into());
    }
    if let Some(path) = &g.plot {
        plots::render(&[branch_plot(&report)], (1, 1), path, (1000, 700))?;
    }
    if let Some(e) = failure {
        return Err(if report.points.is_empty() {
            core(e)
        } else {
            numerical(e)
        }
        .into());
    }
    let last = report.points.last().map_or(c.from, |p| p.parameter);
    match report.end {
        EndReport::Interrupted => Err(Ended::Interrupted(match out {
            Some((path, _)) => format!(
                "after {} points, at {} = {last}; every point is in {} and {}: rerun the \
                 same command with --resume to go on",
                report.points.len(),
                report.parameter,
                path.display(),
                journal::path_for(path).display()
            ),
            None => format!(
                "after {} points, at {} = {last} (with --out FILE the run could be resumed)",
                report.points.len(),
                report.parameter
            ),
        })),
        EndReport::StepTooSmall(value) => Err(CliError::BranchStopped {
            parameter: name,
            value,
            reason: format!(
                "the corrector failed down to the smallest step (before reaching {} = {})",
                report.parameter, c.to
            ),
        }
        .into()),
        EndReport::PointBudget => Err(CliError::BranchStopped {
            parameter: name,
            value: last,
            reason: format!(
                "the point budget of {} points ran out before reaching {} = {}; raise \
                 [continuation] max_points",
                c.max_points, report.parameter, c.to
            ),
        }
        .into()),
        _ => Ok(()),
    }
}

/// The warning of a branch with points whose spectral tail is above `tolerance`: how many,
/// the largest and where.
fn under_resolved_points(report: &BranchReport, tolerance: f64) -> Option<String> {
    let over: Vec<&PointReport> = report
        .points
        .iter()
        .filter(|p| p.tail > tolerance)
        .collect();
    let worst = over.iter().max_by(|a, b| a.tail.total_cmp(&b.tail))?;
    Some(format!(
        "{} of {} points may be under-resolved: their spectral tail is above the tolerance \
         {tolerance:.0e}, up to {:.1e} at {} = {} (H = {}); raise H or use --harmonics auto",
        over.len(),
        report.points.len(),
        worst.tail,
        report.parameter,
        worst.parameter,
        worst.harmonics
    ))
}

/// An hb-core error after some points were computed: a numerical failure whatever its kind.
fn numerical(e: HbError) -> CliError {
    CliError::Numerical(e)
}

/// `hb continue --plot`: the amplitude of the first state's first kept harmonic against the
/// parameter, stable stretches solid, unstable ones dashed (points without a stability verdict
/// count as stable), events marked with their kind at the point before them.
fn branch_plot(report: &BranchReport) -> Figure {
    let amplitude = |p: &PointReport| p.states.first().map_or(f64::NAN, |s| s.amplitude);
    let points: Vec<(f64, f64, bool)> = report
        .points
        .iter()
        .map(|p| (p.parameter, amplitude(p), p.stable().unwrap_or(true)))
        .collect();
    let events: Vec<(String, f64, f64)> = report
        .events
        .iter()
        .map(|e| {
            let a = report.points.get(e.point).map_or(f64::NAN, amplitude);
            (e.kind.to_string(), e.parameter, a)
        })
        .collect();
    let mut figure = plot::branch_figure(&report.parameter, &points, &events);
    if let (Some(name), Some(Some(k))) =
        (report.state_names.first(), report.first_harmonics.first())
    {
        figure.y_label = format!("|{name}|_{k}");
    }
    figure.title = format!("{}: branch in {}", report.system, report.parameter);
    figure
}
