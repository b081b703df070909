//! `hb continue SPEC --track K`: two-parameter continuation of event K (a fold or a period
//! doubling) of the spec's
//! branch in `[continuation] second` over `second_from .. second_to` (hb-core's
//! [`track_fold`]), with the cusps located on the curve.

use std::path::PathBuf;

use hb_cli::error::CliError;
use hb_cli::load::Loaded;
use hb_cli::plot;
use hb_core::branch::track::{track_fold, CurveEnd, TrackOptions};
use hb_core::{continuation_from, ContinuationOptions, HbProblem, HbSolution};

use crate::cli::GlobalArgs;
use crate::commands::warnings;
use crate::output::track::{self, TrackPointReport, TrackReport};
use crate::output::{plots, print_stdout, write_file, OutFormat};

/// Follows the spec's branch quietly, tracks its event `k` (1-based) in the second
/// parameter, prints and writes the curve. A curve that ends early (point budget, step
/// floor) is written, then exit 1.
#[allow(clippy::too_many_arguments)]
pub fn run(
    loaded: &Loaded,
    problem: &HbProblem<'_>,
    first: &HbSolution,
    c: &ContinuationOptions,
    k: usize,
    g: &GlobalArgs,
    out: Option<(&PathBuf, OutFormat)>,
) -> Result<(), CliError> {
    let file = loaded.source.name.as_str();
    let Some(second) = loaded.second.clone() else {
        return Err(CliError::Usage(format!(
            "{file}: --track needs the second parameter: [continuation] second, second_from \
             and second_to"
        )));
    };
    // The spec's branch as `hb continue` follows it, so that K counts its printed events.
    let branch = continuation_from(problem, first, c, &mut |_, _| {
        !crate::interrupt::interrupted()
    })
    .map_err(CliError::Numerical)?;
    let event = crate::commands::switch::nth_event(&branch.events, k, "--track", file)?;
    let options = TrackOptions::new(
        c.parameter,
        (c.from, c.to),
        second.parameter,
        (second.from, second.to),
    );
    let curve = track_fold(problem, event, &options).map_err(|e| {
        if e.is_input() {
            CliError::Usage(format!("{file}: --track {k}: {e}"))
        } else {
            CliError::Numerical(e)
        }
    })?;
    let names = problem.parameter_names();
    let name = |i: usize| names.get(i).cloned().unwrap_or_default();
    let report = TrackReport {
        system: problem.system().info().name().to_string(),
        parameter: name(c.parameter),
        second: name(second.parameter),
        harmonics: problem.basis().harmonics(),
        tracked: event.kind.name(),
        state_names: problem.balanced_info().state_names().to_vec(),
        points: curve
            .points
            .iter()
            .map(|p| TrackPointReport {
                parameter: p.parameter,
                second: p.second,
                frequency: p.orbit.omega(),
                states: (0..p.orbit.dim()).map(|i| p.orbit.extremes(i)).collect(),
            })
            .collect(),
        cusps: curve
            .cusps
            .iter()
            .map(|p| (p.parameter, p.second))
            .collect(),
        end: match curve.end {
            CurveEnd::LeftRange => "left_range",
            CurveEnd::PointBudget => "point_budget",
            CurveEnd::StepTooSmall => "step_too_small",
        },
        warnings: warnings::report(loaded, Vec::new()),
    };
    print_stdout(&if g.json {
        track::json(&report)?
    } else {
        track::table(&report)
    })?;
    if let Some((path, format)) = out {
        let contents = match format {
            OutFormat::Json => track::json(&report)?,
            OutFormat::Csv => track::csv(&report),
        };
        write_file(path, &contents)?;
    }
    if let Some(path) = &g.plot {
        let points: Vec<(f64, f64, bool)> = report
            .points
            .iter()
            .map(|p| (p.parameter, p.second, true))
            .collect();
        let events: Vec<(String, f64, f64)> = report
            .cusps
            .iter()
            .map(|&(a, b)| ("cusp".to_string(), a, b))
            .collect();
        let mut figure = plot::branch_figure(&report.parameter, &points, &events);
        figure.y_label = report.second.clone();
        figure.title = format!(
            "{}: {} curve in ({}, {})",
            report.system,
            report.tracked.replace('_', " "),
            report.parameter,
            report.second
        );
        plots::render(&[figure], (1, 1), path, (1000, 700))?;
    }
    match curve.end {
        CurveEnd::LeftRange => Ok(()),
        other => Err(CliError::BranchStopped {
            parameter: report.second.clone(),
            value: report.points.last().map_or(second.from, |p| p.second),
            reason: format!("the fold curve ended early ({other:?})"),
        }),
    }
}
