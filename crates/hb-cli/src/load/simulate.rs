//! `[simulate]` and `--periods`: the time integration's periods, initial state and span.

use std::ops::Range;

use super::Checker;
use crate::error::CliError;
use crate::spec::SimulateSpec;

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

impl Checker<'_> {
    pub(super) fn simulate(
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
