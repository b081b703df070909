//! [`BranchReport`]: what `hb continue` shows, built point by point as the branch is traced,
//! and its renderings: a readable table, the JSON object of docs/cli.md and a CSV with one row
//! per point (written row by row while the branch is traced).

use std::fmt::Write;

use hb_core::model::output;
use hb_core::{BranchEnd, BranchPoint, Event, HbProblem, Orbit};
use serde::Serialize;

use crate::output::json::{Ordered, StabilityJson};
use crate::output::report::StabilityReport;
use crate::output::table::{complex, fixed, num};

/// One state at one branch point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointState {
    /// The mean.
    pub mean: f64,
    /// The minimum over one period (NaN when not computed: see [`PointReport::new`]).
    pub min: f64,
    /// The maximum over one period (NaN when not computed).
    pub max: f64,
    /// The amplitude of the first kept harmonic `k >= 1` (NaN when none is kept).
    pub amplitude: f64,
}

impl PointState {
    /// State `i` of `orbit`.
    pub fn of(orbit: &Orbit, i: usize) -> Self {
        Self::with_extremes(orbit, i, true)
    }

    /// State `i` of `orbit`, its extremes (an inverse FFT and a Newton refinement of each)
    /// only if `extremes`, NaN otherwise.
    pub fn with_extremes(orbit: &Orbit, i: usize, extremes: bool) -> Self {
        let (min, max) = if extremes {
            orbit.extremes(i)
        } else {
            (f64::NAN, f64::NAN)
        };
        PointState {
            mean: orbit.mean(i),
            min,
            max,
            amplitude: orbit
                .harmonics(i)
                .next()
                .map_or(f64::NAN, |(_, c, s)| c.hypot(s)),
        }
    }
}

/// One point of the branch.
#[derive(Clone, Debug, PartialEq)]
pub struct PointReport {
    /// The continuation parameter's value.
    pub parameter: f64,
    /// The base angular frequency.
    pub frequency: f64,
    /// Hill stability, when computed.
    pub stability: Option<StabilityReport>,
    /// Per state, system order.
    pub states: Vec<PointState>,
    /// Output values, system order.
    pub outputs: Vec<f64>,
    /// Corrector iterations.
    pub iterations: usize,
    /// The orbit's relative spectral tail ([`hb_core::Orbit::tail`]).
    pub tail: f64,
    /// The point's `H` (it grows along a branch with `--harmonics auto`).
    pub harmonics: usize,
}

impl PointReport {
    /// The report of `point` of a branch of `problem`. The states' extremes are computed only
    /// if `extremes` (the JSON and the CSV show them, the table does not: about 5 % of a
    /// branch without stability at H = 7 went into extremes that nothing printed).
    pub fn new(problem: &HbProblem<'_>, point: &BranchPoint, extremes: bool) -> Self {
        let (orbit, p) = (&point.orbit, &point.parameters);
        let system = problem.system();
        let states = (0..orbit.dim())
            .map(|i| PointState::with_extremes(orbit, i, extremes))
            .collect();
        let outputs = (0..output::names(system).len())
            .map(|k| output::system_output(system, k, orbit, p))
            .collect();
        Self {
            parameter: point.parameter,
            frequency: orbit.omega(),
            stability: point.stability.as_ref().map(StabilityReport::new),
            states,
            outputs,
            iterations: point.iterations,
            tail: orbit.tail(),
            harmonics: orbit.basis().harmonics(),
        }
    }

