//! `hb sweep`: the control map as CSV (streamed row by row), as JSON, and as a figure (a heat
//! map of the first output over two parameters, a line over one).

use std::fmt::Write as _;
use std::path::Path;

use hb_cli::load::NamedAxis;
use hb_cli::plot::heatmap::{self, HeatMap};
use hb_cli::plot::{Figure, Series};
use hb_core::branch::sweep::SweepPoint;
use serde::Serialize;

use crate::output::csv::field;
use crate::output::json::{self, Ordered};
use crate::output::map_file::MapMeta;
use crate::output::plots;
use hb_cli::error::CliError;

/// What a sweep computed: its axes, outputs, shard and points (sorted by row, column).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepReport {
    /// The system name.
    pub system: String,
    /// The row axis.
    pub rows: NamedAxis,
    /// The column axis (`None`: a one-parameter sweep).
    pub columns: Option<NamedAxis>,
    /// The output names.
    pub outputs: Vec<String>,
    /// `(i, n)`: the rows `r % n == i` were computed.
    pub shard: (usize, usize),
    /// The points.
    pub points: Vec<SweepPoint>,
    /// The map's first CSV line: its fingerprint, grid and shard.
    pub meta: MapMeta,
    /// What the result warns of (JSON `warnings`; not in the CSV map, which shards merge
    /// byte for byte).
    pub warnings: Vec<String>,
}

/// The CSV header: `row,col,<row parameter>[,<column parameter>],converged,<outputs...>`.
pub fn csv_header(rows: &NamedAxis, columns: Option<&NamedAxis>, outputs: &[String]) -> String {
    let mut names = vec!["row".to_string(), "col".to_string(), field(&rows.name)];
    if let Some(c) = columns {
        names.push(field(&c.name));
    }
    names.push("converged".to_string());
    names.extend(outputs.iter().map(|o| field(o)));
    let mut line = names.join(",");
    line.push('\n');
    line
}

/// One CSV line per point; the outputs of a point that did not converge are empty.
pub fn csv_rows(points: &[SweepPoint], two_parameters: bool) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    for p in points {
        let _ = write!(out, "{},{},{}", p.index.0, p.index.1, p.parameters.0);
        if two_parameters {
            let _ = write!(out, ",{}", p.parameters.1);
        }
        let _ = write!(out, ",{}", p.converged);
        for v in &p.outputs {
            if p.converged && v.is_finite() {
                let _ = write!(out, ",{v}");
            } else {
                out.push(',');
            }
        }
        out.push('\n');
    }
    out
}

/// The whole CSV of a report (the map's first line, the header, then the points in grid
/// order).
pub fn csv(r: &SweepReport) -> String {
    let mut out = format!("{}\n", r.meta);
    out.push_str(&csv_header(&r.rows, r.columns.as_ref(), &r.outputs));
    out.push_str(&csv_rows(&r.points, r.columns.is_some()));
    out
}

#[derive(Serialize)]
struct AxisJson<'a> {
    parameter: &'a str,
    values: &'a [f64],
}

impl<'a> AxisJson<'a> {
    fn new(a: &'a NamedAxis) -> Self {
        Self {
            parameter: &a.name,
            values: &a.axis.values,
        }
    }
}

#[derive(Serialize)]
struct PointJson<'a> {
    row: usize,
    col: usize,
    parameters: Ordered<'a, f64>,
    converged: bool,
    outputs: Ordered<'a, Option<f64>>,
}

#[derive(Serialize)]
struct SweepJson<'a> {
    system: &'a str,
    rows: AxisJson<'a>,
    columns: Option<AxisJson<'a>>,
    outputs: &'a [String],
    shard: [usize; 2],
    fingerprint: &'a str,
    points: Vec<PointJson<'a>>,
    warnings: &'a [String],
}

/// The JSON object: `system`, `rows` and `columns` (`{ parameter, values }`, `columns` null
/// for one parameter), `outputs`, `shard` `[i, n]`, `fingerprint` (of the spec text and
/// the flags that shape the rows, as on the CSV's first line) and `points` (`row`, `col`, `parameters`,
/// `converged`, `outputs`; `null` where not converged).
pub fn json(r: &SweepReport) -> Result<String, serde_json::Error> {
    let params: Vec<Vec<(String, f64)>> = r
        .points
        .iter()
        .map(|p| {
            let mut v = vec![(r.rows.name.clone(), p.parameters.0)];
            if let Some(c) = &r.columns {
                v.push((c.name.clone(), p.parameters.1));
            }
            v
        })
        .collect();
    let outs: Vec<Vec<(String, Option<f64>)>> = r
        .points
        .iter()
        .map(|p| {
            r.outputs
                .iter()
                .cloned()
                .zip(
                    p.outputs
                        .iter()
                        .map(|&v| (p.converged && v.is_finite()).then_some(v)),
                )
                .collect()
        })
        .collect();
    let points = r
        .points
        .iter()
        .zip(params.iter().zip(&outs))
        .map(|(p, (pa, o))| PointJson {
            row: p.index.0,
            col: p.index.1,
            parameters: Ordered(pa),
            converged: p.converged,
            outputs: Ordered(o),
        })
        .collect();
    json::pretty(&SweepJson {
        system: &r.system,
        rows: AxisJson::new(&r.rows),
        columns: r.columns.as_ref().map(AxisJson::new),
        outputs: &r.outputs,
        shard: [r.shard.0, r.shard.1],
        fingerprint: &r.meta.fingerprint,
        points,
        warnings: &r.warnings,
    })
}

