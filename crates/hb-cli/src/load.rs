//! Loading a spec: read the file, parse it ([`crate::spec`]), check its meaning against the
//! system, apply the command-line overrides, and turn it into an [`HbProblem`] with a guess.
//!
//! Every error names the file, line and column of the offending key or value (from toml's
//! spans) and what was expected. Errors about a flag (`--set`, `--harmonics`, ...) point at
//! the spec's `[system]` declaration, the context the flag is checked against.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use hb_core::resources::{
    estimate, format_bytes, machine_memory, parse_size, ComponentKind, Workload, GIB,
};
use hb_core::spectral::basis::{Coefficient, MAX_HARMONICS, MAX_SAMPLES};
use hb_core::{
    ContinuationOptions, Dynamics, FrequencyKind, HarmonicSelection, HbError, HbProblem,
    NewtonOptions, Output, SpectralBasis,
};
use toml::Spanned;

use hb_systems::equations::{EquationError, EquationSystem, Location};

use crate::assignment::Assignment;
use crate::error::CliError;
use crate::source::SourceFile;
use crate::spec::{
    AxisSpec, ContinuationSpec, FrequencySpec, HarmonicsSpec, Key, OneOrMany, SelectionSpec,
    SimulateSpec, SolveSpec, Spec, StateGuess, SweepSpec, SystemSpec, TargetSpec,
};

/// The most values an axis of `[sweep]` may have.
pub const MAX_SWEEP_COUNT: usize = 100_000;

/// The environment variable that sets the memory limit of a computation: a number of bytes
/// or a size such as `8GiB` or `512MiB` ([`hb_core::resources::parse_size`]). Without it the
/// limit is half the machine's memory (`MemTotal` of `/proc/meminfo`), or 8 GiB when that
/// cannot be read. A spec whose estimated memory exceeds it is refused (exit 2) unless
/// `--force` is given.
pub const MEMORY_LIMIT_ENV: &str = "HB_MEMORY_LIMIT";

/// The memory limit used when the machine's memory cannot be read.
pub const FALLBACK_MEMORY_LIMIT: u64 = 8 * GIB;

/// The memory limit of a computation, with where it comes from (for messages).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// The limit in bytes.
    pub bytes: u64,
    /// Where it comes from, e.g. `half this machine's memory`.
    pub origin: String,
}

/// The memory limit: [`MEMORY_LIMIT_ENV`] if set, else half of the machine's memory, else
/// [`FALLBACK_MEMORY_LIMIT`]. An unreadable value of the variable is a usage error.
pub fn memory_limit() -> Result<MemoryLimit, CliError> {
    if let Some(value) = std::env::var_os(MEMORY_LIMIT_ENV) {
        let text = value.to_string_lossy();
        return match parse_size(&text) {
            Some(bytes) => Ok(MemoryLimit {
                bytes,
                origin: format!("set by {MEMORY_LIMIT_ENV}"),
            }),
            None => Err(CliError::Usage(format!(
                "{MEMORY_LIMIT_ENV}={text}: expected a number of bytes or a size such as 8GiB \
                 or 512MiB"
            ))),
        };
    }
    Ok(match machine_memory() {
        Some(total) => MemoryLimit {
            bytes: total / 2,
            origin: "half this machine's memory".to_string(),
        },
        None => MemoryLimit {
            bytes: FALLBACK_MEMORY_LIMIT,
            origin: "the default, as this machine's memory is unknown".to_string(),
        },
    })
}

/// Values with the spans they were written at.
type Entries<T> = Vec<(T, Range<usize>)>;

/// The entries of a one-or-many value with their spans (a single value has the whole span).
fn one_or_many<T: Clone>(v: &Spanned<OneOrMany<T>>) -> Entries<T> {
    match v.get_ref() {
        OneOrMany::One(x) => vec![(x.clone(), v.span())],
        OneOrMany::Many(xs) => xs.iter().map(|x| (x.get_ref().clone(), x.span())).collect(),
    }
}

/// What the command line adds to or overrides in a spec.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// `--set NAME=VALUE`, in order (a later one wins).
    pub set: Vec<Assignment>,
    /// `--harmonics H`.
    pub harmonics: Option<usize>,
    /// `--periods N` (simulate).
    pub periods: Option<usize>,
    /// `--free P` (target; repeatable).
    pub free: Vec<String>,
    /// `--output NAME` (target; repeatable).
    pub output: Vec<String>,
    /// `--value V` (target; repeatable).
    pub value: Vec<f64>,
    /// `--force`: skip the memory check ([`MEMORY_LIMIT_ENV`]).
    pub force: bool,
}

/// Which command the spec is loaded for: decides which sections must be present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// `hb solve`.
    Solve,
    /// `hb continue`: needs `[continuation]`.
    Continue,
    /// `hb simulate`.
    Simulate,
    /// `hb validate`.
    Validate,
    /// `hb target`: needs `free`, `output` and `value` from `[target]` or flags.
    Target,
    /// `hb sweep`: needs `[sweep]`.
    Sweep,
}

impl Purpose {
    /// Every command a spec can be loaded for (the fuzz target and its regression test load
    /// each input for all of them).
    pub const ALL: [Purpose; 6] = [
        Purpose::Solve,
        Purpose::Continue,
        Purpose::Simulate,
        Purpose::Validate,
        Purpose::Target,
        Purpose::Sweep,
    ];
}

/// `[continuation]`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Continuation {
    /// The parameter continued in.
    pub parameter: String,
    /// Start value.
    pub from: f64,
    /// End value.
    pub to: f64,
    /// Initial step, if given.
    pub step: Option<f64>,
    /// Smallest step, if given.
    pub min_step: Option<f64>,
    /// Largest step, if given.
    pub max_step: Option<f64>,
    /// Point cap, if given.
    pub max_points: Option<usize>,
}

