//! Loading a spec: read the file, parse it ([`crate::spec`]), check its meaning against the
//! system, apply the command-line overrides, and turn it into an [`HbProblem`] with a guess.
//!
//! Every error names the file, line and column of the offending key or value (from toml's
//! spans) and what was expected. Errors about a flag (`--set`, `--harmonics`, ...) point at
//! the spec's `[system]` declaration, the context the flag is checked against.
//!
//! One file per section of the spec ([`crate::spec`]), each holding that section's checks:
//! `system.rs` (with the user-defined system's construction), `parameters.rs`,
//! `frequency.rs`, `harmonics.rs`, `solve.rs`, `continuation.rs`, `target.rs`, `sweep.rs`,
//! `simulate.rs`, `modes.rs`, the output names of `[target]` and `[sweep]` (`outputs.rs`) and the memory
//! check (`memory.rs`); this file holds what they share and the order they run in. Sections
//! become hb-core's option types where hb-core has one ([`ContinuationOptions`],
//! [`NewtonOptions`], sweep [`Axis`](hb_core::branch::sweep::Axis) values).

use std::ops::Range;
use std::path::Path;

use hb_core::branch::modes::ModeOptions;
use hb_core::problem::resolve::Resolution;
use hb_core::time::validation::SimulationSetup;
use hb_core::{
    ContinuationOptions, Dynamics, FrequencyKind, HarmonicSelection, HbError, HbProblem,
    NewtonOptions,
};
use toml::Spanned;

use crate::assignment::Assignment;
use crate::error::CliError;
use crate::harmonic_count::HarmonicCount;
use crate::source::SourceFile;
use crate::spec::{Key, Spec};

pub mod continuation;
mod frequency;
mod harmonics;
mod mechanical;
mod memory;
mod modes;
mod outputs;
mod parameters;
mod simulate;
mod solve;
mod sweep;
mod system;
mod target;

pub use simulate::STEADY_CAP;
pub use sweep::{NamedAxis, Sweep, MAX_SWEEP_COUNT};
pub use target::Target;

/// What the command line adds to or overrides in a spec.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// `--set NAME=VALUE`, in order (a later one wins).
    pub set: Vec<Assignment>,
    /// `--harmonics H` or `--harmonics auto`.
    pub harmonics: Option<HarmonicCount>,
    /// `--periods N` (simulate, validate).
    pub periods: Option<usize>,
    /// `--until-steady TOL` (simulate, validate).
    pub until_steady: Option<f64>,
    /// Whether a simulation keeps every sample (`--out FILE.csv` or `--plot` need them);
    /// otherwise only its last periods (simulate, validate).
    pub keep_samples: bool,
    /// `--free P` (target; repeatable).
    pub free: Vec<String>,
    /// `--output NAME` (target; repeatable).
    pub output: Vec<String>,
    /// `--value V` (target; repeatable).
    pub value: Vec<f64>,
    /// `--force`: skip the memory check ([`MEMORY_LIMIT_ENV`](crate::memory::MEMORY_LIMIT_ENV)).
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
    /// `hb modes`: needs `[modes]` and a structure.
    Modes,
}

impl Purpose {
    /// Every command a spec can be loaded for (the fuzz target and its regression test load
    /// each input for all of them).
    pub const ALL: [Purpose; 7] = [
        Purpose::Solve,
        Purpose::Continue,
        Purpose::Simulate,
        Purpose::Validate,
        Purpose::Target,
        Purpose::Sweep,
        Purpose::Modes,
    ];
}

