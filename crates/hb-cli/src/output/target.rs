//! `hb target`: the solve report of the found orbit plus the target (free parameters, goals,
//! values reached) and, when a goal is out of reach, where it comes closest. Rendered by the
//! solve builders of [`crate::output::json`], [`crate::output::table`] and
//! [`crate::output::csv`] with the target appended.

use std::fmt::Write;

use serde::ser::Serializer;
use serde::Serialize;

use crate::output::csv::{self, field};
use crate::output::json::{self, SolveObject};
use crate::output::report::SolveReport;
use crate::output::table::{self, num};

/// Where an unreachable goal comes closest, along a continuation in the free parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosestReport {
    /// The free parameter.
    pub free: String,
    /// The output.
    pub output: String,
    /// The wanted value.
    pub goal: f64,
    /// The interval of the free parameter searched.
    pub range: (f64, f64),
    /// The free parameter's value where the output comes closest.
    pub parameter: f64,
    /// The output's value there.
    pub value: f64,
    /// The smallest and largest output values seen along the branch.
    pub seen: (f64, f64),
}

impl ClosestReport {
    /// The sentence for the table and the error message.
    pub fn sentence(&self) -> String {
        format!(
            "{} = {} is out of reach for {} in [{}, {}]: the closest reachable value is {} at \
             {} = {} (seen range {} .. {})",
            self.output,
            hb_cli::number::exact(self.goal),
            self.free,
            short(self.range.0),
            short(self.range.1),
            short(self.value),
            self.free,
            short(self.parameter),
            short(self.seen.0),
            short(self.seen.1)
        )
    }
}

/// Four decimals, trailing zeros dropped; scientific for tiny or huge magnitudes.
fn short(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e6) {
        return format!("{v:.4e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The result of `hb target`.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetReport {
    /// The solve report of the last iterate (the found orbit when converged).
    pub solve: SolveReport,
    /// The free parameters with their values.
    pub free: Vec<(String, f64)>,
    /// Per goal: the output, the wanted value, the value reached.
    pub goals: Vec<(String, f64, f64)>,
    /// Where a single unreachable goal comes closest, if searched and found.
    pub closest: Option<ClosestReport>,
}

/// `"free": "A"` for one goal, `"free": ["A", "Omega"]` for several.
enum OneOrList<T> {
    One(T),
    List(Vec<T>),
}

impl<T: Serialize> Serialize for OneOrList<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            OneOrList::One(v) => v.serialize(serializer),
            OneOrList::List(v) => v.serialize(serializer),
        }
    }
}

fn one_or_list<T: Clone>(v: Vec<T>) -> OneOrList<T> {
    match v.as_slice() {
        [one] => OneOrList::One(one.clone()),
        _ => OneOrList::List(v),
    }
}

#[derive(Serialize)]
struct TargetJson {
    free: OneOrList<String>,
    value: OneOrList<f64>,
    output: OneOrList<String>,
    goal: OneOrList<f64>,
    reached: OneOrList<f64>,
}

#[derive(Serialize)]
struct ClosestJson<'a> {
    free: &'a str,
    output: &'a str,
    goal: f64,
    range: [f64; 2],
    parameter: f64,
    value: f64,
    seen: [f64; 2],
}

#[derive(Serialize)]
struct TargetObject<'a> {
    #[serde(flatten)]
    solve: SolveObject<'a>,
    target: TargetJson,
    #[serde(skip_serializing_if = "Option::is_none")]
    closest: Option<ClosestJson<'a>>,
}

/// The JSON object: the `hb solve` object plus `target` (and `closest` when a goal is out of
/// reach).
pub fn json(r: &TargetReport) -> Result<String, serde_json::Error> {
    let object = TargetObject {
        solve: SolveObject(&r.solve),
        target: TargetJson {
            free: one_or_list(r.free.iter().map(|f| f.0.clone()).collect()),
            value: one_or_list(r.free.iter().map(|f| f.1).collect()),
            output: one_or_list(r.goals.iter().map(|g| g.0.clone()).collect()),
            goal: one_or_list(r.goals.iter().map(|g| g.1).collect()),
            reached: one_or_list(r.goals.iter().map(|g| g.2).collect()),
        },
        closest: r.closest.as_ref().map(|c| ClosestJson {
            free: &c.free,
            output: &c.output,
            goal: c.goal,
            range: [c.range.0, c.range.1],
            parameter: c.parameter,
            value: c.value,
            seen: [c.seen.0, c.seen.1],
        }),
    };
    json::pretty(&object)
}

/// The solve table followed by the target lines.
pub fn table(r: &TargetReport) -> String {
    let mut out = table::solve(&r.solve);
    // `write!` into a String cannot fail.
    let free: Vec<String> = r
        .free
        .iter()
        .map(|(n, v)| format!("{n} = {}", num(*v)))
        .collect();
    let goals: Vec<String> = r
        .goals
        .iter()
        .map(|(n, goal, reached)| {
            format!(
                "{n} = {} (goal {})",
                num(*reached),
                hb_cli::number::exact(*goal)
            )
        })
        .collect();
    let verb = if r.solve.converged {
        "gives"
    } else {
        "NOT converged; last iterate gives"
    };
    let _ = writeln!(
        out,
        "\ntarget: {} {verb} {}",
        free.join(", "),
        goals.join(", ")
    );
    if let Some(c) = &r.closest {
        let _ = writeln!(out, "{}", c.sentence());
    }
    out
}

/// The solve CSV with rows `free` (the free parameters), `goal` and `reached` (per output).
pub fn csv(r: &TargetReport) -> String {
    let mut out = csv::solve(&r.solve);
    for (n, v) in &r.free {
        let _ = writeln!(out, "{},,free,{v}", field(n));
    }
    for (n, goal, reached) in &r.goals {
        let _ = writeln!(out, "{},,goal,{goal}", field(n));
        let _ = writeln!(out, "{},,reached,{reached}", field(n));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers() {
        assert_eq!(short(1.21723), "1.2172");
        assert_eq!(short(6.0), "6");
        assert_eq!(short(-0.00001), "-1.0000e-5");
        assert_eq!(short(0.0), "0");
    }
}
