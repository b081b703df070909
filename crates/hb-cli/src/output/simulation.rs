//! What `hb simulate` and `hb validate` show: a [`SimulationReport`] built once from hb-core's
//! [`SimulationRun`] and a [`ValidationReport`] from its [`Validation`], with their renderings
//! as a readable table, the JSON objects of docs/cli.md ("JSON keys") and CSV (the samples of a simulation;
//! the comparison of a validation).
//!
//! The validate JSON embeds the solve object ([`SolveObject`]) and the simulate object
//! ([`SimulateObject`]) unchanged, so the three commands share one builder each.

use std::fmt::Write;

use hb_core::time::measure::PeriodMeasures;
use hb_core::time::validation::{SimulationRun, Validation};
use serde::ser::Serializer;
use serde::Serialize;

use crate::output::json::{pretty, HarmonicJson, Ordered, SolveObject};
use crate::output::report::SolveReport;
use crate::output::table::{fixed, num};

/// A simulation, ready to be shown.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationReport {
    /// The system name.
    pub system: String,
    /// Whether the system is autonomous (the period was measured, not given).
    pub autonomous: bool,
    /// The period of the measures (forcing period, or measured).
    pub period: f64,
    /// Forcing periods integrated (0 for autonomous systems).
    pub periods: usize,
    /// The final time.
    pub t_end: f64,
    /// The initial state by name.
    pub initial: Vec<(String, f64)>,
    /// How many of the names are states (the auxiliary quantities follow).
    pub n_states: usize,
    /// The final value of every state and auxiliary quantity.
    pub final_state: Vec<(String, f64)>,
    /// The measures of the last period of every state and auxiliary quantity.
    pub last_period: Vec<(String, PeriodMeasures)>,
    /// The system's simulation outputs over the last period.
    pub outputs: Vec<(String, f64)>,
    /// The last period-to-period change of the state (NaN when not measured).
    pub change: f64,
    /// Whether `--until-steady` was met (`None` when not asked).
    pub steady: Option<bool>,
    /// The `--until-steady` tolerance, if asked.
    pub until_steady: Option<f64>,
    /// What the result warns of (JSON `warnings`).
    pub warnings: Vec<String>,
}

impl SimulationReport {
    /// The report of `run` of system `system` started from `initial` (one value per state).
    pub fn new(
        system: &str,
        autonomous: bool,
        run: &SimulationRun,
        initial: &[f64],
        until_steady: Option<f64>,
    ) -> Self {
        let n_states = run.trajectory.dim;
        Self {
            system: system.to_string(),
            autonomous,
            period: run.period,
            periods: run.periods,
            t_end: run.t_end,
            initial: run
                .names
                .iter()
                .cloned()
                .zip(initial.iter().copied())
                .collect(),
            n_states,
            final_state: run
                .names
                .iter()
                .cloned()
                .zip(run.final_state.iter().copied())
                .collect(),
            last_period: run
                .names
                .iter()
                .cloned()
                .zip(run.last_period.iter().cloned())
                .collect(),
            outputs: run.outputs.clone(),
            change: run.change(),
            steady: run.steady,
            until_steady,
            warnings: Vec::new(),
        }
    }
}

#[derive(Serialize)]
struct MeasuresJson {
    mean: f64,
    min: f64,
    max: f64,
    amplitude: f64,
    harmonics: Vec<HarmonicJson>,
}

impl MeasuresJson {
    fn new(m: &PeriodMeasures) -> Self {
        Self {
            mean: m.mean,
            min: m.min,
            max: m.max,
            amplitude: m.amplitude,
            harmonics: m
                .harmonics
                .iter()
                .map(|&(k, cos, sin)| HarmonicJson::new(k, cos, sin))
                .collect(),
        }
    }
}

#[derive(Serialize)]
struct SimulateJson<'a> {
    system: &'a str,
    periods: usize,
    period: f64,
    t_end: f64,
    initial: Ordered<'a, f64>,
    final_state: Ordered<'a, f64>,
    last_period: Ordered<'a, MeasuresJson>,
    outputs: Ordered<'a, f64>,
    change: f64,
    steady: Option<bool>,
    warnings: &'a [String],
}

/// The `hb simulate` JSON object of a report as a serializable value (also the
/// `"simulation"` object of `hb validate`). Non-finite numbers become `null`.
pub struct SimulateObject<'a>(pub &'a SimulationReport);

impl Serialize for SimulateObject<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = self.0;
        let last: Vec<(String, MeasuresJson)> = r
            .last_period
            .iter()
            .map(|(n, m)| (n.clone(), MeasuresJson::new(m)))
            .collect();
        SimulateJson {
            system: &r.system,
            periods: r.periods,
            period: r.period,
            t_end: r.t_end,
            initial: Ordered(&r.initial),
            final_state: Ordered(&r.final_state),
            last_period: Ordered(&last),
            outputs: Ordered(&r.outputs),
            change: r.change,
            steady: r.steady,
            warnings: &r.warnings,
        }
        .serialize(serializer)
    }
}