    /// Whether the point is stable (`None` when stability was not computed).
    pub fn stable(&self) -> Option<bool> {
        self.stability.as_ref().map(|s| s.stable)
    }
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventReport {
    /// `fold`, `period_doubling`, `neimark_sacker` or `branch_point`.
    pub kind: &'static str,
    /// The parameter value.
    pub parameter: f64,
    /// The index of the branch point just before it.
    pub point: usize,
    /// The base frequency there.
    pub frequency: f64,
    /// The critical multiplier `(re, im)`, if known.
    pub multiplier: Option<(f64, f64)>,
}

impl EventReport {
    /// The report of hb-core's event.
    pub fn new(e: &Event) -> Self {
        Self {
            kind: e.kind.name(),
            parameter: e.parameter,
            point: e.point,
            frequency: e.orbit.omega(),
            multiplier: e.multiplier.map(|m| (m.re, m.im)),
        }
    }
}

/// Why the branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum EndReport {
    /// It reached the end of the interval.
    ReachedEnd,
    /// It turned back and left the interval through `from`.
    LeftThroughStart,
    /// Its cycle shrank onto an equilibrium at a Hopf point, at this parameter value.
    Hopf(f64),
    /// `max_points` points were computed.
    PointBudget,
    /// The step fell below `min_step` at this parameter value.
    StepTooSmall(f64),
    /// The run was stopped (an output file could not be written).
    Stopped,
    /// Ctrl-C ended the run (`--resume` goes on from the journal).
    Interrupted,
    /// hb-core reported an error after these points.
    Failed(String),
}

impl EndReport {
    /// hb-core's reason.
    pub fn new(end: &BranchEnd) -> Self {
        match end {
            BranchEnd::ReachedEnd => EndReport::ReachedEnd,
            BranchEnd::LeftThroughStart => EndReport::LeftThroughStart,
            BranchEnd::Hopf(v) => EndReport::Hopf(*v),
            BranchEnd::PointBudget => EndReport::PointBudget,
            BranchEnd::StepTooSmall(v) => EndReport::StepTooSmall(*v),
            BranchEnd::Stopped => EndReport::Stopped,
        }
    }

    /// A short machine-readable name.
    pub fn name(&self) -> &'static str {
        match self {
            EndReport::ReachedEnd => "reached_end",
            EndReport::LeftThroughStart => "left_through_start",
            EndReport::Hopf(_) => "hopf",
            EndReport::PointBudget => "point_budget",
            EndReport::StepTooSmall(_) => "step_too_small",
            EndReport::Stopped => "stopped",
            EndReport::Interrupted => "interrupted",
            EndReport::Failed(_) => "failed",
        }
    }

    /// A sentence for people.
    pub fn describe(&self, parameter: &str) -> String {
        match self {
            EndReport::ReachedEnd => "reached the end of the interval".to_string(),
            EndReport::LeftThroughStart => {
                "turned back and left the interval through `from`".to_string()
            }
            EndReport::Hopf(v) => {
                format!(
                    "the cycle shrank onto an equilibrium at a Hopf point, {parameter} = {}",
                    hb_cli::number::exact(*v)
                )
            }
            EndReport::PointBudget => "the point budget (`max_points`) ran out".to_string(),
            EndReport::StepTooSmall(v) => format!(
                "the step fell below `min_step` at {parameter} = {} (the corrector failed)",
                hb_cli::number::exact(*v)
            ),
            EndReport::Stopped => "stopped".to_string(),
            EndReport::Interrupted => "interrupted by Ctrl-C".to_string(),
            EndReport::Failed(msg) => format!("numerical failure: {msg}"),
        }
    }
}

/// The result of `hb continue`.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchReport {
    /// The system name.
    pub system: String,
    /// The continuation parameter.
    pub parameter: String,
    /// Where the branch starts.
    pub from: f64,
    /// Where it should end.
    pub to: f64,
    /// `H`.
    pub harmonics: usize,
    /// Whether the base frequency is an unknown.
    pub autonomous: bool,
    /// State names, system order.
    pub state_names: Vec<String>,
    /// Per state, the first kept harmonic `k >= 1` (the one `amplitude` measures).
    pub first_harmonics: Vec<Option<usize>>,
    /// Output names, system order.
    pub output_names: Vec<String>,
    /// The points, in order along the branch.
    pub points: Vec<PointReport>,
    /// The located events, in order.
    pub events: Vec<EventReport>,
    /// Why it ended.
    pub end: EndReport,
    /// What the result warns of (JSON `warnings`).
    pub warnings: Vec<String>,
}

impl BranchReport {
    /// The largest spectral tail of the points (0 without points).
    pub fn tail(&self) -> f64 {
        self.points.iter().map(|p| p.tail).fold(0.0, f64::max)
    }
}

