//! `[frequency]`: checked against the system (forced at its parameter, or autonomous with a
//! frequency guess).

use std::ops::Range;

use hb_core::{Dynamics, FrequencyKind};
use toml::Spanned;

use super::parameters::Origin;
use super::Checker;
use crate::error::CliError;
use crate::number::exact;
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
                let msg = if !(*value > 0.0 && value.is_finite()) {
                    Some(format!(
                        "the base frequency `{pname}` must be positive, got {}",
                        exact(*value)
                    ))
                } else {
                    period_overflows(*value).map(|m| format!("`{pname}` = {m}"))
                };
                if let Some(msg) = msg {
                    return Err(match origin {
                        Origin::File(span) => self.at(span, msg),
                        Origin::Flag => self.at(
                            system_span,
                            format!("--set {pname}={}: {msg}", exact(*value)),
                        ),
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
                    Some(g) if period_overflows(*g.get_ref()).is_some() => Err(self.at(
                        &g.span(),
                        format!(
                            "the frequency guess = {}",
                            period_overflows(*g.get_ref()).unwrap_or_default()
                        ),
                    )),
                    Some(g) if !(*g.get_ref() > 0.0 && g.get_ref().is_finite()) => Err(self.at(
                        &g.span(),
                        format!(
                            "the frequency guess must be positive, got {}",
                            exact(*g.get_ref())
                        ),
                    )),
                    Some(g) => Ok(Some(*g.get_ref())),
                    None => Ok(None),
                }
            }
        }
    }
}

/// The rest of a refusal of a positive, finite frequency `omega` whose period `2 pi / omega`
/// is not finite (a time simulation, a warm start or a validation could not span it), or
/// `None`.
fn period_overflows(omega: f64) -> Option<String> {
    let period = std::f64::consts::TAU / omega;
    (omega > 0.0 && omega.is_finite() && !period.is_finite()).then(|| {
        format!(
            "{} is too small: its period 2 pi / Omega overflows; expected at least {:.2e}",
            exact(omega),
            std::f64::consts::TAU / f64::MAX
        )
    })
}

/// The widest spread of scales of the harmonic-balance Jacobian accepted: Newton's LU calls a
/// matrix singular when its smallest pivot is at most 1e-14 of its largest (hb-core's
/// `solver/linear.rs`); the pivots are not exactly the blocks' scales, so a factor 10 is kept
/// (a two-mass structure at a spread of 0.98e14 already fails).
const RESOLVED: f64 = 1e13;

/// Below this `Omega * H` the frequency is not checked against the system's rates (it could
/// exceed them by 1e13 only for rates under 1e-7, and a miss is still a numerical failure).
const CHECKED_ABOVE: f64 = 1e6;

impl Checker<'_> {
    /// Refuses, at the value that set it, a base frequency (a forced system's parameter, an
    /// autonomous system's guess) for which the harmonic-balance Jacobian cannot be factored
    /// in double precision: the highest harmonic's rate `Omega * H` overflows, or exceeds the
    /// system's largest rate `|df/dx|` at the zero state by more than [`RESOLVED`] (its square
    /// for a structure balanced in second-order form), so that the mean's block is below the
    /// LU's pivot tolerance and every Newton step is a "singular Jacobian".
    pub(super) fn frequency_scale(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        system_span: &Range<usize>,
        params: &[(String, f64, Origin)],
        harmonics: usize,
    ) -> Result<(), CliError> {
        let (name, omega, at) = match sys.info().frequency() {
            FrequencyKind::Parameter(i) => match params.get(i) {
                Some((n, v, Origin::File(span))) => (n.clone(), *v, Some(span.clone())),
                Some((n, v, Origin::Flag)) => (n.clone(), *v, None),
                Some((n, v, Origin::Default)) => (n.clone(), *v, Some(system_span.clone())),
                None => return Ok(()),
            },
            FrequencyKind::Autonomous => {
                let guess = spec
                    .frequency
                    .as_ref()
                    .and_then(|f| f.get_ref().guess.as_ref());
                match guess {
                    Some(g) => (
                        "the frequency guess".to_string(),
                        *g.get_ref(),
                        Some(g.span()),
                    ),
                    None => return Ok(()),
                }
            }
        };
        let rate = omega * harmonics as f64;
        if rate <= CHECKED_ABOVE {
            return Ok(());
        }
        let refuse = |msg: String| match &at {
            Some(span) => self.at(span, msg),
            None => self.at(system_span, format!("--set {name}={}: {msg}", exact(omega))),
        };
        if !rate.is_finite() {
            return Err(refuse(format!(
                "{name} = {} is too large for H = {harmonics}: Omega * H overflows; expected \
                 Omega * H below 1.8e308",
                exact(omega)
            )));
        }
        let p: Vec<f64> = params.iter().map(|(_, v, _)| *v).collect();
        let n = sys.info().dim();
        let mut values = vec![0.0; sys.jacobian_pattern().len()];
        sys.jacobian(0.0, &vec![0.0; n], &p, &mut values);
        let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(largest > 0.0 && largest.is_finite()) {
            return Ok(());
        }
        // The Jacobian's blocks run from the mean's (the system's rates) to the highest
        // harmonic's: `Omega * H` against `|df/dx|` in first-order form; a structure balanced
        // in second-order form has `K - (k Omega)^2 M`, and its view's `|df/dx|` carries
        // `M^-1 K`, so there the spread is `(Omega * H)^2 / |df/dx|`.
        let second_order = sys.mechanical().is_some();
        let (spread, bound) = if second_order {
            (rate * rate / largest, (RESOLVED * largest).sqrt())
        } else {
            (rate / largest, RESOLVED * largest)
        };
        if spread > RESOLVED {
            let measure = if second_order {
                "(Omega * H)^2 over the structure's largest rate |df/dx| of its first-order view"
            } else {
                "Omega * H over the system's largest rate |df/dx|"
            };
            return Err(refuse(format!(
                "{name} = {} is too large for this system at H = {harmonics}: the spread of the \
                 harmonic-balance Jacobian, {measure} (Omega * H = {}, |df/dx| = {} at the zero \
                 state), is {:.1e}, above the 1e13 that double precision resolves here, and the \
                 Jacobian would be singular; expected {name} below {:.2e} (or rescale time so \
                 that the rates are comparable)",
                exact(omega),
                exact(rate),
                exact(largest),
                spread,
                bound / harmonics as f64
            )));
        }
        Ok(())
    }
}
