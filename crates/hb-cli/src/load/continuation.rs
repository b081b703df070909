//! `[continuation]`: the branch's parameter, interval and steps, as hb-core's
//! [`ContinuationOptions`].

use hb_core::{ContinuationOptions, Dynamics};
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::spec::ContinuationSpec;

/// The options of a branch in parameter `index` from `from` to `to`: the one place the loader
/// makes [`ContinuationOptions`].
fn options(index: usize, from: f64, to: f64) -> ContinuationOptions {
    ContinuationOptions::new(index, from, to)
}

impl Checker<'_> {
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

    /// `[continuation]` checked, as the options of the branch (hb-core's defaults where the
    /// spec is silent).
    pub(super) fn continuation(
        &self,
        c: &ContinuationSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<ContinuationOptions, CliError> {
        let index = self.param_index(&c.parameter, names, sys)?;
        self.interval(&c.from, &c.to, true, sys, index, names)?;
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
        let mut o = options(index, *c.from.get_ref(), *c.to.get_ref());
        o.step = step;
        o.min_step = min_step;
        o.max_step = max_step;
        if let Some(m) = &c.max_points {
            if *m.get_ref() == 0 {
                return Err(self.at(&m.span(), "`max_points` must be at least 1"));
            }
            o.max_points = *m.get_ref();
        }
        Ok(o)
    }
}
