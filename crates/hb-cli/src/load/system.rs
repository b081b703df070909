//! `[system]`: a builtin by name, or a user-defined system from `states` and `equations`
//! (with `[parameters]`, `--set` and `[frequency]`, which it needs to be built).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use hb_core::{Dynamics, FrequencyKind};
use toml::Spanned;

use super::{list, Checker};
use crate::error::CliError;
use crate::spec::{FrequencySpec, Key, Spec, SystemSpec};
use hb_systems::equations::{EquationError, EquationSystem, Location};

impl Checker<'_> {
    /// The system of `[system]` with, for a user-defined one, the span of each equation.
    #[allow(clippy::type_complexity)]
    pub(super) fn system(
        &self,
        spec: &Spec,
    ) -> Result<(Box<dyn Dynamics>, Vec<(String, Range<usize>)>), CliError> {
        let s: &SystemSpec = spec.system.get_ref();
        let span = spec.system.span();
        if let Some(dofs) = &s.dofs {
            if s.builtin.is_some() || s.states.is_some() || s.equations.is_some() {
                return Err(self.at(
                    &dofs.span(),
                    "[system] takes `dofs` (a structure) or `builtin` or `states` with `equations`, not several",
                ));
            }
            return Ok((self.mechanical(spec, dofs)?, Vec::new()));
        }
        match (&s.builtin, &s.states, &s.equations) {
            (Some(b), None, None) => hb_systems::builtin(b.get_ref())
                .map(|sys| (sys, Vec::new()))
                .ok_or_else(|| {
                    self.at(
                        &b.span(),
                        format!(
                            "unknown builtin system `{}`, expected one of: {} (see `hb systems`)",
                            b.get_ref(),
                            hb_systems::BUILTINS.join(", ")
                        ),
                    )
                }),
            (Some(b), _, _) => Err(self.at(
                &b.span(),
                "[system] takes either `builtin` or `states` with `equations`, not both",
            )),
            (None, Some(states), Some(equations)) => {
                let spans = equations
                    .get_ref()
                    .iter()
                    .map(|(k, v)| (k.get_ref().clone(), v.span()))
                    .collect();
                Ok((self.user_system(spec, states, equations)?, spans))
            }
            (None, Some(states), None) => Err(self.at(
                &states.span(),
                "a user-defined system needs `equations` next to `states`, e.g. \
                 equations = { x = \"v\", v = \"-x\" }",
            )),
            (None, None, Some(equations)) => Err(self.at(
                &equations.span(),
                "a user-defined system needs `states` next to `equations`, e.g. states = [\"x\", \"v\"]",
            )),
            (None, None, None) => Err(self.at(
                &span,
                "[system] needs `builtin = \"name\"` (see `hb systems`) or `states` with `equations`",
            )),
        }
    }

    /// The parameters of `[parameters]` in document order with `--set` applied, their key
    /// spans, and the frequency rule of `[frequency]`: what a user-defined system or a
    /// structure is built with.
    #[allow(clippy::type_complexity)]
    pub(super) fn declared(
        &self,
        spec: &Spec,
    ) -> Result<
        (
            Vec<(String, f64)>,
            Vec<(String, Range<usize>)>,
            FrequencyKind,
        ),
        CliError,
    > {
        // Parameters: [parameters] in document order, with --set applied.
        let mut params: Vec<(String, f64)> = Vec::new();
        let mut param_spans: Vec<(String, Range<usize>)> = Vec::new();
        if let Some(table) = &spec.parameters {
            let mut entries: Vec<(&Key, &Spanned<f64>)> = table.get_ref().iter().collect();
            entries.sort_by_key(|(k, _)| k.span().start);
            for (k, v) in entries {
                if !v.get_ref().is_finite() {
                    return Err(self.at(
                        &v.span(),
                        format!(
                            "parameter `{}` must be finite, got {}",
                            k.get_ref(),
                            v.get_ref()
                        ),
                    ));
                }
                params.push((k.get_ref().clone(), *v.get_ref()));
                param_spans.push((k.get_ref().clone(), k.span()));
            }
        }
        let param_names: Vec<String> = params.iter().map(|(n, _)| n.clone()).collect();
        for a in &self.overrides.set {
            match params.iter_mut().find(|(n, _)| *n == a.name) {
                Some(p) => p.1 = a.value,
                None => {
                    return Err(self.at(
                        &spec.system.span(),
                        format!(
                            "--set {}={}: the system has no parameter `{}` \
                             (declared in [parameters]: {})",
                            a.name,
                            a.value,
                            a.name,
                            list(&param_names)
                        ),
                    ))
                }
            }
        }
        // Frequency: a parameter of [parameters], or autonomous.
        let Some(freq) = &spec.frequency else {
            return Err(self.at(
                &spec.system.span(),
                "this system needs a [frequency] section: `parameter = \"Omega\"` \
                 (forced at that parameter) or `autonomous = true` (self-excited)",
            ));
        };
        let f: &FrequencySpec = freq.get_ref();
        let autonomous = f.autonomous.as_ref().is_some_and(|a| *a.get_ref());
        let kind = match (&f.parameter, autonomous) {
            (Some(p), false) => {
                let i = param_names
                    .iter()
                    .position(|n| n == p.get_ref())
                    .ok_or_else(|| {
                        self.at(
                            &p.span(),
                            format!(
                                "the frequency parameter `{}` is not defined in [parameters] \
                                 (it defines: {}); add it there, e.g. `{} = 1.0`",
                                p.get_ref(),
                                list(&param_names),
                                p.get_ref()
                            ),
                        )
                    })?;
                FrequencyKind::Parameter(i)
            }
            (Some(p), true) => return Err(self.at(
                &p.span(),
                "[frequency] takes either `parameter` (forced) or `autonomous = true`, not both",
            )),
            (None, true) => FrequencyKind::Autonomous,
            (None, false) => {
                return Err(self.at(
                    &freq.span(),
                    "[frequency] needs `parameter = \"NAME\"` (forced) or `autonomous = true`",
                ))
            }
        };
        Ok((params, param_spans, kind))
    }

    /// Checks a user-defined system's pieces and builds it (see the hook below).
    pub(super) fn user_system(
        &self,
        spec: &Spec,
        states: &Spanned<Vec<Spanned<String>>>,
        equations: &Spanned<BTreeMap<Key, Spanned<String>>>,
    ) -> Result<Box<dyn Dynamics>, CliError> {
        // States: non-empty, unique.
        if states.get_ref().is_empty() {
            return Err(self.at(&states.span(), "`states` must name at least one state"));
        }
        let mut names: Vec<String> = Vec::new();
        for s in states.get_ref() {
            if s.get_ref().trim().is_empty() {
                return Err(self.at(&s.span(), "a state name cannot be empty"));
            }
            if names.contains(s.get_ref()) {
                return Err(self.at(
                    &s.span(),
                    format!("state `{}` is listed twice", s.get_ref()),
                ));
            }
            names.push(s.get_ref().clone());
        }
        // Equations: exactly one per state.
        for key in equations.get_ref().keys() {
            if !names.contains(key.get_ref()) {
                return Err(self.at(
                    &key.span(),
                    format!(
                        "`{}` is not a state; `equations` has one entry per state of `states` ({})",
                        key.get_ref(),
                        list(&names)
                    ),
                ));
            }
        }
        let mut exprs: Vec<(String, String)> = Vec::new();
        for n in &names {
            match equations.get_ref().get(n.as_str()) {
                Some(e) => exprs.push((n.clone(), e.get_ref().clone())),
                None => {
                    return Err(self.at(
                        &equations.span(),
                        format!("no equation for state `{n}` (expected `{n} = \"...\"`)"),
                    ))
                }
            }
        }
        let (params, param_spans, kind) = self.declared(spec)?;
        let name = Path::new(&self.source.name)
            .file_stem()
            .map_or_else(|| "user".to_string(), |s| s.to_string_lossy().into_owned());
        let spans = UserSpans {
            system: spec.system.span(),
            states: states
                .get_ref()
                .iter()
                .map(|s| (s.get_ref().clone(), s.span()))
                .collect(),
            equations: equations
                .get_ref()
                .iter()
                .map(|(k, v)| (k.get_ref().clone(), v.span()))
                .collect(),
            parameters: param_spans,
        };
        build_user_system(self, &spans, name, exprs, params, kind)
    }
}