/// A checked spec with the system it names; [`Loaded::problem`] builds the HB problem.
pub struct Loaded {
    /// The spec file.
    pub source: SourceFile,
    /// The system.
    pub system: Box<dyn Dynamics>,
    /// Final parameter values (defaults, then `[parameters]`, then `--set`), system order.
    pub parameters: Vec<(String, f64)>,
    /// The harmonic count `H` (with `auto`, the first one tried).
    pub harmonics: usize,
    /// `Some` when `H` is `auto`: how it is raised.
    pub resolution: Option<Resolution>,
    /// The resolution tolerance: a tail above it is warned of.
    pub tolerance: f64,
    /// The sample count, if set.
    pub samples: Option<usize>,
    /// Selections set by `[harmonics] select`, by state index.
    pub selections: Vec<(usize, HarmonicSelection)>,
    /// Newton's options.
    pub newton: NewtonOptions,
    /// `[solve] stability`: whether a single solve computes its stability (default true).
    pub solve_stability: bool,
    /// The starting coefficients from `[solve] guess` (`None`: zero).
    pub guess: Option<Vec<f64>>,
    /// An autonomous system's frequency guess.
    pub frequency_guess: Option<f64>,
    /// `[continuation]`, if present, as hb-core's options of the branch.
    pub continuation: Option<ContinuationOptions>,
    /// `[continuation] second` with its range, if given (`hb continue --track K`).
    pub second: Option<continuation::SecondAxis>,
    /// `[target]` with its flags, if any.
    pub target: Option<Target>,
    /// `[sweep]`, if any.
    pub sweep: Option<Sweep>,
    /// `[modes]`, if present, as hb-core's options of the nonlinear mode.
    pub modes: Option<ModeOptions>,
    /// `[simulate]` with its flags, as hb-core's setup: always for `hb simulate` and `hb
    /// validate`, else only when the spec has the section.
    pub simulate: Option<SimulationSetup>,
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
        let core = |e| CliError::from_core(&self.source.name, e);
        let system = self.system.as_ref();
        // The basis is built once, from the system's selections with the spec's applied.
        let info = hb_core::balanced_info(system);
        let mut selections = info.hints().selections(info.dim());
        for (i, sel) in &self.selections {
            if let Some(s) = selections.get_mut(*i) {
                *s = sel.clone();
            }
        }
        let mut p = HbProblem::discretised(system, self.harmonics, selections, self.samples)
            .map_err(core)?;
        for (name, value) in &self.parameters {
            p = p.with_parameter(name, *value).map_err(core)?;
        }
        let p = p.with_newton(self.newton.clone());
        match self.frequency_guess {
            Some(w) if p.is_autonomous() => p
                .with_frequency_guess(w)
                .map_err(|e| CliError::from_core(&self.source.name, e)),
            _ => Ok(p),
        }
    }
}

/// Reads and checks the spec at `path` for `purpose` with the command line's `overrides`.
pub fn load(path: &Path, overrides: &Overrides, purpose: Purpose) -> Result<Loaded, CliError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CliError::Read {
        path: name.clone(),
        source,
    })?;
    let text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => {
            // The position of the first byte that is not UTF-8 (the text before it is intact
            // in the lossy copy, so lines and columns are the file's).
            let at = e.utf8_error().valid_up_to();
            let byte = e.as_bytes().get(at).copied().unwrap_or(0);
            let source = SourceFile::new(name, String::from_utf8_lossy(e.as_bytes()));
            return Err(CliError::at(
                &source,
                &(at..at + 1),
                format!("the byte 0x{byte:02X} here is not UTF-8 text: a spec must be UTF-8"),
            ));
        }
    };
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
        kept: None,
    }
    .check(&spec, purpose)?;
    loaded.source = source;
    Ok(loaded)
}

