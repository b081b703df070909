//! [`ModesReport`]: what `hb modes` shows, and its renderings: a readable table, the JSON
//! object of docs/cli.md (`mode`, `dof`, `points` with `amplitude`, `frequency`, `damping`,
//! `energy`, `stable`, `states`) and a CSV with one row per point.

use std::fmt::Write;

use hb_core::branch::modes::ModePoint;
use serde::Serialize;

use crate::output::branch::{csv_num, EndReport, PointState, StateJson};
use crate::output::json::Ordered;
use crate::output::table::num;

/// One point of a nonlinear mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ModePointReport {
    /// The amplitude `a` of the chosen dof.
    pub amplitude: f64,
    /// The angular frequency.
    pub frequency: f64,
    /// The modal damping ratio `xi / (2 omega)`.
    pub damping: f64,
    /// The energy at `t = 0`, when defined.
    pub energy: Option<f64>,
    /// Stability, on a conservative structure.
    pub stable: Option<bool>,
    /// Per dof.
    pub states: Vec<PointState>,
    /// Corrector iterations.
    pub iterations: usize,
}

impl ModePointReport {
    /// The report of hb-core's point.
    pub fn new(p: &ModePoint) -> Self {
        Self {
            amplitude: p.amplitude,
            frequency: p.frequency(),
            damping: p.damping(),
            energy: p.energy,
            stable: p.stability.as_ref().map(|s| s.stable),
            states: (0..p.orbit.dim())
                .map(|i| PointState::of(&p.orbit, i))
                .collect(),
            iterations: p.iterations,
        }
    }
}

/// The result of `hb modes`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModesReport {
    /// The system name.
    pub system: String,
    /// The linear mode followed (from 1).
    pub mode: usize,
    /// The dof whose amplitude parameterises the branch.
    pub dof: String,
    /// The linear mode's angular frequency.
    pub linear_frequency: f64,
    /// Whether the structure is conservative (a backbone).
    pub conservative: bool,
    /// `H`.
    pub harmonics: usize,
    /// The amplitude interval.
    pub from: f64,
    /// Where the branch should end.
    pub to: f64,
    /// The dofs.
    pub state_names: Vec<String>,
    /// The points.
    pub points: Vec<ModePointReport>,
    /// Why it ended.
    pub end: EndReport,
}

#[derive(Serialize)]
struct PointJson<'a> {
    amplitude: f64,
    frequency: f64,
    damping: f64,
    energy: Option<f64>,
    stable: Option<bool>,
    states: Ordered<'a, StateJson>,
    iterations: usize,
}

#[derive(Serialize)]
struct EndJson {
    reason: &'static str,
    message: String,
    amplitude: Option<f64>,
}

#[derive(Serialize)]
struct ModesJson<'a> {
    system: &'a str,
    mode: usize,
    dof: &'a str,
    linear_frequency: f64,
    conservative: bool,
    harmonics: usize,
    from: f64,
    to: f64,
    points: Vec<PointJson<'a>>,
    end: EndJson,
}

/// The `hb modes` JSON object (pretty-printed, with a trailing newline).
pub fn json(r: &ModesReport) -> Result<String, serde_json::Error> {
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
    let points = r
        .points
        .iter()
        .zip(&states)
        .map(|(p, s)| PointJson {
            amplitude: p.amplitude,
            frequency: p.frequency,
            damping: p.damping,
            energy: p.energy,
            stable: p.stable,
            states: Ordered(s),
            iterations: p.iterations,
        })
        .collect();
    crate::output::json::pretty(&ModesJson {
        system: &r.system,
        mode: r.mode,
        dof: &r.dof,
        linear_frequency: r.linear_frequency,
        conservative: r.conservative,
        harmonics: r.harmonics,
        from: r.from,
        to: r.to,
        points,
        end: EndJson {
            reason: r.end.name(),
            message: r.end.describe("the amplitude"),
            amplitude: r.points.last().map(|p| p.amplitude),
        },
    })
}

/// The CSV: header `point,amplitude,frequency,damping,energy,stable`, then per dof
/// `NAME_mean`, `NAME_min`, `NAME_max`, `NAME_amplitude`; one row per point.
pub fn csv(r: &ModesReport) -> String {
    let mut out = String::from("point,amplitude,frequency,damping,energy,stable");
    for n in &r.state_names {
        let _ = write!(out, ",{n}_mean,{n}_min,{n}_max,{n}_amplitude");
    }
    out.push('\n');
    for (i, p) in r.points.iter().enumerate() {
        let stable = p.stable.map_or("", |s| if s { "true" } else { "false" });
        let mut cols = vec![
            i.to_string(),
            csv_num(p.amplitude),
            csv_num(p.frequency),
            csv_num(p.damping),
            p.energy.map_or(String::new(), csv_num),
            stable.to_string(),
        ];
        for s in &p.states {
            cols.extend([s.mean, s.min, s.max, s.amplitude].map(csv_num));
        }
        out.push_str(&cols.join(","));
        out.push('\n');
    }
    out
}

/// The readable table: a summary, one line per point and why the branch ended.
pub fn table(r: &ModesReport) -> String {
    let mut out = String::new();
    let kind = if r.conservative {
        "backbone of a conservative structure"
    } else {
        "extended periodic motion of a damped structure"
    };
    let _ = writeln!(
        out,
        "{}: nonlinear mode {} ({kind}), amplitude of {} from {} to {}, H = {}: {} points",
        r.system,
        r.mode,
        r.dof,
        r.from,
        r.to,
        r.harmonics,
        r.points.len()
    );
    let _ = writeln!(
        out,
        "linear mode {}: frequency {}",
        r.mode,
        num(r.linear_frequency)
    );
    let mut header = format!(
        "\n{:>6}  {:>12}  {:>12}  {:>12}  {:>12}  {:>6}",
        "point", "amplitude", "frequency", "damping", "energy", "stable"
    );
    for n in &r.state_names {
        let _ = write!(header, "  {:>12}", format!("max {n}"));
    }
    let _ = writeln!(out, "{header}");
    for (i, p) in r.points.iter().enumerate() {
        let stable = match p.stable {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let _ = write!(
            out,
            "{:>6}  {:>12}  {:>12}  {:>12}  {:>12}  {:>6}",
            i,
            num(p.amplitude),
            num(p.frequency),
            num(p.damping),
            p.energy.map_or("-".to_string(), num),
            stable
        );
        for s in &p.states {
            let _ = write!(out, "  {:>12}", num(s.max));
        }
        out.push('\n');
    }
    let _ = writeln!(out, "\nend: {}", r.end.describe("the amplitude"));
    out
}