/// `[target]` merged with `--free/--output/--value`, checked: for `hb target` the three lists
/// are complete and of equal length (one entry per goal); otherwise they may be empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The parameters set free.
    pub free: Vec<String>,
    /// The outputs to match.
    pub output: Vec<String>,
    /// The demanded output values.
    pub value: Vec<f64>,
    /// First guesses of the free parameters (empty, or one per free parameter).
    pub guess: Vec<f64>,
    /// `[target] range = [a, b]`: where to look for the closest reachable value.
    pub range: Option<(f64, f64)>,
}

/// One checked axis of `[sweep]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxis {
    /// The parameter.
    pub parameter: String,
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
    /// The number of values (at least 1).
    pub count: usize,
}

/// `[sweep]`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The row axis.
    pub rows: SweepAxis,
    /// The column axis, if any.
    pub columns: Option<SweepAxis>,
    /// The outputs (valid output names of the system).
    pub outputs: Vec<String>,
}

/// `[simulate]` merged with `--periods`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulate {
    /// Forcing periods integrated, if given.
    pub periods: Option<usize>,
    /// Initial values by state index (others start at 0).
    pub initial: Vec<(usize, f64)>,
    /// For autonomous systems: the time span, if given.
    pub span: Option<f64>,
}

/// A checked spec with the system it names; [`Loaded::problem`] builds the HB problem.
pub struct Loaded {
    /// The spec file.
    pub source: SourceFile,
    /// The system.
    pub system: Box<dyn Dynamics>,
    /// Final parameter values (defaults, then `[parameters]`, then `--set`), system order.
    pub parameters: Vec<(String, f64)>,
    /// The harmonic count `H`.
    pub harmonics: usize,
    /// The sample count, if set.
    pub samples: Option<usize>,
    /// Selections set by `[harmonics] select`, by state index.
    pub selections: Vec<(usize, HarmonicSelection)>,
    /// Newton's options.
    pub newton: NewtonOptions,
    /// The starting coefficients from `[solve] guess` (`None`: zero).
    pub guess: Option<Vec<f64>>,
    /// An autonomous system's frequency guess.
    pub frequency_guess: Option<f64>,
    /// `[continuation]`, if present.
    pub continuation: Option<Continuation>,
    /// `[target]` with its flags, if any.
    pub target: Option<Target>,
    /// `[sweep]`, if any.
    pub sweep: Option<Sweep>,
    /// `[simulate]` with its flags, if any.
    pub simulate: Option<Simulate>,
    /// Things ignored or worth knowing, for stderr.
    pub warnings: Vec<String>,
    /// Where a non-finite value of the system is reported: each state's equation (a
    /// user-defined system) or, for a builtin, `[parameters]` (else `[system]`).
    blame: Blame,
}

/// Spans for errors found after loading (non-finite values of the system).
#[derive(Clone, Debug, Default)]
struct Blame {
    /// `[parameters]` or, without it, `[system]`.
    fallback: Range<usize>,
    /// A user-defined system's equation string per state.
    equations: Vec<(String, Range<usize>)>,
}

impl Loaded {
    /// Maps an hb-core error of solving this spec: a non-finite value of `f` or `df/dx` is
    /// bad input (exit 2) at the equation of the state that produced it (a user-defined
    /// system) or at `[parameters]` (a builtin), because it comes from the equations and
    /// parameters given, e.g. `log` of a negative parameter or a division by zero; anything
    /// else as [`CliError::from_core`].
    pub fn core_error(&self, e: HbError) -> CliError {
        match e {
            HbError::NonFinite {
                what,
                state,
                sample,
                time,
            } => {
                let span = self
                    .blame
                    .equations
                    .iter()
                    .find(|(n, _)| *n == state)
                    .map_or(&self.blame.fallback, |(_, r)| r);
                let what = if what == "f" {
                    "the right-hand side"
                } else {
                    "the Jacobian (a derivative)"
                };
                CliError::at(
                    &self.source,
                    span,
                    format!(
                        "{what} of state `{state}` is not finite (NaN or infinite) at time sample \
                         {sample} (t = {time}) of the starting orbit: check its equation and the \
                         parameters (log or sqrt of a negative number, a division by zero, an \
                         overflow, ...)"
                    ),
                )
            }
            other => CliError::from_core(&self.source.name, other),
        }
    }

    /// The HB problem of this spec (with the `[frequency] guess` of an autonomous system).
    pub fn problem(&self) -> Result<HbProblem<'_>, CliError> {
        let p = build_problem(self.system.as_ref(), self, &self.source.name)?;
        match self.frequency_guess {
            Some(w) if p.is_autonomous() => p
                .with_frequency_guess(w)
                .map_err(|e| CliError::from_core(&self.source.name, e)),
            _ => Ok(p),
        }
    }
}

fn build_problem<'a>(
    system: &'a dyn Dynamics,
    spec: &Loaded,
    file: &str,
) -> Result<HbProblem<'a>, CliError> {
    build_problem_from(
        system,
        &spec.parameters,
        spec.harmonics,
        spec.samples,
        &spec.selections,
        &spec.newton,
        file,
    )
}

fn build_problem_from<'a>(
    system: &'a dyn Dynamics,
    parameters: &[(String, f64)],
    harmonics: usize,
    samples: Option<usize>,
    selections: &[(usize, HarmonicSelection)],
    newton: &NewtonOptions,
    file: &str,
) -> Result<HbProblem<'a>, CliError> {
    let core = |e| CliError::from_core(file, e);
    let mut p = HbProblem::new(system, harmonics).map_err(core)?;
    for (name, value) in parameters {
        p = p.with_parameter(name, *value).map_err(core)?;
    }
    if let Some(n) = samples {
        p = p.with_samples(n).map_err(core)?;
    }
    let states = system.info().state_names();
    for (i, sel) in selections {
        let name = states.get(*i).map_or("", String::as_str);
        p = p.with_selection(name, sel.clone()).map_err(core)?;
    }
    Ok(p.with_newton(newton.clone()))
}