/// A summary line for the terminal when the CSV went to a file.
pub fn summary(r: &SweepReport, path: &Path) -> String {
    let converged = r.points.iter().filter(|p| p.converged).count();
    let grid = match &r.columns {
        Some(c) => format!(
            "{} x {} grid of {} x {}",
            r.rows.axis.values.len(),
            c.axis.values.len(),
            r.rows.name,
            c.name
        ),
        None => format!("{} values of {}", r.rows.axis.values.len(), r.rows.name),
    };
    let shard = if r.shard.1 > 1 {
        format!(" (shard {}/{})", r.shard.0, r.shard.1)
    } else {
        String::new()
    };
    format!(
        "{}: {} points ({converged} converged) of {} over a {grid}{shard}, written to {}\n",
        r.system,
        r.points.len(),
        r.outputs.join(", "),
        path.display()
    )
}

/// Draws the first output: a heat map over two parameters (rows up the vertical axis,
/// columns along the horizontal one; missing or unconverged points grey), a line over one.
pub fn plot(r: &SweepReport, path: &Path) -> Result<(), CliError> {
    let Some(output) = r.outputs.first() else {
        return Ok(());
    };
    let value = |p: &SweepPoint| match p.outputs.first() {
        Some(&v) if p.converged => v,
        _ => f64::NAN,
    };
    match &r.columns {
        Some(c) => {
            let mut values = vec![vec![f64::NAN; c.axis.values.len()]; r.rows.axis.values.len()];
            for p in &r.points {
                if let Some(cell) = values
                    .get_mut(p.index.0)
                    .and_then(|row| row.get_mut(p.index.1))
                {
                    *cell = value(p);
                }
            }
            let map = HeatMap {
                title: format!("{output} of {}", r.system),
                x_label: c.name.clone(),
                y_label: r.rows.name.clone(),
                value_label: output.clone(),
                x: c.axis.values.clone(),
                y: r.rows.axis.values.clone(),
                values,
            };
            heatmap::render_heatmap(&map, path, (1000, 800))
                .map_err(|e| plots::plot_error(e, path))?;
            plots::wrote(path, &format!("heat map of {}", map.title));
            Ok(())
        }
        None => {
            let figure = Figure {
                title: format!("{output} of {}", r.system),
                x_label: r.rows.name.clone(),
                y_label: output.clone(),
                series: vec![Series {
                    label: String::new(),
                    x: r.points.iter().map(|p| p.parameters.0).collect(),
                    y: r.points.iter().map(value).collect(),
                    ..Series::default()
                }],
                markers: Vec::new(),
            };
            plots::render(&[figure], (1, 1), path, (1000, 700))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hb_core::branch::sweep::Axis;

    #[test]
    fn csv_lines_leave_unconverged_outputs_empty() {
        let rows = NamedAxis {
            name: "A".into(),
            axis: Axis::linspace(0, 0.0, 1.0, 2),
        };
        let cols = NamedAxis {
            name: "Omega".into(),
            axis: Axis::linspace(1, 1.0, 2.0, 2),
        };
        let points = vec![
            SweepPoint {
                index: (0, 1),
                parameters: (0.0, 2.0),
                converged: true,
                outputs: vec![0.5],
            },
            SweepPoint {
                index: (1, 0),
                parameters: (1.0, 1.0),
                converged: false,
                outputs: vec![f64::NAN],
            },
        ];
        let out = ["v_net".to_string(), "harmonic(w, 1)".to_string()];
        assert_eq!(
            csv_header(&rows, Some(&cols), &out),
            "row,col,A,Omega,converged,v_net,\"harmonic(w, 1)\"\n"
        );
        assert_eq!(
            csv_rows(&points, true),
            "0,1,0,2,true,0.5\n1,0,1,1,false,\n"
        );
    }
}