struct Checker<'s> {
    source: &'s SourceFile,
    overrides: &'s Overrides,
    warnings: Vec<String>,
    /// `H` and every state's harmonic selection, once read (outputs are checked against
    /// them).
    kept: Option<(usize, Vec<HarmonicSelection>)>,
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
        // What is balanced (a structure's dofs) and what is integrated in time (every state).
        let state_names = hb_core::balanced_info(sys).state_names();
        let parameters = self.parameters(spec, sys, &system_span)?;
        let frequency_guess = self.frequency(spec, sys, &system_span, &parameters)?;
        let discretisation = self.harmonics(spec.harmonics.as_ref(), state_names, &system_span)?;
        // Every state's selection: the system's, or the spec's where it sets one.
        let balanced = hb_core::balanced_info(sys);
        let mut kept: Vec<HarmonicSelection> = (0..state_names.len())
            .map(|i| balanced.hints().harmonics(i))
            .collect();
        for (i, sel, _) in &discretisation.selections {
            if let Some(s) = kept.get_mut(*i) {
                *s = sel.clone();
            }
        }
        // hb-core checks the harmonic count, the sample count and the selections; a refusal
        // points at the value.
        self.check_discretisation(&discretisation, &kept, sys.info().hints().polynomial_degree)?;
        // A simulation alone does not factor the harmonic-balance Jacobian.
        if purpose != Purpose::Simulate {
            self.frequency_scale(
                spec,
                sys,
                &system_span,
                &parameters,
                discretisation.harmonics,
            )?;
        }
        self.kept = Some((discretisation.harmonics, kept.clone()));
        let (harmonics, samples) = (discretisation.harmonics, discretisation.samples);
        let tolerance = discretisation.tolerance;
        let resolution = discretisation.auto.then(|| Resolution {
            tolerance,
            ..Resolution::default()
        });
        if resolution.is_some() && matches!(purpose, Purpose::Sweep | Purpose::Simulate) {
            self.warnings.push(format!(
                "`auto` harmonics apply to solve, validate, target and continue; this command \
                 uses H = {harmonics} throughout"
            ));
        }
        let selections: Vec<(usize, HarmonicSelection)> = discretisation
            .selections
            .iter()
            .map(|(i, sel, _)| (*i, sel.clone()))
            .collect();

        let (newton, guesses) =
            self.solve(spec.solve.as_ref().map(Spanned::get_ref), state_names)?;
        let solve_stability = spec
            .solve
            .as_ref()
            .and_then(|s| s.get_ref().stability)
            .unwrap_or(true);

        let values: Vec<(String, f64)> =
            parameters.iter().map(|(n, v, _)| (n.clone(), *v)).collect();
        let names: Vec<String> = values.iter().map(|(n, _)| n.clone()).collect();

        let continuation = match &spec.continuation {
            Some(c) => Some(self.continuation(c.get_ref(), sys, &names)?),
            None => None,
        };
        let second = match (&spec.continuation, &continuation) {
            (Some(c), Some(o)) => self.second_axis(c.get_ref(), o.parameter, sys, &names)?,
            _ => None,
        };
        if purpose == Purpose::Continue && continuation.is_none() {
            return Err(CliError::missing(
                self.source,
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
            return Err(CliError::missing(
                self.source,
                "the spec has no [sweep] section, which `hb sweep` needs (rows = { parameter, \
                 from, to, count }, optional columns = { ... }, outputs = [...])",
            ));
        }
        let modes = match &spec.modes {
            Some(m) => Some(self.modes(m, sys)?),
            None => None,
        };
        if purpose == Purpose::Modes && modes.is_none() {
            return Err(CliError::missing(
                self.source,
                "the spec has no [modes] section, which `hb modes` needs (mode, dof, from, to)",
            ));
        }
        let simulate = self.simulate(
            spec.simulate.as_ref().map(Spanned::get_ref),
            sys,
            purpose,
            &system_span,
        )?;

        // Refuse what cannot fit before anything of the problem's size is allocated.
        if purpose != Purpose::Simulate && !self.overrides.force {
            self.check_memory(
                spec,
                sys,
                purpose,
                (harmonics, samples, &kept),
                &newton,
                solve_stability,
                continuation.as_ref(),
                target.as_ref(),
                sweep.as_ref(),
                &system_span,
            )?;
        }

        // The basis, built once: what the guess is laid out on.
        let basis = self.basis(&discretisation, &kept, sys.info().hints().polynomial_degree)?;
        let guess = self.guess_vector(&basis, &guesses, state_names);

        Ok(Loaded {
            source: SourceFile::new("", ""),
            system,
            parameters: values,
            harmonics,
            resolution,
            tolerance,
            samples,
            selections,
            newton,
            solve_stability,
            guess,
            frequency_guess,
            continuation,
            second,
            target,
            sweep,
            modes,
            simulate,
            warnings: self.warnings,
            blame,
        })
    }

    /// The index of the state `key` names.
    pub(super) fn state_index(&self, key: &Key, states: &[String]) -> Result<usize, CliError> {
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

    /// The index of the parameter `p` names among the system's parameters `names`.
    pub(super) fn param_index(
        &self,
        p: &Spanned<String>,
        names: &[String],
        sys: &dyn Dynamics,
    ) -> Result<usize, CliError> {
        names.iter().position(|n| n == p.get_ref()).ok_or_else(|| {
            self.at(
                &p.span(),
                format!(
                    "system `{}` has no parameter `{}` (it has: {})",
                    sys.info().name(),
                    p.get_ref(),
                    list(names)
                ),
            )
        })
    }

    /// Checks the ends `from` and `to` of an interval in parameter `index` (of `names`): both
    /// finite, different when `distinct`, and positive when the parameter is the base
    /// frequency.
    pub(super) fn interval(
        &self,
        from: &Spanned<f64>,
        to: &Spanned<f64>,
        distinct: bool,
        sys: &dyn Dynamics,
        index: usize,
        names: &[String],
    ) -> Result<(), CliError> {
        for (v, what) in [(from, "from"), (to, "to")] {
            if !v.get_ref().is_finite() {
                return Err(self.at(&v.span(), format!("`{what}` must be finite")));
            }
        }
        if distinct && from.get_ref() == to.get_ref() {
            return Err(self.at(&to.span(), "`to` must differ from `from`"));
        }
        if sys.info().frequency() == FrequencyKind::Parameter(index) {
            for (v, what) in [(from, "from"), (to, "to")] {
                if *v.get_ref() <= 0.0 {
                    return Err(self.at(
                        &v.span(),
                        format!(
                            "`{what}` must be positive: `{}` is the base frequency",
                            names[index]
                        ),
                    ));
                }
            }
        }
        Ok(())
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
