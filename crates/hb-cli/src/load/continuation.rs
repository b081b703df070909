//! `[continuation]`: the branch's parameter, interval and steps, as hb-core's
//! [`ContinuationOptions`].

use hb_core::branch::continuation::steps::{check_steps, StepOption};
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

/// `[continuation] second`, `second_from`, `second_to`: the second parameter of a
/// two-parameter continuation (`hb continue --track K`).
#[derive(Clone, Debug, PartialEq)]
pub struct SecondAxis {
    /// The parameter's index, in the system's order.
    pub parameter: usize,
    /// Its range.
    pub from: f64,
    /// Its range's other end.
    pub to: f64,
}

impl Checker<'_> {
    /// `[continuation] second` with its range, if given: all three keys or none, a parameter
    /// other than the branch's.
    pub(super) fn second_axis(
        &self,
        c: &ContinuationSpec,
        first: usize,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<Option<SecondAxis>, CliError> {
        let (Some(p), Some(from), Some(to)) = (&c.second, &c.second_from, &c.second_to) else {
            let given = [
                c.second.as_ref().map(Spanned::span),
                c.second_from.as_ref().map(Spanned::span),
                c.second_to.as_ref().map(Spanned::span),
            ];
            if let Some(span) = given.into_iter().flatten().next() {
                return Err(self.at(
                    &span,
                    "a second parameter needs all of `second`, `second_from` and `second_to`",
                ));
            }
            return Ok(None);
        };
        let index = self.param_index(p, names, sys)?;
        if index == first {
            return Err(self.at(
                &p.span(),
                format!(
                    "`second` must differ from the branch's parameter `{}`",
                    c.parameter.get_ref()
                ),
            ));
        }
        self.interval(from, to, true, sys, index, names)?;
        Ok(Some(SecondAxis {
            parameter: index,
            from: *from.get_ref(),
            to: *to.get_ref(),
        }))
    }

    /// `[continuation]` checked, as the options of the branch (hb-core's defaults where the
    /// spec is silent). The steps are checked once, by hb-core's [`check_steps`]; its
    /// refusal is placed at the key it names.
    pub(super) fn continuation(
        &self,
        c: &ContinuationSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<ContinuationOptions, CliError> {
        let index = self.param_index(&c.parameter, names, sys)?;
        self.interval(&c.from, &c.to, true, sys, index, names)?;
        let value = |v: &Option<Spanned<f64>>| v.as_ref().map(|s| *s.get_ref());
        let mut o = options(index, *c.from.get_ref(), *c.to.get_ref());
        o.step = value(&c.step);
        o.min_step = value(&c.min_step);
        o.max_step = value(&c.max_step);
        if let Err(e) = check_steps(&o) {
            let key = match e.option {
                StepOption::Interval => None,
                StepOption::Step => c.step.as_ref(),
                StepOption::MinStep => c.min_step.as_ref(),
                StepOption::MaxStep => c.max_step.as_ref(),
            };
            let span = key.map_or_else(|| c.to.span(), Spanned::span);
            return Err(self.at(&span, e.message));
        }
        if let Some(m) = &c.max_points {
            if *m.get_ref() == 0 {
                return Err(self.at(&m.span(), "`max_points` must be at least 1"));
            }
            o.max_points = *m.get_ref();
        }
        if let Some(stability) = c.stability {
            o.stability = stability;
        }
        Ok(o)
    }
}
