//! Reading back the CSV of an interrupted `hb sweep --out FILE.csv` for `--resume`.
//!
//! The file is streamed a whole grid row at a time, so what a killed run leaves is some
//! complete rows, perhaps a torn last line, and perhaps a row cut short by it. The rows whose
//! every point is present are kept (their numbers read back exactly: they were written in
//! shortest round-trip form) and the rest is computed again. A header or a row value that
//! does not match the spec's sweep means the spec changed: an error, not a silent splice.

use std::path::Path;

use hb_cli::error::CliError;
use hb_core::branch::sweep::{Axis, SweepPoint};

/// The complete rows of an earlier run of the sweep `rows x columns` with `outputs`
/// outputs in `path` (whose header must be `header`), for the shard `(i, n)`.
pub struct Done {
    /// The points of the complete rows, sorted by `(row, column)`.
    pub points: Vec<SweepPoint>,
    /// The indices of the complete rows.
    pub rows: Vec<usize>,
    /// Lines dropped: a torn last line and the points of rows cut short.
    pub dropped: usize,
}

/// Reads `path`; see the module documentation.
pub fn read_done(
    path: &Path,
    header: &str,
    rows: &Axis,
    columns: Option<&Axis>,
    outputs: usize,
    shard: (usize, usize),
) -> Result<Done, CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => CliError::Usage(format!(
            "--resume: there is no map `{name}` to resume (run without --resume to start it)"
        )),
        _ => CliError::Read {
            path: name.clone(),
            source,
        },
    })?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut dropped = usize::from(complete < text.len());
    let mut lines = text[..complete].lines().enumerate();
    let changed = |what: String| {
        CliError::Usage(format!(
            "--resume: {name}: {what}; the spec or the flags changed since that run (rerun \
             with the same ones, or without --resume to start again)"
        ))
    };
    match lines.next() {
        Some((_, h)) if h == header.trim_end() => {}
        Some((_, h)) => {
            return Err(changed(format!(
                "its header is `{h}`, this sweep writes `{}`",
                header.trim_end()
            )))
        }
        None => return Err(changed("it is empty".into())),
    }
    let n_cols = columns.map_or(1, |c| c.values.len());
    let two = columns.is_some();
    let fields = 4 + usize::from(two) + outputs;
    let mut by_row: Vec<Vec<Option<SweepPoint>>> = vec![vec![None; n_cols]; rows.values.len()];
    for (i, line) in lines {
        let at = i + 1;
        let damaged = |what: &str| {
            CliError::Usage(format!(
                "{name}:{at}: {what} in `{line}`; the file is damaged: run without --resume to \
                 start the map again"
            ))
        };
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != fields {
            return Err(damaged(&format!(
                "{} fields, expected {fields}",
                cells.len()
            )));
        }
        let index = |k: usize| {
            cells[k]
                .parse::<usize>()
                .map_err(|_| damaged("a bad index"))
        };
        let number = |k: usize| cells[k].parse::<f64>().map_err(|_| damaged("a bad number"));
        let (r, c) = (index(0)?, index(1)?);
        if r >= rows.values.len() || c >= n_cols {
            return Err(changed(format!(
                "line {at} is the point ({r}, {c}), outside this sweep's grid"
            )));
        }
        if r % shard.1 != shard.0 {
            return Err(changed(format!(
                "line {at} is in row {r}, which is not in shard {}/{}",
                shard.0, shard.1
            )));
        }
        let p1 = number(2)?;
        let p2 = if two { number(3)? } else { f64::NAN };
        let axis_value = |a: &Axis, k: usize| a.values[k];
        let same_column = columns.is_none_or(|cols| axis_value(cols, c).to_bits() == p2.to_bits());
        if axis_value(rows, r).to_bits() != p1.to_bits() || !same_column {
            return Err(changed(format!(
                "line {at} was computed at ({p1}, {p2}), this sweep's point ({r}, {c}) is \
                 elsewhere"
            )));
        }
        let k = 3 + usize::from(two);
        let converged = match cells[k] {
            "true" => true,
            "false" => false,
            _ => return Err(damaged("`converged` neither true nor false")),
        };
        let values = cells[k + 1..]
            .iter()
            .map(|v| match *v {
                "" => Ok(f64::NAN),
                v => v.parse::<f64>().map_err(|_| damaged("a bad output value")),
            })
            .collect::<Result<Vec<f64>, CliError>>()?;
        by_row[r][c] = Some(SweepPoint {
            index: (r, c),
            parameters: (p1, p2),
            converged,
            outputs: values,
        });
    }
    let mut done = Done {
        points: Vec::new(),
        rows: Vec::new(),
        dropped: 0,
    };
    for (r, row) in by_row.into_iter().enumerate() {
        let present = row.iter().filter(|p| p.is_some()).count();
        if present == n_cols {
            done.rows.push(r);
            done.points.extend(row.into_iter().flatten());
        } else {
            dropped += present;
        }
    }
    done.dropped = dropped;
    Ok(done)
}
