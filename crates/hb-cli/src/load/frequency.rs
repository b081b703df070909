//! `[frequency]`: checked against the system (forced at its parameter, or autonomous with a
//! frequency guess).

use std::ops::Range;

use hb_core::{Dynamics, FrequencyKind};
use toml::Spanned;

use super::parameters::Origin;
use super::Checker;
use crate::error::CliError;
use crate::spec::Spec;

impl Checker<'_> {
    /// Checks `[frequency]` against the system; returns an autonomous frequency guess.
    pub(super) fn frequency(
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
}