/// The `hb simulate` JSON object, pretty-printed with a trailing newline.
pub fn simulate_json(r: &SimulationReport) -> Result<String, serde_json::Error> {
    pretty(&SimulateObject(r))
}

/// Harmonics whose amplitude is at least this fraction of the largest are listed in tables.
const SHOWN: f64 = 1e-9;

/// The readable table of a simulation.
pub fn simulate_table(r: &SimulationReport) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let from = if r.initial.iter().all(|(_, v)| *v == 0.0) {
        "rest".to_string()
    } else {
        r.initial
            .iter()
            .map(|(n, v)| format!("{n} = {}", hb_cli::number::exact(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if r.autonomous {
        let _ = writeln!(
            out,
            "{}: simulated from {from} to t = {}; measured period {}",
            r.system,
            num(r.t_end),
            num(r.period)
        );
    } else {
        let _ = writeln!(
            out,
            "{}: simulated {} periods (T = {}) from {from} to t = {}",
            r.system,
            r.periods,
            num(r.period),
            num(r.t_end)
        );
        let verdict = match (r.steady, r.until_steady) {
            (Some(true), Some(tol)) => format!(" (steady: below {tol:.1e})"),
            (Some(false), Some(tol)) => format!(" (NOT steady: not below {tol:.1e})"),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            "period-to-period change of the state: {:.3e}{verdict}",
            r.change
        );
    }
    let _ = writeln!(
        out,
        "\nlast period (amplitude: half the peak-to-peak range):"
    );
    let width = r
        .last_period
        .iter()
        .map(|(n, _)| n.len())
        .max()
        .unwrap_or(1)
        .max(4);
    let _ = writeln!(
        out,
        "  {:<width$}  {:>14}  {:>14}  {:>14}  {:>14}",
        "", "mean", "min", "max", "amplitude"
    );
    for (i, (name, m)) in r.last_period.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {name:<width$}  {:>14}  {:>14}  {:>14}  {:>14}{}",
            num(m.mean),
            num(m.min),
            num(m.max),
            num(m.amplitude),
            if i >= r.n_states { "  (auxiliary)" } else { "" }
        );
    }
    for (name, m) in r.last_period.iter().take(r.n_states) {
        let largest = m
            .harmonics
            .iter()
            .map(|&(_, c, s)| c.hypot(s))
            .fold(0.0, f64::max);
        let shown: Vec<String> = m
            .harmonics
            .iter()
            .filter(|&&(_, c, s)| largest > 0.0 && c.hypot(s) >= SHOWN * largest)
            .map(|&(k, c, s)| format!("k={k}: cos {} sin {}", num(c), num(s)))
            .collect();
        if !shown.is_empty() {
            let _ = writeln!(out, "  harmonics of {name}: {}", shown.join(", "));
        }
    }
    let finals: Vec<String> = r
        .final_state
        .iter()
        .map(|(n, v)| format!("{n} = {}", num(*v)))
        .collect();
    let _ = writeln!(out, "\nfinal state: {}", finals.join(", "));
    if !r.outputs.is_empty() {
        let outs: Vec<String> = r
            .outputs
            .iter()
            .map(|(n, v)| format!("{n} = {}", fixed(*v, 10)))
            .collect();
        let _ = writeln!(out, "outputs (last period): {}", outs.join(", "));
    }
    out
}

/// The CSV of every sample of `run`: header `t`, then every state and auxiliary quantity.
pub fn samples_csv(run: &SimulationRun) -> String {
    let mut out = String::with_capacity(run.trajectory.times.len() * 16 * (run.names.len() + 1));
    out.push('t');
    for n in &run.names {
        out.push(',');
        out.push_str(&csv_field(n));
    }
    out.push('\n');
    for (t, v) in run.trajectory.times.iter().zip(&run.trajectory.values) {
        let _ = write!(out, "{t}");
        for x in v {
            let _ = write!(out, ",{x}");
        }
        out.push('\n');
    }
    out
}

/// Quotes a CSV field if it needs it (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// HB against a simulation, ready to be shown.
pub struct ValidationReport<'a> {
    /// The harmonic-balance solution.
    pub hb: &'a SolveReport,
    /// The simulation.
    pub simulation: &'a SimulationReport,
    /// hb-core's comparison.
    pub validation: &'a Validation,
}

#[derive(Serialize)]
struct StateComparisonJson {
    hb_mean: f64,
    simulated_mean: f64,
    hb_amplitude: f64,
    simulated_amplitude: f64,
}

#[derive(Serialize)]
struct OutputComparisonJson {
    hb: f64,
    simulated: f64,
    error: f64,
}

#[derive(Serialize)]
struct ValidateJson<'a> {
    hb: SolveObject<'a>,
    simulation: SimulateObject<'a>,
    error: f64,
    states: Ordered<'a, StateComparisonJson>,
    outputs: Ordered<'a, OutputComparisonJson>,
    outputs_error: Ordered<'a, f64>,
    max_pointwise: f64,
    shift: f64,
    warnings: &'a [String],
}

