//! `[target]` with `--free`, `--output` and `--value`: the goals of an inverse problem.

use std::ops::Range;

use hb_core::{Dynamics, FrequencyKind, Output};
use toml::Spanned;

use super::{list, Checker};
use crate::error::CliError;
use crate::spec::{OneOrMany, TargetSpec};

/// Values with the spans they were written at.
type Entries<T> = Vec<(T, Range<usize>)>;

/// The entries of a one-or-many value with their spans (a single value has the whole span).
fn one_or_many<T: Clone>(v: &Spanned<OneOrMany<T>>) -> Entries<T> {
    match v.get_ref() {
        OneOrMany::One(x) => vec![(x.clone(), v.span())],
        OneOrMany::Many(xs) => xs.iter().map(|x| (x.get_ref().clone(), x.span())).collect(),
    }
}

/// `[target]` merged with `--free/--output/--value`, checked and resolved: parameters are
/// indices in the system's order and outputs are typed, each with its name as written (for
/// the report). For `hb target` the three lists are complete and of equal length (one entry
/// per goal); otherwise they may be empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The parameters set free: index in the system's order, and name.
    pub free: Vec<(usize, String)>,
    /// The outputs to match, and their names as written.
    pub output: Vec<(Output, String)>,
    /// The demanded output values.
    pub value: Vec<f64>,
    /// First guesses of the free parameters (empty, or one per free parameter).
    pub guess: Vec<f64>,
    /// `[target] range = [a, b]`: where to look for the closest reachable value.
    pub range: Option<(f64, f64)>,
}

impl Checker<'_> {
    /// One key of `[target]` merged with its repeatable flag: the entries with their spans
    /// (flag entries carry `system_span`) and where the list came from, for messages.
    pub(super) fn merged<T: Clone>(
        &self,
        flags: &[T],
        key: Option<&Spanned<OneOrMany<T>>>,
        system_span: &Range<usize>,
    ) -> (Entries<T>, Option<Range<usize>>) {
        if !flags.is_empty() {
            let list = flags
                .iter()
                .map(|v| (v.clone(), system_span.clone()))
                .collect();
            return (list, None);
        }
        match key {
            None => (Vec::new(), None),
            Some(k) => (one_or_many(k), Some(k.span())),
        }
    }
}