/// Where the pieces of a user-defined system are in the spec, for its error messages.
struct UserSpans {
    /// `[system]`.
    system: Range<usize>,
    /// Each entry of `states`, by name.
    states: Vec<(String, Range<usize>)>,
    /// Each equation's string value, by state name.
    equations: Vec<(String, Range<usize>)>,
    /// Each key of `[parameters]`, by name.
    parameters: Vec<(String, Range<usize>)>,
}

impl UserSpans {
    fn find<'a>(list: &'a [(String, Range<usize>)], name: &str) -> Option<&'a Range<usize>> {
        list.iter().find(|(n, _)| n == name).map(|(_, r)| r)
    }

    fn equation(&self, state: &str) -> &Range<usize> {
        Self::find(&self.equations, state).unwrap_or(&self.system)
    }

    fn state(&self, name: &str) -> &Range<usize> {
        Self::find(&self.states, name).unwrap_or(&self.system)
    }

    fn parameter(&self, name: &str) -> &Range<usize> {
        Self::find(&self.parameters, name).unwrap_or(&self.system)
    }

    /// The span an [`EquationError`] is about: the equation it names, else the state or
    /// parameter it names, else `[system]`.
    fn of(&self, e: &EquationError) -> &Range<usize> {
        match e.location() {
            Location::Equation { state, .. } => self.equation(state),
            Location::State(name) => self.state(name),
            Location::Parameter(name) => self.parameter(name),
            // A clash involves a parameter unless it is a state named `t`.
            Location::Name(name) => Self::find(&self.parameters, name)
                .or_else(|| Self::find(&self.states, name))
                .unwrap_or(&self.system),
            Location::System | Location::Frequency => &self.system,
        }
    }
}

/// Builds the [`Dynamics`] of a `[system] states = [...]`, `equations = {...}` spec from
/// checked pieces: the system name (the spec's file stem), one `(state, expression)` per
/// state in the order of `states`, the parameters of `[parameters]` in document order with
/// `--set` applied, and the frequency kind (`Parameter(i)` indexes `parameters`). An
/// [`EquationError`] is bad input at the equation (or name) it is about.
fn build_user_system(
    checker: &Checker<'_>,
    spans: &UserSpans,
    name: String,
    exprs: Vec<(String, String)>,
    parameters: Vec<(String, f64)>,
    kind: FrequencyKind,
) -> Result<Box<dyn Dynamics>, CliError> {
    let mut builder = EquationSystem::builder(name).frequency(kind);
    for (state, equation) in exprs {
        builder = builder.state(state, equation);
    }
    for (parameter, default) in parameters {
        builder = builder.parameter(parameter, default);
    }
    match builder.build() {
        Ok(sys) => Ok(Box::new(sys)),
        Err(e) => Err(checker.at(spans.of(&e), e.to_string())),
    }
}
