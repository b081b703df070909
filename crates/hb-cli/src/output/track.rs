//! [`TrackReport`]: what `hb continue --track K` shows, a fold curve in two parameters with its
//! cusps, as a table, JSON or CSV.

use std::fmt::Write as _;

use serde::Serialize;

use crate::output::json::{pretty, Ordered};
use crate::output::table::num;

/// One point of the curve: both parameters, the base frequency, each state's extremes.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackPointReport {
    /// The branch's parameter.
    pub parameter: f64,
    /// The second parameter.
    pub second: f64,
    /// The base angular frequency.
    pub frequency: f64,
    /// Per state: `(min, max)`.
    pub states: Vec<(f64, f64)>,
}

/// The fold curve of `hb continue --track K`.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackReport {
    /// The system name.
    pub system: String,
    /// The branch's parameter.
    pub parameter: String,
    /// The second parameter.
    pub second: String,
    /// `H`.
    pub harmonics: usize,
    /// The kind of event tracked (`fold` or `period_doubling`).
    pub tracked: &'static str,
    /// State names.
    pub state_names: Vec<String>,
    /// The points, ascending in the second parameter's direction along the curve.
    pub points: Vec<TrackPointReport>,
    /// The cusps: `(parameter, second)`.
    pub cusps: Vec<(f64, f64)>,
    /// Why the curve ended: `left_range`, `point_budget` or `step_too_small`.
    pub end: &'static str,
    /// What the result warns of.
    pub warnings: Vec<String>,
}

#[derive(Serialize)]
struct StateJson {
    min: f64,
    max: f64,
}

#[derive(Serialize)]
struct PointJson<'a> {
    parameter: f64,
    second: f64,
    frequency: f64,
    states: Ordered<'a, StateJson>,
}

#[derive(Serialize)]
struct EventJson {
    kind: &'static str,
    parameter: f64,
    second: f64,
}

#[derive(Serialize)]
struct TrackJson<'a> {
    system: &'a str,
    parameter: &'a str,
    second: &'a str,
    harmonics: usize,
    tracked: &'static str,
    points: Vec<PointJson<'a>>,
    events: Vec<EventJson>,
    end: &'static str,
    warnings: &'a [String],
}

/// The JSON object: `system`, `parameter`, `second`, `harmonics`, `tracked`, `points` (each
/// `{ parameter, second, frequency, states: { x: { min, max } } }`), `events` (each `{ kind:
/// "cusp", parameter, second }`), `end`, `warnings`.
pub fn json(r: &TrackReport) -> Result<String, serde_json::Error> {
    let states: Vec<Vec<(String, StateJson)>> = r
        .points
        .iter()
        .map(|p| {
            r.state_names
                .iter()
                .zip(&p.states)
                .map(|(n, &(min, max))| (n.clone(), StateJson { min, max }))
                .collect()
        })
        .collect();
    let points = r
        .points
        .iter()
        .zip(&states)
        .map(|(p, s)| PointJson {
            parameter: p.parameter,
            second: p.second,
            frequency: p.frequency,
            states: Ordered(s),
        })
        .collect();
    pretty(&TrackJson {
        system: &r.system,
        parameter: &r.parameter,
        second: &r.second,
        harmonics: r.harmonics,
        tracked: r.tracked,
        points,
        events: r
            .cusps
            .iter()
            .map(|&(parameter, second)| EventJson {
                kind: "cusp",
                parameter,
                second,
            })
            .collect(),
        end: r.end,
        warnings: &r.warnings,
    })
}

/// The readable table: a summary, one line per point, the cusps, the end.
pub fn table(r: &TrackReport) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "{}: {} curve in ({}, {}), H = {}: {} points, {} cusp{}\n",
        r.system,
        r.tracked.replace('_', " "),
        r.parameter,
        r.second,
        r.harmonics,
        r.points.len(),
        r.cusps.len(),
        if r.cusps.len() == 1 { "" } else { "s" }
    );
    let _ = write!(
        out,
        "{:>6}  {:>14}  {:>14}  {:>12}",
        "point", r.parameter, r.second, "frequency"
    );
    for n in &r.state_names {
        let _ = write!(out, "  {:>12}", format!("max {n}"));
    }
    out.push('\n');
    for (i, p) in r.points.iter().enumerate() {
        let _ = write!(
            out,
            "{i:>6}  {:>14}  {:>14}  {:>12}",
            num(p.parameter),
            num(p.second),
            num(p.frequency)
        );
        for &(_, max) in &p.states {
            let _ = write!(out, "  {:>12}", num(max));
        }
        out.push('\n');
    }
    if !r.cusps.is_empty() {
        out.push_str("\nevents\n");
        for &(a, b) in &r.cusps {
            let _ = writeln!(
                out,
                "  cusp  {} = {a:.10}, {} = {b:.10}",
                r.parameter, r.second
            );
        }
    }
    let _ = writeln!(out, "\nend: {}", r.end.replace('_', " "));
    out
}

/// The CSV: `point,<parameter>,<second>,frequency`, then `NAME_min,NAME_max` per state.
pub fn csv(r: &TrackReport) -> String {
    let mut out = format!("point,{},{},frequency", r.parameter, r.second);
    for n in &r.state_names {
        let _ = write!(out, ",{n}_min,{n}_max");
    }
    out.push('\n');
    for (i, p) in r.points.iter().enumerate() {
        let _ = write!(out, "{i},{},{},{}", p.parameter, p.second, p.frequency);
        for &(min, max) in &p.states {
            let _ = write!(out, ",{min},{max}");
        }
        out.push('\n');
    }
    out
}
