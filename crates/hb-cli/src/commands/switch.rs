//! `hb continue SPEC --switch K`: the branch that starts at event K of the spec's branch.
//!
//! The spec's branch is followed first (quietly: only its events are needed), then hb-core's
//! [`switch_start`] finds the first point of the other branch at event K (the doubled-period
//! branch at a period doubling, whose base frequency is half the forcing's; the other branch
//! at a branch point), and the command goes on as for any branch from that point, towards the
//! end of `[continuation]` on the side where the new branch was found.

use hb_core::branch::switch::switch_start;
use hb_core::{continuation_from, ContinuationOptions, Event, HbProblem, HbSolution};

use hb_cli::error::CliError;

/// Event `k` (1-based, as printed) of `events`, or the usage error of `flag K` that lists
/// the events there are.
pub fn nth_event<'e>(
    events: &'e [Event],
    k: usize,
    flag: &str,
    file: &str,
) -> Result<&'e Event, CliError> {
    k.checked_sub(1).and_then(|i| events.get(i)).ok_or_else(|| {
        let listed: Vec<String> = events
            .iter()
            .enumerate()
            .map(|(i, e)| format!("{} {} at {}", i + 1, e.kind.name(), e.parameter))
            .collect();
        CliError::Usage(format!(
            "{file}: {flag} {k}: the branch has {} event{}{}",
            events.len(),
            if events.len() == 1 { "" } else { "s" },
            if listed.is_empty() {
                String::new()
            } else {
                format!(" ({})", listed.join(", "))
            }
        ))
    })
}

/// The problem, first point and options of the branch switched to at event `k` (1-based, as
/// printed) of the branch of `problem` from `first` with options `c`.
pub fn switched<'a>(
    problem: &HbProblem<'a>,
    first: &HbSolution,
    c: &ContinuationOptions,
    k: usize,
    file: &str,
) -> Result<(HbProblem<'a>, HbSolution, ContinuationOptions), CliError> {
    let branch = continuation_from(problem, first, c, &mut |_, _| {
        !crate::interrupt::interrupted()
    })
    .map_err(CliError::Numerical)?;
    let event = nth_event(&branch.events, k, "--switch", file)?;
    let start = switch_start(problem, event, c.parameter).map_err(|e| {
        if e.is_input() {
            CliError::Usage(format!("{file}: --switch {k}: {e}"))
        } else {
            CliError::Numerical(e)
        }
    })?;
    let at = start
        .problem
        .parameters()
        .get(c.parameter)
        .copied()
        .unwrap_or(event.parameter);
    // Towards the end of the interval on the side where the new branch was found.
    let (lo, hi) = (c.from.min(c.to), c.from.max(c.to));
    let to = if at >= event.parameter { hi } else { lo };
    let options = ContinuationOptions {
        from: at,
        to,
        ..c.clone()
    };
    Ok((start.problem, start.solution, options))
}