/// The `hb validate` JSON object, pretty-printed with a trailing newline.
pub fn validate_json(r: &ValidationReport<'_>) -> Result<String, serde_json::Error> {
    let v = r.validation;
    let states: Vec<(String, StateComparisonJson)> = v
        .states
        .iter()
        .map(|s| {
            (
                s.name.clone(),
                StateComparisonJson {
                    hb_mean: s.mean.0,
                    simulated_mean: s.mean.1,
                    hb_amplitude: s.amplitude.0,
                    simulated_amplitude: s.amplitude.1,
                },
            )
        })
        .collect();
    let outputs: Vec<(String, OutputComparisonJson)> = v
        .outputs
        .iter()
        .map(|(n, hb, sim, e)| {
            (
                n.clone(),
                OutputComparisonJson {
                    hb: *hb,
                    simulated: *sim,
                    error: *e,
                },
            )
        })
        .collect();
    let errors: Vec<(String, f64)> = v
        .outputs
        .iter()
        .map(|(n, _, _, e)| (n.clone(), *e))
        .collect();
    pretty(&ValidateJson {
        hb: SolveObject(r.hb),
        simulation: SimulateObject(r.simulation),
        error: v.error,
        states: Ordered(&states),
        outputs: Ordered(&outputs),
        outputs_error: Ordered(&errors),
        max_pointwise: v.max_pointwise,
        shift: v.shift,
        warnings: &r.hb.warnings,
    })
}

/// The readable table of a validation.
pub fn validate_table(r: &ValidationReport<'_>) -> String {
    let (hb, sim, v) = (r.hb, r.simulation, r.validation);
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let status = if hb.converged {
        format!("converged in {} iterations", hb.iterations)
    } else {
        "NOT converged".to_string()
    };
    let span = if sim.autonomous {
        format!("to t = {}", num(sim.t_end))
    } else {
        format!("of {} periods", sim.periods)
    };
    let _ = writeln!(
        out,
        "{}: harmonic balance (H = {}, {status}) against a simulation {span}",
        hb.system, hb.harmonics
    );
    if !sim.autonomous {
        let _ = writeln!(
            out,
            "period-to-period change of the simulation: {:.3e}",
            sim.change
        );
    }
    let _ = writeln!(out, "\nerror e (eq. 14, every state): {:.6e}", v.error);
    let width = v
        .states
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(1)
        .max(5);
    let _ = writeln!(
        out,
        "\n  {:<width$}  {:>16}  {:>16}  {:>16}  {:>16}",
        "state", "HB mean", "simulated mean", "HB amplitude", "sim. amplitude"
    );
    for s in &v.states {
        let _ = writeln!(
            out,
            "  {:<width$}  {:>16}  {:>16}  {:>16}  {:>16}",
            s.name,
            fixed(s.mean.0, 10),
            fixed(s.mean.1, 10),
            fixed(s.amplitude.0, 10),
            fixed(s.amplitude.1, 10)
        );
    }
    if !v.outputs.is_empty() {
        let _ = writeln!(out);
        for (n, h, s, e) in &v.outputs {
            let _ = writeln!(
                out,
                "output {n}: HB {}, simulated {}, error {e:.3e}",
                fixed(*h, 10),
                fixed(*s, 10)
            );
        }
    }
    let others: Vec<String> = sim
        .outputs
        .iter()
        .filter(|(n, _)| !v.outputs.iter().any(|o| &o.0 == n))
        .map(|(n, x)| format!("{n} = {}", fixed(*x, 10)))
        .collect();
    if !others.is_empty() {
        let _ = writeln!(out, "simulation only: {}", others.join(", "));
    }
    let shift = if v.shift != 0.0 {
        format!(" (HB orbit shifted by {})", num(v.shift))
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        "max pointwise difference over the last period: {:.3e}{shift}",
        v.max_pointwise
    );
    out
}

/// The CSV of a validation: header `name,quantity,hb,simulation,difference`; per state a
/// `mean` and an `amplitude` row, per compared output an `output` row, and an `error` row
/// (name `e`) and a `max_pointwise` row with only the difference.
pub fn validate_csv(r: &ValidationReport<'_>) -> String {
    let v = r.validation;
    let mut out = String::from("name,quantity,hb,simulation,difference\n");
    for s in &v.states {
        let n = csv_field(&s.name);
        let _ = writeln!(
            out,
            "{n},mean,{},{},{}",
            s.mean.0,
            s.mean.1,
            (s.mean.0 - s.mean.1).abs()
        );
        let _ = writeln!(
            out,
            "{n},amplitude,{},{},{}",
            s.amplitude.0,
            s.amplitude.1,
            (s.amplitude.0 - s.amplitude.1).abs()
        );
    }
    for (n, h, s, e) in &v.outputs {
        let _ = writeln!(out, "{},output,{h},{s},{e}", csv_field(n));
    }
    let _ = writeln!(out, "e,error,,,{}", v.error);
    let _ = writeln!(out, ",max_pointwise,,,{}", v.max_pointwise);
    out
}
