//! Reading back the CSV of an interrupted `hb sweep --out FILE.csv` for `--resume`.
//!
//! The file is streamed a whole grid row at a time, so what a killed run leaves is some
//! complete rows, perhaps a torn last line, and perhaps a row cut short by it. The rows whose
//! every point is present are kept (their numbers read back exactly: they were written in
//! shortest round-trip form) and the rest is computed again. A header or a row value that
//! does not match the spec's sweep means the spec changed: an error, not a silent splice; so
//! does a first line whose fingerprint (spec text, `--set`, `--harmonics`), grid or shard is
//! not this run's (see [`crate::output::map_file`]).

use std::path::Path;

use hb_cli::error::CliError;
use hb_core::branch::sweep::{Axis, SweepPoint};

use crate::output::map_file::{MapFile, MapMeta};

/// The complete rows of an earlier run of a sweep.
pub struct Done {
    /// The points of the complete rows, sorted by `(row, column)`.
    pub points: Vec<SweepPoint>,
    /// The indices of the complete rows.
    pub rows: Vec<usize>,
    /// Lines dropped: a torn last line and the points of rows cut short.
    pub dropped: usize,
}

/// Reads `path`, the map of `expected` (its fingerprint, grid and shard) with the column
/// header `header` and `rows x columns` points of `outputs` outputs; see the module
/// documentation.
pub fn read_done(
    path: &Path,
    expected: &MapMeta,
    header: &str,
    rows: &Axis,
    columns: Option<&Axis>,
    outputs: usize,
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
    let changed = |what: String| {
        CliError::Usage(format!(
            "--resume: {name}: {what}; the spec or the flags changed since that run (rerun \
             with the same ones, or without --resume to start again)"
        ))
    };
    let file = MapFile::parse(&name, &text)?;
    if file.meta.fingerprint != expected.fingerprint {
        return Err(changed(format!(
            "line 1: it was computed with the fingerprint {} (spec text, --set, --harmonics), \
             this run's is {}",
            file.meta.fingerprint, expected.fingerprint
        )));
    }
    if file.meta != *expected {
        return Err(changed(format!(
            "line 1 says `{}`, this run writes `{expected}`",
            file.meta
        )));
    }
    if file.header != header.trim_end() {
        return Err(changed(format!(
            "line 2: its header is `{}`, this sweep writes `{}`",
            file.header,
            header.trim_end()
        )));
    }
    let mut dropped = usize::from(file.complete < text.len());
    let n_cols = columns.map_or(1, |c| c.values.len());
    let two = columns.is_some();
    let mut by_row: Vec<Vec<Option<SweepPoint>>> = vec![vec![None; n_cols]; rows.values.len()];
    for line in &file.lines {
        let (at, cells) = (line.at, &line.cells);
        let damaged = |what: &str| {
            CliError::Usage(format!(
                "{name}:{at}: {what} in `{}`; the file is damaged: run without --resume to \
                 start the map again",
                line.text
            ))
        };
        let number = |k: usize| cells[k].parse::<f64>().map_err(|_| damaged("a bad number"));
        let (r, c) = line.index;
        let p1 = number(2)?;
        let p2 = if two { number(3)? } else { f64::NAN };
        let same_column = columns.is_none_or(|cols| cols.values[c].to_bits() == p2.to_bits());
        if rows.values[r].to_bits() != p1.to_bits() || !same_column {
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
        if cells.len() != k + 1 + outputs {
            return Err(damaged("a wrong number of outputs"));
        }
        let values = cells[k + 1..]
            .iter()
            .map(|v| match *v {
                "" => Ok(f64::NAN),
                v => v.parse::<f64>().map_err(|_| damaged("a bad output value")),
            })
            .collect::<Result<Vec<f64>, CliError>>()?;
        if by_row[r][c].is_some() {
            return Err(damaged("a second line for the same point"));
        }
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
