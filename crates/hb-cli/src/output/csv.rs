//! The tidy CSV of `hb solve --out FILE.csv`: header `name,k,kind,value`; per state a `mean`
//! row (k = 0), `cos`, `sin` and `amplitude` rows for every kept harmonic k, and `min` and
//! `max` rows (k empty); per output one `output` row (k empty) named after the output.

use std::fmt::Write;

use crate::output::report::SolveReport;

/// Quotes a field if it needs it (RFC 4180).
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The CSV text of a solve report.
pub fn solve(report: &SolveReport) -> String {
    let mut out = String::from("name,k,kind,value\n");
    // `write!` into a String cannot fail.
    for s in &report.states {
        let n = field(&s.name);
        let _ = writeln!(out, "{n},0,mean,{}", s.mean);
        for h in &s.harmonics {
            let _ = writeln!(out, "{n},{},cos,{}", h.k, h.cos);
            let _ = writeln!(out, "{n},{},sin,{}", h.k, h.sin);
            let _ = writeln!(out, "{n},{},amplitude,{}", h.k, h.amplitude);
        }
        let _ = writeln!(out, "{n},,min,{}", s.min);
        let _ = writeln!(out, "{n},,max,{}", s.max);
    }
    for (name, v) in &report.outputs {
        let _ = writeln!(out, "{},,output,{v}", field(name));
    }
    out
}