/// Reads and checks the spec at `path` for `purpose` with the command line's `overrides`.
pub fn load(path: &Path, overrides: &Overrides, purpose: Purpose) -> Result<Loaded, CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: name.clone(),
        source,
    })?;
    load_str(SourceFile::new(name, text), overrides, purpose)
}

/// Like [`load`], from text already in memory.
pub fn load_str(
    source: SourceFile,
    overrides: &Overrides,
    purpose: Purpose,
) -> Result<Loaded, CliError> {
    let spec: Spec = match toml::from_str(&source.text) {
        Ok(spec) => spec,
        Err(e) => {
            let span = e.span().unwrap_or(0..0);
            return Err(CliError::at(&source, &span, e.message().trim_end()));
        }
    };
    let mut loaded = Checker {
        source: &source,
        overrides,
        warnings: Vec::new(),
    }
    .check(&spec, purpose)?;
    loaded.source = source;
    Ok(loaded)
}

/// Where a parameter's value came from, for messages.
#[derive(Clone, Debug)]
enum Origin {
    Default,
    File(Range<usize>),
    Flag,
}

struct Checker<'s> {
    source: &'s SourceFile,
    overrides: &'s Overrides,
    warnings: Vec<String>,
}

/// `a, b, c` for messages.
fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

impl Checker<'_> {
    fn at(&self, span: &Range<usize>, msg: impl Into<String>) -> CliError {
        CliError::at(self.source, span, msg)
    }

    fn check(mut self, spec: &Spec, purpose: Purpose) -> Result<Loaded, CliError> {
        let system_span = spec.system.span();
        let (system, equation_spans) = self.system(spec)?;
        let sys = system.as_ref();
        let blame = Blame {
            fallback: spec
                .parameters
                .as_ref()
                .map_or(system_span.clone(), Spanned::span),
            equations: equation_spans,
        };
        let state_names = sys.info().state_names().to_vec();
        let parameters = self.parameters(spec, sys, &system_span)?;
        let frequency_guess = self.frequency(spec, sys, &system_span, &parameters)?;
        let (harmonics, samples, selections) =
            self.harmonics(spec.harmonics.as_ref(), &state_names, &system_span)?;
        let (newton, guesses) =
            self.solve(spec.solve.as_ref().map(Spanned::get_ref), &state_names)?;

        let values: Vec<(String, f64)> =
            parameters.iter().map(|(n, v, _)| (n.clone(), *v)).collect();
        let names: Vec<String> = values.iter().map(|(n, _)| n.clone()).collect();

        let continuation = match &spec.continuation {
            Some(c) => Some(self.continuation(c.get_ref(), sys, &names)?),
            None => None,
        };
        if purpose == Purpose::Continue && continuation.is_none() {
            return Err(self.at(
                &(0..0),
                "the spec has no [continuation] section, which `hb continue` needs \
                 (parameter, from, to)",
            ));
        }
        let target = self.target(
            spec.target.as_ref(),
            sys,
            &names,
            &system_span,
            purpose == Purpose::Target,
        )?;
        let sweep = match &spec.sweep {
            Some(w) => Some(self.sweep(w.get_ref(), sys, &names)?),
            None => None,
        };
        if purpose == Purpose::Sweep && sweep.is_none() {
            return Err(self.at(
                &(0..0),
                "the spec has no [sweep] section, which `hb sweep` needs (rows = { parameter, \
                 from, to, count }, optional columns = { ... }, outputs = [...])",
            ));
        }
        let simulate = self.simulate(
            spec.simulate.as_ref().map(Spanned::get_ref),
            &state_names,
            &system_span,
        )?;

        // Refuse what cannot fit before anything of the problem's size is allocated.
        if purpose != Purpose::Simulate && !self.overrides.force {
            self.check_memory(
                spec,
                sys,
                purpose,
                (harmonics, samples, &selections),
                &newton,
                continuation.as_ref(),
                target.as_ref(),
                sweep.as_ref(),
                &system_span,
            )?;
        }

        // Build the problem once to learn the basis (and catch anything hb-core rejects).
        let problem = build_problem_from(
            sys,
            &values,
            harmonics,
            samples,
            &selections,
            &newton,
            &self.source.name,
        )?;
        if problem.basis().is_empty() {
            let span = spec
                .harmonics
                .as_ref()
                .map_or(system_span.clone(), Spanned::span);
            return Err(self.at(&span, "the harmonic selections keep no coefficient at all"));
        }
        let guess = self.guess_vector(problem.basis(), &guesses, &state_names);
        drop(problem);

        Ok(Loaded {
            source: SourceFile::new("", ""),
            system,
            parameters: values,
            harmonics,
            samples,
            selections,
            newton,
            guess,
            frequency_guess,
            continuation,
            target,
            sweep,
            simulate,
            warnings: self.warnings,
            blame,
        })
    }

    // ----- memory -----

    /// Estimates the memory `purpose` needs with these sizes ([`hb_core::resources`]) and
    /// refuses it, at `[harmonics] max` (or `samples`, or the `--harmonics` flag), when it
    /// exceeds [`memory_limit`].
    #[allow(clippy::too_many_arguments)]
    fn check_memory(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        purpose: Purpose,
        (harmonics, samples, selections): (usize, Option<usize>, &[(usize, HarmonicSelection)]),
        newton: &NewtonOptions,
        continuation: Option<&Continuation>,
        target: Option<&Target>,
        sweep: Option<&Sweep>,
        system_span: &Range<usize>,
    ) -> Result<(), CliError> {
        let default_points = ContinuationOptions::new(0, 0.0, 1.0).max_points;
        let workload = match purpose {
            Purpose::Continue => Workload::continuation(
                continuation
                    .and_then(|c| c.max_points)
                    .unwrap_or(default_points),
            ),
            Purpose::Target => Workload::target(target.map_or(1, |t| t.free.len()), default_points),
            Purpose::Sweep => match sweep {
                Some(w) => Workload::sweep(
                    w.rows.count,
                    w.columns.as_ref().map_or(1, |c| c.count),
                    w.outputs.len(),
                ),
                None => Workload::sweep(1, 1, 1),
            },
            Purpose::Solve | Purpose::Validate | Purpose::Simulate => Workload::solve(),
        };
        let mut sels: Vec<HarmonicSelection> = (0..sys.info().dim())
            .map(|i| sys.info().hints().harmonics(i))
            .collect();
        for (i, sel) in selections {
            if let Some(s) = sels.get_mut(*i) {
                *s = sel.clone();
            }
        }
        let e = estimate(
            sys,
            harmonics,
            &sels,
            samples,
            newton.linear_solver,
            &workload,
        )
        .map_err(|e| CliError::from_core(&self.source.name, e))?;
        let limit = memory_limit()?;
        if e.total <= limit.bytes {
            return Ok(());
        }
        let table = spec.harmonics.as_ref().map(Spanned::get_ref);
        let max_span = table.and_then(|h| h.max.as_ref()).map(Spanned::span);
        let samples_span = table.and_then(|h| h.samples.as_ref()).map(Spanned::span);
        let points_span = spec
            .continuation
            .as_ref()
            .and_then(|c| c.get_ref().max_points.as_ref())
            .map(Spanned::span);
        let count_span = spec
            .sweep
            .as_ref()
            .map(|w| w.get_ref().rows.get_ref().count.span());
        let largest = e.components.first().map(|c| c.kind);
        let (span, prefix, advice) = match (self.overrides.harmonics, samples_span, max_span) {
            (_, Some(span), _) if largest == Some(ComponentKind::Samples) => {
                (span, String::new(), "lower [harmonics] samples".to_string())
            }
            _ if largest == Some(ComponentKind::Branch) && points_span.is_some() => (
                points_span.unwrap_or_default(),
                String::new(),
                "lower [continuation] max_points".to_string(),
            ),
            _ if largest == Some(ComponentKind::Grid) && count_span.is_some() => (
                count_span.unwrap_or_default(),
                String::new(),
                "lower the [sweep] counts".to_string(),
            ),
            (Some(h), _, _) => (
                system_span.clone(),
                format!("--harmonics {h}: "),
                "lower --harmonics".to_string(),
            ),
            (None, _, Some(span)) => (span, String::new(), "lower [harmonics] max".to_string()),
            (None, _, None) => (
                system_span.clone(),
                String::new(),
                "lower the harmonic count".to_string(),
            ),
        };
        Err(self.at(
            &span,
            format!(
                "{prefix}the problem needs about {} ({}), above the limit of {} ({}); {advice} \
                 or pass --force to run anyway ({MEMORY_LIMIT_ENV} sets the limit)",
                format_bytes(e.total),
                e.breakdown(),
                format_bytes(limit.bytes),
                limit.origin
            ),
        ))
    }

    // ----- [system] -----

    /// The system of `[system]` with, for a user-defined one, the span of each equation.
    #[allow(clippy::type_complexity)]
    fn system(
        &self,
        spec: &Spec,
    ) -> Result<(Box<dyn Dynamics>, Vec<(String, Range<usize>)>), CliError> {
        let s: &SystemSpec = spec.system.get_ref();
        let span = spec.system.span();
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

    /// Checks a user-defined system's pieces and builds it (see the hook below).
    fn user_system(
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
                            "--set {}={}: the user-defined system has no parameter `{}` \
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
                "a user-defined system needs a [frequency] section: `parameter = \"Omega\"` \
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
                                "the frequency parameter `{}` is not defined in [parameters] ({})",
                                p.get_ref(),
                                list(&param_names)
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

    // ----- [parameters] and --set -----

    fn parameters(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        system_span: &Range<usize>,
    ) -> Result<Vec<(String, f64, Origin)>, CliError> {
        let mut params: Vec<(String, f64, Origin)> = sys
            .info()
            .parameters()
            .iter()
            .map(|p| (p.name.clone(), p.default, Origin::Default))
            .collect();
        let names: Vec<String> = params.iter().map(|p| p.0.clone()).collect();
        if let Some(table) = &spec.parameters {
            for (k, v) in table.get_ref() {
                let Some(p) = params.iter_mut().find(|p| p.0 == *k.get_ref()) else {
                    return Err(self.at(
                        &k.span(),
                        format!(
                            "system `{}` has no parameter `{}` (it has: {})",
                            sys.info().name(),
                            k.get_ref(),
                            list(&names)
                        ),
                    ));
                };
                if !v.get_ref().is_finite() {
                    return Err(self.at(
                        &v.span(),
                        format!("parameter `{}` must be finite", k.get_ref()),
                    ));
                }
                p.1 = *v.get_ref();
                p.2 = Origin::File(v.span());
            }
        }
        for a in &self.overrides.set {
            let Some(p) = params.iter_mut().find(|p| p.0 == a.name) else {
                return Err(self.at(
                    system_span,
                    format!(
                        "--set {}={}: system `{}` has no parameter `{}` (it has: {})",
                        a.name,
                        a.value,
                        sys.info().name(),
                        a.name,
                        list(&names)
                    ),
                ));
            };
            p.1 = a.value;
            p.2 = Origin::Flag;
        }
        Ok(params)
    }

    // ----- [frequency] -----

    /// Checks `[frequency]` against the system; returns an autonomous frequency guess.
    fn frequency(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        system_span: &Range<usize>,
        params: &[(String, f64, Origin)],
    ) -> Result<Option<f64>, CliError> {
        let f = spec.frequency.as_ref().map(Spanned::get_ref);
        match sys.info().frequency() {
            FrequencyKind::Parameter(i) => {
                let Some((pname, value, origin)) = params.get(i) else {
                    return Err(self.at(
                        system_span,
                        format!(
                            "system `{}` names a frequency parameter it does not have",
                            sys.info().name()
                        ),
                    ));
                };
                if let Some(f) = f {
                    if let Some(p) = &f.parameter {
                        if p.get_ref() != pname {
                            return Err(self.at(
                                &p.span(),
                                format!(
                                    "system `{}` is forced at the frequency parameter `{pname}`; \
                                     expected parameter = \"{pname}\" or no `parameter`",
                                    sys.info().name()
                                ),
                            ));
                        }
                    }
                    if let Some(a) = &f.autonomous {
                        if *a.get_ref() {
                            return Err(self.at(
                                &a.span(),
                                format!(
                                    "system `{}` is forced (at `{pname}`), not autonomous",
                                    sys.info().name()
                                ),
                            ));
                        }
                    }
                    if let Some(g) = &f.guess {
                        return Err(self.at(
                            &g.span(),
                            format!(
                                "a frequency `guess` is for autonomous systems; `{}` is forced at \
                                 `{pname}` (set its value in [parameters])",
                                sys.info().name()
                            ),
                        ));
                    }
                }
                if !(*value > 0.0 && value.is_finite()) {
                    let msg = format!("the base frequency `{pname}` must be positive, got {value}");
                    return Err(match origin {
                        Origin::File(span) => self.at(span, msg),
                        Origin::Flag => {
                            self.at(system_span, format!("--set {pname}={value}: {msg}"))
                        }
                        Origin::Default => self.at(system_span, msg),
                    });
                }
                Ok(None)
            }
            FrequencyKind::Autonomous => {
                let Some(f) = f else { return Ok(None) };
                if let Some(p) = &f.parameter {
                    return Err(self.at(
                        &p.span(),
                        format!(
                            "system `{}` is autonomous: its frequency is an unknown, not a parameter",
                            sys.info().name()
                        ),
                    ));
                }
                if let Some(a) = &f.autonomous {
                    if !*a.get_ref() {
                        return Err(self.at(
                            &a.span(),
                            format!("system `{}` is autonomous", sys.info().name()),
                        ));
                    }
                }
                match &f.guess {
                    Some(g) if !(*g.get_ref() > 0.0 && g.get_ref().is_finite()) => Err(self.at(
                        &g.span(),
                        format!("the frequency guess must be positive, got {}", g.get_ref()),
                    )),
                    Some(g) => Ok(Some(*g.get_ref())),
                    None => Ok(None),
                }
            }
        }
    }

    // ----- [harmonics] -----

    #[allow(clippy::type_complexity)]
    fn harmonics(
        &self,
        h: Option<&Spanned<HarmonicsSpec>>,
        states: &[String],
        system_span: &Range<usize>,
    ) -> Result<(usize, Option<usize>, Vec<(usize, HarmonicSelection)>), CliError> {
        let range = format!("between 1 and {MAX_HARMONICS}");
        let spec = h.map(Spanned::get_ref);
        let harmonics = match (self.overrides.harmonics, spec.and_then(|s| s.max.as_ref())) {
            (Some(n), _) => {
                if n == 0 || n > MAX_HARMONICS {
                    return Err(self.at(
                        system_span,
                        format!("--harmonics {n}: the harmonic count H must be {range}"),
                    ));
                }
                n
            }
            (None, Some(max)) => {
                let n = *max.get_ref();
                if n == 0 || n > MAX_HARMONICS {
                    return Err(self.at(
                        &max.span(),
                        format!("the harmonic count H (`max`) must be {range}, got {n}"),
                    ));
                }
                n
            }
            (None, None) => {
                let span = h.map_or(system_span.clone(), Spanned::span);
                return Err(self.at(
                    &span,
                    "the harmonic count is not given: set `max = H` in [harmonics] or pass --harmonics H",
                ));
            }
        };
        let samples = match spec.and_then(|s| s.samples.as_ref()) {
            Some(n) if *n.get_ref() < 2 * harmonics + 1 => {
                let from_flag = if self.overrides.harmonics.is_some() {
                    " (H from --harmonics)"
                } else {
                    ""
                };
                return Err(self.at(
                    &n.span(),
                    format!(
                        "{} samples cannot resolve H = {harmonics}{from_flag}: at least 2H + 1 = {} \
                         are needed",
                        n.get_ref(),
                        2 * harmonics + 1
                    ),
                ));
            }
            Some(n) if *n.get_ref() > MAX_SAMPLES => {
                return Err(self.at(
                    &n.span(),
                    format!(
                        "`samples` must be at most {MAX_SAMPLES}, got {}",
                        n.get_ref()
                    ),
                ));
            }
            Some(n) => Some(*n.get_ref()),
            None => None,
        };
        let mut selections = Vec::new();
        if let Some(select) = spec.and_then(|s| s.select.as_ref()) {
            for (k, v) in select {
                let i = self.state_index(k, states)?;
                let sel = match v.get_ref() {
                    SelectionSpec::Named(name) => {
                        HarmonicSelection::from_name(name).ok_or_else(|| {
                            self.at(
                                &v.span(),
                                format!(
                                    "unknown selection \"{name}\", expected \"all\", \"even\", \"odd\" \
                                     or a list of harmonic indices like [0, 2, 4]"
                                ),
                            )
                        })?
                    }
                    SelectionSpec::List(ks) => {
                        if ks.is_empty() {
                            return Err(self.at(
                                &v.span(),
                                "an empty list keeps no harmonic; list at least one k (0 is the mean)",
                            ));
                        }
                        if let Some(bad) = ks.iter().find(|&&q| q > MAX_HARMONICS) {
                            return Err(self.at(
                                &v.span(),
                                format!("harmonic index {bad} is above the limit {MAX_HARMONICS}"),
                            ));
                        }
                        HarmonicSelection::List(ks.clone())
                    }
                };
                selections.push((i, sel));
            }
        }
        Ok((harmonics, samples, selections))
    }

    fn state_index(&self, key: &Key, states: &[String]) -> Result<usize, CliError> {
        states
            .iter()
            .position(|s| s == key.get_ref())
            .ok_or_else(|| {
                self.at(
                    &key.span(),
                    format!(
                        "unknown state `{}`, expected one of: {}",
                        key.get_ref(),
                        list(states)
                    ),
                )
            })
    }

    // ----- [solve] -----

    fn solve(
        &self,
        s: Option<&SolveSpec>,
        states: &[String],
    ) -> Result<(NewtonOptions, Vec<(usize, StateGuess)>), CliError> {
        let mut newton = NewtonOptions::default();
        let mut guesses = Vec::new();
        let Some(s) = s else {
            return Ok((newton, guesses));
        };
        if let Some(t) = &s.tolerance {
            let v = *t.get_ref();
            if !(v > 0.0 && v.is_finite()) {
                return Err(self.at(
                    &t.span(),
                    format!("`tolerance` must be positive, got {v:e}"),
                ));
            }
            newton.tolerance = v;
        }
        if let Some(m) = &s.max_iterations {
            if *m.get_ref() == 0 {
                return Err(self.at(&m.span(), "`max_iterations` must be at least 1"));
            }
            newton.max_iterations = *m.get_ref();
        }
        if let Some(g) = &s.guess {
            for (k, v) in g {
                let i = self.state_index(k, states)?;
                let sg = v.get_ref();
                let all = sg
                    .mean
                    .iter()
                    .chain(sg.cos.iter().flatten())
                    .chain(sg.sin.iter().flatten());
                if all.clone().any(|x| !x.is_finite()) {
                    return Err(self.at(&v.span(), "guess values must be finite"));
                }
                guesses.push((i, sg.clone()));
            }
        }
        Ok((newton, guesses))
    }

    /// The coefficient vector of the `[solve] guess` (`None` when there is none); values for
    /// coefficients the basis does not keep are dropped with a warning.
    fn guess_vector(
        &mut self,
        basis: &SpectralBasis,
        guesses: &[(usize, StateGuess)],
        states: &[String],
    ) -> Option<Vec<f64>> {
        if guesses.is_empty() {
            return None;
        }
        let mut x = vec![0.0; basis.len()];
        for (i, g) in guesses {
            let Some(sb) = basis.states().get(*i) else {
                continue;
            };
            let mut ignored: Vec<String> = Vec::new();
            if let Some(m) = g.mean {
                match sb.index(Coefficient::Mean) {
                    Some(a) => x[sb.offset + a] = m,
                    None if m != 0.0 => ignored.push("mean".into()),
                    None => {}
                }
            }
            for (list, make, label) in [
                (&g.cos, Coefficient::Cos as fn(usize) -> Coefficient, "cos"),
                (&g.sin, Coefficient::Sin as fn(usize) -> Coefficient, "sin"),
            ] {
                for (j, v) in list.iter().flatten().enumerate() {
                    let k = j + 1;
                    match sb.index(make(k)) {
                        Some(a) => x[sb.offset + a] = *v,
                        None if *v != 0.0 => ignored.push(format!("{label}[k={k}]")),
                        None => {}
                    }
                }
            }
            if !ignored.is_empty() {
                self.warnings.push(format!(
                    "{}: the guess of state `{}` sets coefficients its basis does not keep \
                     (H = {}); ignored: {}",
                    self.source.name,
                    states.get(*i).map_or("?", String::as_str),
                    basis.harmonics(),
                    ignored.join(", ")
                ));
            }
        }
        Some(x)
    }

    // ----- [continuation] -----

    fn param_name(
        &self,
        p: &Spanned<String>,
        names: &[String],
        sys: &dyn Dynamics,
    ) -> Result<String, CliError> {
        if names.contains(p.get_ref()) {
            Ok(p.get_ref().clone())
        } else {
            Err(self.at(
                &p.span(),
                format!(
                    "system `{}` has no parameter `{}` (it has: {})",
                    sys.info().name(),
                    p.get_ref(),
                    list(names)
                ),
            ))
        }
    }

    fn positive(&self, v: &Option<Spanned<f64>>, what: &str) -> Result<Option<f64>, CliError> {
        match v {
            Some(s) if !(*s.get_ref() > 0.0 && s.get_ref().is_finite()) => Err(self.at(
                &s.span(),
                format!("`{what}` must be positive and finite, got {}", s.get_ref()),
            )),
            Some(s) => Ok(Some(*s.get_ref())),
            None => Ok(None),
        }
    }

    fn continuation(
        &self,
        c: &ContinuationSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<Continuation, CliError> {
        let parameter = self.param_name(&c.parameter, names, sys)?;
        for (v, what) in [(&c.from, "from"), (&c.to, "to")] {
            if !v.get_ref().is_finite() {
                return Err(self.at(&v.span(), format!("`{what}` must be finite")));
            }
        }
        let (from, to) = (*c.from.get_ref(), *c.to.get_ref());
        if from == to {
            return Err(self.at(&c.to.span(), "`to` must differ from `from`"));
        }
        let is_frequency = matches!(sys.info().frequency(), FrequencyKind::Parameter(i)
            if names.get(i) == Some(&parameter));
        if is_frequency {
            for (v, what) in [(&c.from, "from"), (&c.to, "to")] {
                if *v.get_ref() <= 0.0 {
                    return Err(self.at(
                        &v.span(),
                        format!("`{what}` must be positive: `{parameter}` is the base frequency"),
                    ));
                }
            }
        }
        let step = self.positive(&c.step, "step")?;
        let min_step = self.positive(&c.min_step, "min_step")?;
        let max_step = self.positive(&c.max_step, "max_step")?;
        if let (Some(lo), Some(hi), Some(s)) = (min_step, max_step, &c.max_step) {
            if lo > hi {
                return Err(self.at(
                    &s.span(),
                    format!("`max_step` ({hi}) is below `min_step` ({lo})"),
                ));
            }
        }
        if let (Some(st), Some(s)) = (step, &c.step) {
            if min_step.is_some_and(|lo| st < lo) || max_step.is_some_and(|hi| st > hi) {
                return Err(self.at(
                    &s.span(),
                    "`step` must lie between `min_step` and `max_step`",
                ));
            }
        }
        if let Some(m) = &c.max_points {
            if *m.get_ref() == 0 {
                return Err(self.at(&m.span(), "`max_points` must be at least 1"));
            }
        }
        Ok(Continuation {
            parameter,
            from,
            to,
            step,
            min_step,
            max_step,
            max_points: c.max_points.as_ref().map(|m| *m.get_ref()),
        })
    }

    // ----- [target] and --free/--output/--value -----

    /// One key of `[target]` merged with its repeatable flag: the entries with their spans
    /// (flag entries carry `system_span`) and where the list came from, for messages.
    fn merged<T: Clone>(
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

    /// Checks that `name` is an output of `sys`: one of its own or a generic functional of a
    /// state (`prefix` starts the message, e.g. the flag).
    fn output_name(
        &self,
        name: &str,
        span: &Range<usize>,
        sys: &dyn Dynamics,
        prefix: &str,
    ) -> Result<(), CliError> {
        if Output::parse(name, sys).is_ok() {
            return Ok(());
        }
        let own = hb_core::model::output::names(sys);
        Err(self.at(
            span,
            format!(
                "{prefix}system `{}` has no output `{name}` (its own outputs: {}; for any state \
                 x of {}: mean(x), amplitude(x), harmonic(x, k), rms(x), max(x), min(x))",
                sys.info().name(),
                list(own),
                list(sys.info().state_names())
            ),
        ))
    }

    fn target(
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
        for (n, (f, span)) in free.iter().enumerate() {
            let flag = if free_span.is_none() {
                format!("--free {f}: ")
            } else {
                String::new()
            };
            if !names.contains(f) {
                return Err(self.at(
                    span,
                    format!(
                        "{flag}system `{}` has no parameter `{f}` (it has: {})",
                        sys.info().name(),
                        list(names)
                    ),
                ));
            }
            if free[..n].iter().any(|(g, _)| g == f) {
                return Err(self.at(span, format!("{flag}parameter `{f}` is freed twice")));
            }
        }
        // output: a system output or a generic functional of a state
        for (name, span) in &output {
            let flag = if output_span.is_none() {
                format!("--output {name}: ")
            } else {
                String::new()
            };
            self.output_name(name, span, sys, &flag)?;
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
        if t.is_none() && free.is_empty() && output.is_empty() && value.is_empty() {
            return Ok(None);
        }
        let firsts = |v: Vec<(_, Range<usize>)>| v.into_iter().map(|(x, _)| x).collect();
        Ok(Some(Target {
            free: firsts(free),
            output: firsts(output),
            value: value.into_iter().map(|(x, _)| x).collect(),
            guess: guess.into_iter().map(|(x, _)| x).collect(),
            range,
        }))
    }

    // ----- [sweep] -----

    fn sweep_axis(
        &self,
        a: &Spanned<AxisSpec>,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<SweepAxis, CliError> {
        let axis = a.get_ref();
        let parameter = self.param_name(&axis.parameter, names, sys)?;
        for (v, what) in [(&axis.from, "from"), (&axis.to, "to")] {
            if !v.get_ref().is_finite() {
                return Err(self.at(&v.span(), format!("`{what}` must be finite")));
            }
        }
        let is_frequency = matches!(sys.info().frequency(), FrequencyKind::Parameter(i)
            if names.get(i) == Some(&parameter));
        if is_frequency {
            for (v, what) in [(&axis.from, "from"), (&axis.to, "to")] {
                if *v.get_ref() <= 0.0 {
                    return Err(self.at(
                        &v.span(),
                        format!("`{what}` must be positive: `{parameter}` is the base frequency"),
                    ));
                }
            }
        }
        let count = *axis.count.get_ref();
        if count == 0 || count > MAX_SWEEP_COUNT {
            return Err(self.at(
                &axis.count.span(),
                format!("`count` must be between 1 and {MAX_SWEEP_COUNT}, got {count}"),
            ));
        }
        Ok(SweepAxis {
            parameter,
            from: *axis.from.get_ref(),
            to: *axis.to.get_ref(),
            count,
        })
    }

    fn sweep(
        &self,
        w: &SweepSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<Sweep, CliError> {
        let rows = self.sweep_axis(&w.rows, sys, names)?;
        let columns = match &w.columns {
            Some(c) => {
                let axis = self.sweep_axis(c, sys, names)?;
                if axis.parameter == rows.parameter {
                    return Err(self.at(
                        &c.get_ref().parameter.span(),
                        format!(
                            "`columns` sweeps `{}` like `rows`: choose another parameter",
                            axis.parameter
                        ),
                    ));
                }
                Some(axis)
            }
            None => None,
        };
        if w.outputs.get_ref().is_empty() {
            return Err(self.at(
                &w.outputs.span(),
                format!(
                    "`outputs` must name at least one output (e.g. {})",
                    hb_core::model::output::names(sys)
                        .first()
                        .map_or("\"mean(x)\"".to_string(), |n| format!("\"{n}\""))
                ),
            ));
        }
        let mut outputs = Vec::new();
        for o in w.outputs.get_ref() {
            self.output_name(o.get_ref(), &o.span(), sys, "")?;
            outputs.push(o.get_ref().clone());
        }
        Ok(Sweep {
            rows,
            columns,
            outputs,
        })
    }

    // ----- [simulate] and --periods -----

    fn simulate(
        &self,
        s: Option<&SimulateSpec>,
        states: &[String],
        system_span: &Range<usize>,
    ) -> Result<Option<Simulate>, CliError> {
        let periods = match (self.overrides.periods, s.and_then(|s| s.periods.as_ref())) {
            (Some(0), _) => {
                return Err(self.at(system_span, "--periods 0: at least one period is needed"))
            }
            (Some(n), _) => Some(n),
            (None, Some(p)) if *p.get_ref() == 0 => {
                return Err(self.at(&p.span(), "`periods` must be at least 1"))
            }
            (None, Some(p)) => Some(*p.get_ref()),
            (None, None) => None,
        };
        let mut initial = Vec::new();
        if let Some(init) = s.and_then(|s| s.initial.as_ref()) {
            for (k, v) in init {
                let i = self.state_index(k, states)?;
                if !v.get_ref().is_finite() {
                    return Err(self.at(&v.span(), "initial values must be finite"));
                }
                initial.push((i, *v.get_ref()));
            }
        }
        let span = match s.and_then(|s| s.span.as_ref()) {
            Some(v) if !(v.get_ref().is_finite() && *v.get_ref() > 0.0) => {
                return Err(self.at(&v.span(), "`span` must be a positive, finite time"))
            }
            Some(v) => Some(*v.get_ref()),
            None => None,
        };
        if s.is_none() && periods.is_none() {
            return Ok(None);
        }
        Ok(Some(Simulate {
            periods,
            initial,
            span,
        }))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn load_text(text: &str, o: &Overrides) -> Result<Loaded, CliError> {
        load_str(SourceFile::new("t.toml", text), o, Purpose::Solve)
    }

    fn message(r: Result<Loaded, CliError>) -> String {
        match r {
            Ok(_) => panic!("expected an error"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_builtin_spec_loads() {
        let l = load_text(
            "[system]\nbuiltin = \"sleigh\"\n[parameters]\nA = 2\n[harmonics]\nmax = 2\n\
             select = { u = [0, 2] }\n[solve]\nguess = { w = { cos = [-0.7, 0.5], sin = [0.2] } }\n",
            &Overrides::default(),
        )
        .unwrap();
        assert_eq!(l.harmonics, 2);
        assert_eq!(l.selections, vec![(0, HarmonicSelection::List(vec![0, 2]))]);
        // u: mean, cos2, sin2; w: cos1, sin1 (the cos2 entry is not kept -> a warning)
        assert_eq!(l.guess, Some(vec![0.0, 0.0, 0.0, -0.7, 0.2]));
        assert_eq!(l.warnings.len(), 1);
        assert!(l.problem().is_ok());
    }

    #[test]
    fn a_problem_too_large_for_memory_is_refused_unless_forced() {
        let text = "[system]\nbuiltin = \"duffing\"\n[harmonics]\nmax = 100000\n";
        // Terabytes: above half of any machine's memory (and any sensible HB_MEMORY_LIMIT).
        let m = message(load_text(text, &Overrides::default()));
        assert!(m.starts_with("t.toml:4:7: the problem needs about"), "{m}");
        assert!(m.contains("TiB") && m.contains("--force"), "{m}");
        // Forced, it loads (the basis is small; nothing of the problem's size is built).
        let forced = Overrides {
            force: true,
            ..Overrides::default()
        };
        let l = load_text(text, &forced).unwrap();
        assert_eq!(l.harmonics, 100_000);
        // `hb simulate` does not build the problem: no check.
        let l = load_str(
            SourceFile::new("t.toml", text),
            &Overrides::default(),
            Purpose::Simulate,
        );
        assert!(l.is_ok());
    }

    #[test]
    fn semantic_errors_point_at_the_key() {
        let o = Overrides::default();
        let m = message(load_text(
            "[system]\nbuiltin = \"sleigh\"\n[parameters]\nQ = 1\n",
            &o,
        ));
        assert!(m.starts_with("t.toml:4:1:"), "{m}");
        let m = message(load_text(
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 2\nselect = { z = \"odd\" }\n",
            &o,
        ));
        assert!(m.starts_with("t.toml:5:12:"), "{m}");
        let m = message(load_text(
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 4\nsamples = 8\n",
            &o,
        ));
        assert!(
            m.starts_with("t.toml:5:11:") && m.contains("2H + 1 = 9"),
            "{m}"
        );
        let m = message(load_text(
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = 0\n",
            &o,
        ));
        assert!(m.starts_with("t.toml:4:7:"), "{m}");
    }

    #[test]
    fn user_systems_are_checked_and_built() {
        let o = Overrides::default();
        let base = "[system]\nstates = [\"x\", \"v\"]\nequations = { x = \"v\", v = \"-x\" }\n";
        let m = message(load_text(base, &o));
        assert!(m.contains("[frequency]"), "{m}");
        let m = message(load_text(
            &format!("{base}[parameters]\nw = 1\n[frequency]\nparameter = \"Omega\"\n"),
            &o,
        ));
        assert!(
            m.starts_with("t.toml:7:13:") && m.contains("not defined"),
            "{m}"
        );
        let m = message(load_text(
            &format!("{base}[parameters]\nOmega = 1\n[frequency]\nparameter = \"Omega\"\n"),
            &o,
        ));
        // The system is built; what is missing next is the harmonic count.
        assert!(m.contains("the harmonic count is not given"), "{m}");
        let l = load_text(
            &format!(
                "{base}[parameters]\nOmega = 1\n[frequency]\nparameter = \"Omega\"\n\
                 [harmonics]\nmax = 3\n"
            ),
            &o,
        )
        .unwrap();
        assert_eq!(l.system.info().state_names(), vec!["x", "v"]);
        assert!(l.problem().is_ok());
        // An error in an equation points at that equation's string.
        let m = message(load_text(
            "[system]\nstates = [\"x\", \"v\"]\nequations = { x = \"v\", v = \"-x^^2\" }\n\
             [parameters]\nOmega = 1\n[frequency]\nparameter = \"Omega\"\n[harmonics]\nmax = 3\n",
            &o,
        ));
        assert!(m.starts_with("t.toml:3:28:") && m.contains("`v`"), "{m}");
    }
}