/// Quotes a CSV field if it needs it (RFC 4180).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A CSV number (shortest round-trip form, exponent for very small or large values): empty
/// when not finite.
pub fn csv_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// The CSV header: `point,parameter,frequency,stable`, per state `NAME_mean`, `NAME_min`,
/// `NAME_max`, `NAME_amplitude`, then one column per output.
pub fn csv_header(states: &[String], outputs: &[String]) -> String {
    let mut cols: Vec<String> = ["point", "parameter", "frequency", "stable"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for s in states {
        for q in ["mean", "min", "max", "amplitude"] {
            cols.push(field(&format!("{s}_{q}")));
        }
    }
    cols.extend(outputs.iter().map(|o| field(o)));
    let mut line = cols.join(",");
    line.push('\n');
    line
}

/// The CSV row of point `index` (`stable` is `true`, `false` or empty when not computed).
pub fn csv_row(index: usize, p: &PointReport) -> String {
    let mut cols = vec![
        index.to_string(),
        csv_num(p.parameter),
        csv_num(p.frequency),
        p.stable().map_or(String::new(), |s| s.to_string()),
    ];
    for s in &p.states {
        cols.extend([s.mean, s.min, s.max, s.amplitude].map(csv_num));
    }
    cols.extend(p.outputs.iter().map(|&v| csv_num(v)));
    let mut line = cols.join(",");
    line.push('\n');
    line
}

/// One state at one point in JSON: `{ mean, min, max, amplitude }`.
#[derive(Serialize)]
pub struct StateJson {
    mean: f64,
    min: f64,
    max: f64,
    amplitude: f64,
}

impl StateJson {
    /// The JSON of `s`.
    pub fn new(s: &PointState) -> Self {
        Self {
            mean: s.mean,
            min: s.min,
            max: s.max,
            amplitude: s.amplitude,
        }
    }
}

#[derive(Serialize)]
struct PointJson<'a> {
    parameter: f64,
    frequency: f64,
    stable: Option<bool>,
    states: Ordered<'a, StateJson>,
    outputs: Ordered<'a, f64>,
    stability: Option<StabilityJson>,
    iterations: usize,
    tail: f64,
    harmonics: usize,
}

#[derive(Serialize)]
struct EventJson {
    kind: &'static str,
    parameter: f64,
    point: usize,
    frequency: f64,
    multiplier: Option<[f64; 2]>,
}

#[derive(Serialize)]
struct EndJson {
    reason: &'static str,
    message: String,
    parameter: Option<f64>,
}

#[derive(Serialize)]
struct BranchJson<'a> {
    system: &'a str,
    parameter: &'a str,
    from: f64,
    to: f64,
    harmonics: usize,
    autonomous: bool,
    points: Vec<PointJson<'a>>,
    events: Vec<EventJson>,
    end: EndJson,
    tail: f64,
    warnings: &'a [String],
}

/// The `hb continue` JSON object (pretty-printed, with a trailing newline).
pub fn json(r: &BranchReport) -> Result<String, serde_json::Error> {
    let states: Vec<Vec<(String, StateJson)>> = r
        .points
        .iter()
        .map(|p| {
            r.state_names
                .iter()
                .zip(&p.states)
                .map(|(n, s)| (n.clone(), StateJson::new(s)))
                .collect()
        })
        .collect();
    let outputs: Vec<Vec<(String, f64)>> = r
        .points
        .iter()
        .map(|p| {
            r.output_names
                .iter()
                .cloned()
                .zip(p.outputs.clone())
                .collect()
        })
        .collect();
    let points = r
        .points
        .iter()
        .zip(&states)
        .zip(&outputs)
        .map(|((p, s), o)| PointJson {
            parameter: p.parameter,
            frequency: p.frequency,
            stable: p.stable(),
            states: Ordered(s),
            outputs: Ordered(o),
            stability: p.stability.as_ref().map(StabilityJson::new),
            iterations: p.iterations,
            tail: p.tail,
            harmonics: p.harmonics,
        })
        .collect();
    let events = r
        .events
        .iter()
        .map(|e| EventJson {
            kind: e.kind,
            parameter: e.parameter,
            point: e.point,
            frequency: e.frequency,
            multiplier: e.multiplier.map(|(re, im)| [re, im]),
        })
        .collect();
    let json = BranchJson {
        system: &r.system,
        parameter: &r.parameter,
        from: r.from,
        to: r.to,
        harmonics: r.harmonics,
        autonomous: r.autonomous,
        points,
        events,
        end: EndJson {
            reason: r.end.name(),
            message: r.end.describe(&r.parameter),
            parameter: r.points.last().map(|p| p.parameter),
        },
        tail: r.tail(),
        warnings: &r.warnings,
    };
    crate::output::json::pretty(&json)
}

