//! `[simulate]` and `--periods` / `--until-steady`: hb-core's [`SimulationSetup`] for `hb
//! simulate` and `hb validate`, checked, with the guard on its size: a run whose samples
//! would exceed the memory limit is refused before it starts, at the key that sets its length
//! (`periods`, `span`, or `--periods`), with the estimate; `--force` runs it anyway.

use std::ops::Range;

use hb_core::model::simulation;
use hb_core::time::validation::SimulationSetup;
use hb_core::{Dynamics, FrequencyKind};

use super::{Checker, Purpose};
use crate::error::CliError;
use crate::memory::{memory_limit, MEMORY_LIMIT_ENV};
use crate::size::format_bytes;
use crate::spec::SimulateSpec;

/// The most output samples a simulation computes without `--force`: the work guard (at the
/// 128 samples per period of the default, about 780,000 forcing periods; the integrator takes
/// at least one step per sample, so more is hours of work).
pub const MAX_COMPUTED_SAMPLES: f64 = 1e8;

/// The cap on periods with `--until-steady` when `periods` is not given.
pub const STEADY_CAP: usize = 20_000;

impl Checker<'_> {
    /// `[simulate]` merged with the flags, checked: the setup of `hb simulate` and `hb
    /// validate` (`None` for other commands when the spec has no `[simulate]`).
    pub(super) fn simulate(
        &mut self,
        s: Option<&SimulateSpec>,
        sys: &dyn Dynamics,
        purpose: Purpose,
        system_span: &Range<usize>,
    ) -> Result<Option<SimulationSetup>, CliError> {
        let simulating = matches!(purpose, Purpose::Simulate | Purpose::Validate);
        if s.is_none() && !simulating {
            return Ok(None);
        }
        let states = sys.info().state_names();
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
        let mut initial = vec![0.0; states.len()];
        if let Some(init) = s.and_then(|s| s.initial.as_ref()) {
            for (k, v) in init {
                let i = self.state_index(k, states)?;
                if !v.get_ref().is_finite() {
                    return Err(self.at(&v.span(), "initial values must be finite"));
                }
                initial[i] = *v.get_ref();
            }
        }
        let span = match s.and_then(|s| s.span.as_ref()) {
            Some(v) if !(v.get_ref().is_finite() && *v.get_ref() > 0.0) => {
                return Err(self.at(&v.span(), "`span` must be a positive, finite time"))
            }
            Some(v) => Some(*v.get_ref()),
            None => None,
        };
        let autonomous = sys.info().frequency() == FrequencyKind::Autonomous;
        let name = sys.info().name();
        let file = self.source.name.clone();
        if simulating && autonomous && periods.is_some() {
            self.warnings.push(format!(
                "{file}: system `{name}` is autonomous: `periods` is ignored; it is integrated \
                 over `[simulate] span` ({} time units)",
                span.unwrap_or(400.0)
            ));
        } else if simulating && !autonomous && span.is_some() {
            self.warnings.push(format!(
                "{file}: `[simulate] span` applies to autonomous systems only; system `{name}` \
                 is forced and is integrated over `periods` forcing periods"
            ));
        }
        let until_steady = self.overrides.until_steady;
        if until_steady.is_some() && autonomous && simulating {
            self.warnings.push(format!(
                "--until-steady: system `{name}` is autonomous and is integrated over its span"
            ));
        }
        let mut setup = SimulationSetup {
            span,
            until_steady,
            initial: Some(initial),
            keep_samples: self.overrides.keep_samples,
            max_periods: STEADY_CAP,
            ..SimulationSetup::default()
        };
        if let Some(p) = periods {
            setup.periods = p;
            setup.max_periods = p;
        }
        if simulating && !self.overrides.force {
            self.check_simulation(&setup, s, sys, autonomous, system_span)?;
        }
        Ok(Some(setup))
    }

    /// Refuses a simulation whose samples exceed the memory limit, at the key that sets its
    /// length.
    fn check_simulation(
        &self,
        setup: &SimulationSetup,
        s: Option<&SimulateSpec>,
        sys: &dyn Dynamics,
        autonomous: bool,
        system_span: &Range<usize>,
    ) -> Result<(), CliError> {
        let aux = simulation::auxiliary_names(sys).len();
        let e = setup.estimate(sys.info().dim(), aux, autonomous);
        let limit = memory_limit()?;
        let too_long = e.computed > MAX_COMPUTED_SAMPLES;
        if e.bytes <= limit.bytes as f64 && !too_long {
            return Ok(());
        }
        let (span, what) = if autonomous {
            (
                s.and_then(|s| s.span.as_ref()).map(|v| v.span()),
                "lower [simulate] span",
            )
        } else if self.overrides.periods.is_some() {
            (None, "lower --periods")
        } else {
            (
                s.and_then(|s| s.periods.as_ref()).map(|v| v.span()),
                "lower [simulate] periods",
            )
        };
        let prefix = match self.overrides.periods {
            Some(n) if !autonomous => format!("--periods {n}: "),
            _ => String::new(),
        };
        let kept = if setup.keep_samples {
            "every sample is kept for --out FILE.csv or --plot"
        } else {
            "only the last periods are kept"
        };
        let at = span.unwrap_or_else(|| system_span.clone());
        if e.bytes <= limit.bytes as f64 {
            return Err(self.at(
                &at,
                format!(
                    "{prefix}the simulation would compute about {:.3e} samples, above the \
                     bound of {MAX_COMPUTED_SAMPLES:.0e} (hours of integration at least); \
                     {what} or pass --force to run anyway",
                    e.computed
                ),
            ));
        }
        Err(self.at(
            &at,
            format!(
                "{prefix}the simulation would compute about {:.3e} samples and hold {:.3e} of \
                 them, about {} ({kept}), above the limit of {} ({}); {what} or pass --force \
                 to run anyway ({MEMORY_LIMIT_ENV} sets the limit)",
                e.computed,
                e.samples,
                format_bytes(e.bytes.min(u64::MAX as f64) as u64),
                format_bytes(limit.bytes),
                limit.origin
            ),
        ))
    }
}