impl Checker<'_> {
    pub(super) fn target(
        &self,
        t: Option<&Spanned<TargetSpec>>,
        sys: &dyn Dynamics,
        names: &[String],
        system_span: &Range<usize>,
        required: bool,
    ) -> Result<Option<Target>, CliError> {
        let o = self.overrides;
        let spec = t.map(Spanned::get_ref);
        let (free, free_span) =
            self.merged(&o.free, spec.and_then(|s| s.free.as_ref()), system_span);
        let (output, output_span) =
            self.merged(&o.output, spec.and_then(|s| s.output.as_ref()), system_span);
        let (value, value_span) =
            self.merged(&o.value, spec.and_then(|s| s.value.as_ref()), system_span);
        let (guess, guess_span) =
            self.merged(&[], spec.and_then(|s| s.guess.as_ref()), system_span);
        // free: parameters, each once
        let mut free_indices = Vec::with_capacity(free.len());
        for (n, (f, span)) in free.iter().enumerate() {
            let flag = if free_span.is_none() {
                format!("--free {f}: ")
            } else {
                String::new()
            };
            let Some(index) = names.iter().position(|p| p == f) else {
                return Err(self.at(
                    span,
                    format!(
                        "{flag}system `{}` has no parameter `{f}` (it has: {})",
                        sys.info().name(),
                        list(names)
                    ),
                ));
            };
            if free[..n].iter().any(|(g, _)| g == f) {
                return Err(self.at(span, format!("{flag}parameter `{f}` is freed twice")));
            }
            free_indices.push((index, f.clone()));
        }
        // output: a system output or a generic functional of a state
        let mut outputs = Vec::with_capacity(output.len());
        for (name, span) in &output {
            let flag = if output_span.is_none() {
                format!("--output {name}: ")
            } else {
                String::new()
            };
            outputs.push((self.output_name(name, span, sys, &flag)?, name.clone()));
        }
        for (v, span) in &value {
            if !v.is_finite() {
                let msg = if value_span.is_none() {
                    format!("--value {v}: the value must be finite")
                } else {
                    "`value` must be finite".to_string()
                };
                return Err(self.at(span, msg));
            }
        }
        for (g, span) in &guess {
            if !g.is_finite() {
                return Err(self.at(span, "`guess` must be finite"));
            }
        }
        let range = match spec.and_then(|s| s.range.as_ref()) {
            None => None,
            Some(r) => {
                let ends = r.get_ref();
                if ends.len() != 2 {
                    return Err(self.at(
                        &r.span(),
                        format!(
                            "`range` must be [a, b], two numbers; got {} value(s)",
                            ends.len()
                        ),
                    ));
                }
                for e in ends {
                    if !e.get_ref().is_finite() {
                        return Err(self.at(&e.span(), "`range` ends must be finite"));
                    }
                }
                let (a, b) = (*ends[0].get_ref(), *ends[1].get_ref());
                if a >= b {
                    return Err(self.at(
                        &r.span(),
                        format!("`range` must be [a, b] with a < b, got [{a}, {b}]"),
                    ));
                }
                Some((a, b))
            }
        };
        if required {
            let mut missing = Vec::new();
            if free.is_empty() {
                missing.push("`free` (or --free P)");
            }
            if output.is_empty() {
                missing.push("`output` (or --output NAME)");
            }
            if value.is_empty() {
                missing.push("`value` (or --value V)");
            }
            if !missing.is_empty() {
                let span = t.map_or(0..0, Spanned::span);
                return Err(self.at(
                    &span,
                    format!("`hb target` needs in [target]: {}", missing.join(", ")),
                ));
            }
            // One goal per free parameter: blame the list whose length differs from `free`.
            let describe = |what: &str, flag: &str, n: usize, from_spec: bool| {
                if from_spec {
                    format!("`{what}` has {n} entr{}", if n == 1 { "y" } else { "ies" })
                } else {
                    format!("{flag} is given {n} time{}", if n == 1 { "" } else { "s" })
                }
            };
            let nf = free.len();
            let free_desc = describe("free", "--free", nf, free_span.is_some());
            for (len, what, flag, span) in [
                (output.len(), "output", "--output", &output_span),
                (value.len(), "value", "--value", &value_span),
            ] {
                if len != nf {
                    let blame = span.as_ref().or(free_span.as_ref()).unwrap_or(system_span);
                    return Err(self.at(
                        blame,
                        format!(
                            "{} but {free_desc}: an inverse problem needs one output and one \
                             value per free parameter",
                            describe(what, flag, len, span.is_some())
                        ),
                    ));
                }
            }
            if !guess.is_empty() && guess.len() != nf {
                let blame = guess_span.as_ref().unwrap_or(system_span);
                return Err(self.at(
                    blame,
                    format!(
                        "`guess` has {} entr{} but {free_desc}: give one starting value per free \
                         parameter",
                        guess.len(),
                        if guess.len() == 1 { "y" } else { "ies" }
                    ),
                ));
            }
        }
        // The base frequency must stay positive: a guess for it at or below zero is refused
        // where it is written, not when the solve sets it.
        if let FrequencyKind::Parameter(base) = sys.info().frequency() {
            let at = free_indices.iter().position(|(i, _)| *i == base);
            if let Some((g, span)) = at.and_then(|k| guess.get(k)) {
                if *g <= 0.0 {
                    return Err(self.at(
                        span,
                        format!(
                            "`guess` for `{}` must be positive: it is the base frequency, got {g}",
                            names[base]
                        ),
                    ));
                }
            }
        }
        if t.is_none() && free.is_empty() && output.is_empty() && value.is_empty() {
            return Ok(None);
        }
        Ok(Some(Target {
            free: free_indices,
            output: outputs,
            value: value.into_iter().map(|(x, _)| x).collect(),
            guess: guess.into_iter().map(|(x, _)| x).collect(),
            range,
        }))
    }
}
