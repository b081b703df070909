//! `hb systems`: the builtins with their states (and harmonic selections), parameters with
//! defaults and descriptions, outputs and frequency kind.

use std::fmt::Write;

use hb_core::{Dynamics, FrequencyKind, HarmonicSelection};
use serde::Serialize;

use crate::cli::SystemsArgs;
use crate::output::{json, print_stdout, write_file, OutFormat};
use hb_cli::error::CliError;

/// A state's default harmonics: a name or an explicit list.
#[derive(Serialize)]
#[serde(untagged)]
enum SelectionJson {
    Named(&'static str),
    List(Vec<usize>),
}

fn selection(s: &HarmonicSelection) -> SelectionJson {
    match s {
        HarmonicSelection::All => SelectionJson::Named("all"),
        HarmonicSelection::Even => SelectionJson::Named("even"),
        HarmonicSelection::Odd => SelectionJson::Named("odd"),
        HarmonicSelection::List(ks) => SelectionJson::List(ks.clone()),
    }
}

#[derive(Serialize)]
struct StateJson {
    name: String,
    harmonics: SelectionJson,
}

#[derive(Serialize)]
struct ParameterJson {
    name: String,
    default: f64,
    description: String,
}

#[derive(Serialize)]
struct FrequencyJson {
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    parameter: Option<String>,
}

#[derive(Serialize)]
struct SystemJson {
    name: String,
    description: String,
    states: Vec<StateJson>,
    parameters: Vec<ParameterJson>,
    outputs: Vec<String>,
    frequency: FrequencyJson,
}

#[derive(Serialize)]
struct SystemsJson {
    systems: Vec<SystemJson>,
}

fn describe(name: &str, sys: &dyn Dynamics) -> SystemJson {
    let parameters = sys.info().parameters();
    let frequency = match sys.info().frequency() {
        FrequencyKind::Parameter(i) => FrequencyJson {
            kind: "forced",
            parameter: parameters.get(i).map(|p| p.name.clone()),
        },
        FrequencyKind::Autonomous => FrequencyJson {
            kind: "autonomous",
            parameter: None,
        },
    };
    SystemJson {
        name: name.to_string(),
        description: hb_systems::registry::describe(name)
            .unwrap_or_default()
            .to_string(),
        states: sys
            .info()
            .state_names()
            .iter()
            .enumerate()
            .map(|(i, n)| StateJson {
                name: n.clone(),
                harmonics: selection(&sys.info().hints().harmonics(i)),
            })
            .collect(),
        parameters: parameters
            .iter()
            .map(|p| ParameterJson {
                name: p.name.clone(),
                default: p.default,
                description: p.description.clone(),
            })
            .collect(),
        outputs: hb_core::model::output::names(sys).to_vec(),
        frequency,
    }
}

fn all() -> SystemsJson {
    SystemsJson {
        systems: hb_systems::BUILTINS
            .iter()
            .filter_map(|&name| hb_systems::builtin(name).map(|s| describe(name, s.as_ref())))
            .collect(),
    }
}

fn text(list: &SystemsJson) -> String {
    let mut out = String::new();
    // `write!` into a String cannot fail.
    for (n, s) in list.systems.iter().enumerate() {
        if n > 0 {
            out.push('\n');
        }
        let _ = writeln!(out, "{}: {}", s.name, s.description);
        let states: Vec<String> = s
            .states
            .iter()
            .map(|st| match &st.harmonics {
                SelectionJson::Named(h) => format!("{} ({h} harmonics)", st.name),
                SelectionJson::List(ks) => format!("{} (harmonics {ks:?})", st.name),
            })
            .collect();
        let _ = writeln!(out, "  states:     {}", states.join(", "));
        let freq = match &s.frequency.parameter {
            Some(p) => format!("forced, omega = {p}"),
            None => "autonomous (omega is an unknown)".to_string(),
        };
        let _ = writeln!(out, "  frequency:  {freq}");
        let outputs = if s.outputs.is_empty() {
            "none".to_string()
        } else {
            s.outputs.join(", ")
        };
        let _ = writeln!(out, "  outputs:    {outputs}");
        let _ = writeln!(out, "  parameters:");
        let w = s.parameters.iter().map(|p| p.name.len()).max().unwrap_or(1);
        let defaults: Vec<String> = s.parameters.iter().map(|p| p.default.to_string()).collect();
        let dw = defaults.iter().map(String::len).max().unwrap_or(1);
        for (p, d) in s.parameters.iter().zip(&defaults) {
            let _ = writeln!(out, "    {:<w$} = {d:<dw$}  {}", p.name, p.description);
        }
    }
    out
}

/// Runs `hb systems`.
pub fn run(g: &SystemsArgs) -> Result<(), CliError> {
    let list = all();
    if let Some(p) = &g.out {
        if OutFormat::of(p)? != OutFormat::Json {
            return Err(CliError::Usage(format!(
                "--out {}: `hb systems` writes JSON only (a .json file)",
                p.display()
            )));
        }
        write_file(p, &json::pretty(&list)?)?;
    }
    if g.json {
        print_stdout(&json::pretty(&list)?)
    } else {
        print_stdout(&text(&list))
    }
}
