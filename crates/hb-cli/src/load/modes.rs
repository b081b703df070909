//! `[modes]`: the nonlinear mode of a structure that `hb modes` follows, as hb-core's
//! [`ModeOptions`].

use hb_core::branch::continuation::steps::{check_steps, StepOption};
use hb_core::branch::modes::ModeOptions;
use hb_core::Dynamics;
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::spec::ModesSpec;

impl Checker<'_> {
    /// `[modes]` checked against the structure: a structure at all, a dof it has, a mode
    /// among its `n` (1 to `n`), `0 < from < to`, and the steps by hb-core's [`check_steps`]
    /// (a refusal placed at the key it names).
    pub(super) fn modes(
        &self,
        section: &Spanned<ModesSpec>,
        sys: &dyn Dynamics,
    ) -> Result<ModeOptions, CliError> {
        let Some(structure) = sys.mechanical() else {
            return Err(self.at(
                &section.span(),
                format!(
                    "[modes] needs a structure (`[system] dofs` with `[matrices]`): system `{}` \
                     is a first-order system, and nonlinear modes are computed from M and K",
                    sys.info().name()
                ),
            ));
        };
        let m = section.get_ref();
        let dofs = structure.info().state_names();
        let dof = self.state_index(&m.dof, dofs)?;
        let n = dofs.len();
        let mode = *m.mode.get_ref();
        if mode == 0 || mode > n {
            return Err(self.at(
                &m.mode.span(),
                format!(
                    "mode {mode} does not exist: the structure has {n} dofs, so `mode` is 1 to \
                     {n} (linear modes in ascending frequency)"
                ),
            ));
        }
        let (from, to) = (*m.from.get_ref(), *m.to.get_ref());
        if !(from > 0.0 && from.is_finite()) {
            return Err(self.at(
                &m.from.span(),
                format!("`from` is the first amplitude: a positive number, got {from}"),
            ));
        }
        if !(to > from && to.is_finite()) {
            return Err(self.at(
                &m.to.span(),
                format!(
                    "`to` must be above `from` = {from} (amplitudes grow along a mode), got {to}"
                ),
            ));
        }
        let value = |v: &Option<Spanned<f64>>| v.as_ref().map(|s| *s.get_ref());
        let mut o = ModeOptions::new(mode, dof, from, to);
        o.step = value(&m.step);
        o.min_step = value(&m.min_step);
        o.max_step = value(&m.max_step);
        if let Err(e) = check_steps(&o.as_continuation()) {
            let key = match e.option {
                StepOption::Interval => None,
                StepOption::Step => m.step.as_ref(),
                StepOption::MinStep => m.min_step.as_ref(),
                StepOption::MaxStep => m.max_step.as_ref(),
            };
            let span = key.map_or_else(|| m.to.span(), Spanned::span);
            return Err(self.at(&span, e.message));
        }
        if let Some(points) = &m.max_points {
            if *points.get_ref() == 0 {
                return Err(self.at(&points.span(), "`max_points` must be at least 1"));
            }
            o.max_points = *points.get_ref();
        }
        Ok(o)
    }
}
