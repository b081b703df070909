//! Control maps: outputs of the periodic solution over a grid of one or two parameters.
//!
//! The grid is split into rows (one value of the first parameter each); rows run in parallel
//! on rayon's pool, and along a row each point starts from its converged neighbour (the
//! first point of a row from the problem's own start). A shard `i/n` keeps the rows whose
//! index is `i` modulo `n`, so a large map can be split across jobs and the parts
//! concatenated.

use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::error::HbError;
use crate::model::output::Output;
use crate::problem::HbProblem;

/// One axis of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The parameter's index in the system's order (from a name by
    /// [`HbProblem::parameter_index`]).
    pub parameter: usize,
    /// Its values.
    pub values: Vec<f64>,
}

impl Axis {
    /// `count` evenly spaced values of parameter `parameter` (an index) from `from` to `to`
    /// (both included).
    pub fn linspace(parameter: usize, from: f64, to: f64, count: usize) -> Self {
        let values = match count {
            0 => Vec::new(),
            1 => vec![from],
            _ => (0..count)
                .map(|k| from + (to - from) * k as f64 / (count - 1) as f64)
                .collect(),
        };
        Self { parameter, values }
    }
}

/// One grid point's result.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Row and column indices in the grid.
    pub index: (usize, usize),
    /// The parameter values (second is `NaN` for a one-parameter sweep).
    pub parameters: (f64, f64),
    /// Whether the solve converged.
    pub converged: bool,
    /// The requested outputs (`NaN` where not converged).
    pub outputs: Vec<f64>,
}

/// Solves `problem` at every point of `rows x columns` (`columns` may be `None` for a line)
/// and evaluates `outputs` there (typed [`Output`]s; the CLI reads them from names). `shard = (i, n)` keeps rows `r` with `r % n == i`.
/// `on_row` sees every finished row (e.g. to stream it to a file) in completion order.
pub fn sweep(
    problem: &HbProblem<'_>,
    rows: &Axis,
    columns: Option<&Axis>,
    outputs: &[Output],
    shard: (usize, usize),
    on_row: &(dyn Fn(&[SweepPoint]) + Sync),
) -> Result<Vec<SweepPoint>, HbError> {
    let run = SweepRun {
        shard,
        ..SweepRun::default()
    };
    sweep_with(problem, rows, columns, outputs, &run, on_row)
}

/// How a sweep runs besides its grid and outputs: which shard, which rows are already done
/// (a resumed map), and a flag that stops it.
#[derive(Clone, Copy, Debug)]
pub struct SweepRun<'a> {
    /// `(i, n)`: keep the rows `r` with `r % n == i`. Default `(0, 1)`, every row.
    pub shard: (usize, usize),
    /// Rows not to compute (already computed by an earlier, interrupted run).
    pub skip_rows: &'a [usize],
    /// When set (e.g. by a Ctrl-C handler), no new point is started: rows in progress are
    /// abandoned, and only the rows finished before it are returned (and were passed to
    /// `on_row`).
    pub stop: Option<&'a AtomicBool>,
}

impl Default for SweepRun<'_> {
    fn default() -> Self {
        Self {
            shard: (0, 1),
            skip_rows: &[],
            stop: None,
        }
    }
}

/// [`sweep`] with the shard, the rows to skip and a stop flag of `run`. The points of the
/// rows computed are returned sorted by `(row, column)`; skipped and abandoned rows are
/// absent.
pub fn sweep_with(
    problem: &HbProblem<'_>,
    rows: &Axis,
    columns: Option<&Axis>,
    outputs: &[Output],
    run: &SweepRun<'_>,
    on_row: &(dyn Fn(&[SweepPoint]) + Sync),
) -> Result<Vec<SweepPoint>, HbError> {
    let (i, n) = run.shard;
    if n == 0 || i >= n {
        return Err(HbError::InvalidInput(format!(
            "shard {i}/{n}: expected i/n with 0 <= i < n"
        )));
    }
    problem.parameter_name(rows.parameter)?;
    if let Some(c) = columns {
        problem.parameter_name(c.parameter)?;
    }
    let skip: HashSet<usize> = run.skip_rows.iter().copied().collect();
    let row_ids: Vec<usize> = (0..rows.values.len())
        .filter(|r| r % n == i && !skip.contains(r))
        .collect();
    let stopped = || run.stop.is_some_and(|s| s.load(Ordering::Relaxed));
    let results: Result<Vec<Option<Vec<SweepPoint>>>, HbError> = row_ids
        .par_iter()
        .map(|&r| {
            let row = sweep_row(problem, rows, columns, outputs, r, &stopped)?;
            if let Some(row) = &row {
                on_row(row);
            }
            Ok(row)
        })
        .collect();
    let mut all: Vec<SweepPoint> = results?.into_iter().flatten().flatten().collect();
    all.sort_by_key(|p| p.index);
    Ok(all)
}

fn sweep_row(
    problem: &HbProblem<'_>,
    rows: &Axis,
    columns: Option<&Axis>,
    outs: &[Output],
    r: usize,
    stopped: &dyn Fn() -> bool,
) -> Result<Option<Vec<SweepPoint>>, HbError> {
    let p1 = rows.values[r];
    let base = problem.clone().with_parameter_index(rows.parameter, p1)?;
    let cols: Vec<f64> = columns.map_or(vec![f64::NAN], |c| c.values.clone());
    let mut guess: Option<Vec<f64>> = None;
    let mut prev_omega: Option<f64> = None;
    let mut row = Vec::with_capacity(cols.len());
    for (c, &p2) in cols.iter().enumerate() {
        if stopped() {
            return Ok(None);
        }
        let at = match columns {
            Some(axis) => base.clone().with_parameter_index(axis.parameter, p2)?,
            None => base.clone(),
        };
        // An autonomous neighbour also lends its frequency.
        let at = match (&prev_omega, at.is_autonomous()) {
            (Some(w), true) => at.with_frequency_guess(*w)?,
            _ => at,
        };
        // The neighbour's orbit first, without the time-domain fall-back (a failure there is
        // retried from the spec's start, which may fall back).
        let seeded = match guess.as_deref() {
            Some(g) => at.clone().with_fallback(false).solve(Some(g)),
            None => at.solve(None),
        };
        let sol = match seeded {
            Ok(s) if s.converged() => Some(s),
            _ if guess.is_some() => at.solve(None).ok().filter(|s| s.converged()),
            _ => None,
        };
        let (converged, values) = match &sol {
            Some(s) => (
                true,
                outs.iter()
                    .map(|o| o.eval(at.system(), &s.orbit, &s.parameters))
                    .collect(),
            ),
            None => (false, vec![f64::NAN; outs.len()]),
        };
        prev_omega = sol.as_ref().map(|s| s.orbit.omega());
        guess = sol.map(|s| s.orbit.coefficients().to_vec());
        row.push(SweepPoint {
            index: (r, c),
            parameters: (p1, p2),
            converged,
            outputs: values,
        });
    }
    Ok(Some(row))
}
