//! `[harmonics]` and `--harmonics`: the harmonic count, the sample count and the per-state
//! selections.

use std::ops::Range;

use hb_core::spectral::basis::{MAX_HARMONICS, MAX_SAMPLES};
use hb_core::HarmonicSelection;
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::spec::{HarmonicsSpec, SelectionSpec};

impl Checker<'_> {
    #[allow(clippy::type_complexity)]
    pub(super) fn harmonics(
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
                        if ks.iter().all(|&q| q > harmonics) {
                            // Nothing kept: the state would be pinned to zero, silently.
                            return Err(self.at(
                                &v.span(),
                                format!(
                                    "every harmonic listed for `{k}` is above H = {harmonics}: \
                                     none would be kept and `{k}` would be pinned to zero; list \
                                     indices up to {harmonics} (0 is the mean) or raise `max`"
                                ),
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
}