/// The readable table: a summary line, one line per point (parameter, frequency, stability,
/// the first kept harmonic's amplitude per state), the events and why the branch ended.
pub fn table(r: &BranchReport) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "{}: branch in {} from {} to {}, H = {}{}: {} points, {} event{}",
        r.system,
        r.parameter,
        r.from,
        r.to,
        r.harmonics,
        if r.autonomous {
            ", frequency solved for"
        } else {
            ""
        },
        r.points.len(),
        r.events.len(),
        if r.events.len() == 1 { "" } else { "s" }
    );
    let pw = r.parameter.len().max(12);
    let labels: Vec<String> = r
        .state_names
        .iter()
        .zip(&r.first_harmonics)
        .map(|(n, k)| match k {
            Some(k) => format!("|{n}|_{k}"),
            None => format!("|{n}|_-"),
        })
        .collect();
    let mut header = format!(
        "\n{:>6}  {:>pw$}  {:>12}  {:>8}",
        "point", r.parameter, "frequency", "stable"
    );
    for l in &labels {
        let _ = write!(header, "  {:>12}", l);
    }
    let _ = writeln!(out, "{header}");
    for (i, p) in r.points.iter().enumerate() {
        let stable = match p.stable() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let _ = write!(
            out,
            "{:>6}  {:>pw$}  {:>12}  {:>8}",
            i,
            num(p.parameter),
            num(p.frequency),
            stable
        );
        for s in &p.states {
            let a = if s.amplitude.is_finite() {
                num(s.amplitude)
            } else {
                "-".to_string()
            };
            let _ = write!(out, "  {:>12}", a);
        }
        out.push('\n');
    }
    if r.events.is_empty() {
        let _ = writeln!(out, "\nevents: none");
    } else {
        let _ = writeln!(out, "\nevents");
        for e in &r.events {
            let mu = e.multiplier.map_or(String::new(), |(re, im)| {
                format!(", multiplier {}", complex(re, im))
            });
            let _ = writeln!(
                out,
                "  {:<16} {} = {}  (after point {}, frequency {}{mu})",
                e.kind,
                r.parameter,
                fixed(e.parameter, 10),
                e.point,
                num(e.frequency)
            );
        }
    }
    let _ = writeln!(out, "\nend: {}", r.end.describe(&r.parameter));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(stable: Option<bool>) -> PointReport {
        PointReport {
            parameter: 1.5,
            frequency: 1.5,
            stability: stable.map(|s| StabilityReport {
                stable: s,
                multipliers: vec![(0.5, 0.1), (0.5, -0.1)],
                trivial: None,
                unstable: 0,
                trusted: None,
            }),
            states: vec![PointState {
                mean: 0.0,
                min: -1.0,
                max: 1.0,
                amplitude: f64::NAN,
            }],
            outputs: vec![2.0],
            iterations: 2,
            tail: 1e-9,
            harmonics: 7,
        }
    }

    #[test]
    fn csv_rows_match_the_header() {
        let header = csv_header(&["x".into()], &["a,b".into()]);
        assert_eq!(
            header,
            "point,parameter,frequency,stable,x_mean,x_min,x_max,x_amplitude,\"a,b\"\n"
        );
        assert_eq!(
            csv_row(3, &point(Some(true))),
            "3,1.5,1.5,true,0.0,-1.0,1.0,,2.0\n"
        );
        assert_eq!(csv_row(0, &point(None)), "0,1.5,1.5,,0.0,-1.0,1.0,,2.0\n");
    }

    #[test]
    fn ends_are_described() {
        assert_eq!(EndReport::StepTooSmall(1.2).name(), "step_too_small");
        assert!(EndReport::StepTooSmall(1.2)
            .describe("Omega")
            .contains("Omega = 1.2"));
        assert_eq!(
            EndReport::new(&BranchEnd::ReachedEnd),
            EndReport::ReachedEnd
        );
    }
}
