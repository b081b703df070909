//! `[harmonics]` and `--harmonics`: the harmonic count, the sample count and the per-state
//! selections, read here and checked by hb-core ([`SpectralBasis::check`], before the memory
//! estimate, and [`SpectralBasis::build`]), whose typed [`BasisError`] this file turns into a
//! message at the value to change.

use std::ops::Range;

use hb_core::problem::resolve::Resolution;
use hb_core::spectral::basis::{BasisError, SpectralBasis, MAX_HARMONICS, MAX_SAMPLES};
use hb_core::HarmonicSelection;
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::harmonic_count::HarmonicCount;
use crate::spec::{HarmonicsSpec, SelectionSpec};

/// The first `H` of `auto` when the spec gives no number.
pub const AUTO_START: usize = 4;

/// The discretisation as written: values, and where each came from.
pub(super) struct Discretisation {
    /// `H`, from `--harmonics` or `max` (not yet checked): with `auto`, the first tried.
    pub harmonics: usize,
    /// Whether `H` is raised until the orbit is resolved (`auto`).
    pub auto: bool,
    /// The resolution tolerance (`[harmonics] tolerance`).
    pub tolerance: f64,
    /// `samples`, if given (not yet checked).
    pub samples: Option<usize>,
    /// The selections the spec sets, by state index, with the span of each.
    pub selections: Vec<(usize, HarmonicSelection, Range<usize>)>,
    /// The span of `max` (or of `[harmonics]`, or of `[system]` when `--harmonics` gave `H`).
    harmonics_span: Range<usize>,
    /// The span of `samples`.
    samples_span: Option<Range<usize>>,
}

impl Checker<'_> {
    /// Reads `[harmonics]` and `--harmonics`. Only what needs the spec to say is checked here
    /// (that `H` is given, that a selection name is known); the values are checked when the
    /// basis is built ([`Checker::basis`]).
    pub(super) fn harmonics(
        &self,
        h: Option<&Spanned<HarmonicsSpec>>,
        states: &[String],
        system_span: &Range<usize>,
    ) -> Result<Discretisation, CliError> {
        let spec = h.map(Spanned::get_ref);
        let max = spec.and_then(|s| s.max.as_ref());
        let count = |c: HarmonicCount| match c {
            HarmonicCount::Fixed(n) => (n, false),
            // `auto` starts from the spec's own H when it gives one.
            HarmonicCount::Auto => match max.map(Spanned::get_ref) {
                Some(HarmonicCount::Fixed(n)) => (*n, true),
                _ => (AUTO_START, true),
            },
        };
        let ((harmonics, auto), harmonics_span) = match (self.overrides.harmonics, max) {
            (Some(c), _) => (count(c), system_span.clone()),
            (None, Some(m)) => (count(*m.get_ref()), m.span()),
            (None, None) => {
                let span = h.map_or(system_span.clone(), Spanned::span);
                return Err(self.at(
                    &span,
                    "the harmonic count is not given: set `max = H` (or `max = \"auto\"`) in \
                     [harmonics] or pass --harmonics H (or --harmonics auto)",
                ));
            }
        };
        let tolerance = match spec.and_then(|s| s.tolerance.as_ref()) {
            Some(t) if !(t.get_ref().is_finite() && *t.get_ref() > 0.0) => {
                return Err(self.at(
                    &t.span(),
                    format!(
                        "the resolution `tolerance` must be a positive number, got {}",
                        t.get_ref()
                    ),
                ))
            }
            Some(t) => *t.get_ref(),
            None => Resolution::default().tolerance,
        };
        let samples = spec.and_then(|s| s.samples.as_ref());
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
                    SelectionSpec::List(ks) => HarmonicSelection::List(ks.clone()),
                };
                selections.push((i, sel, v.span()));
            }
        }
        Ok(Discretisation {
            harmonics,
            auto,
            tolerance,
            samples: samples.map(|n| *n.get_ref()),
            selections,
            harmonics_span,
            samples_span: samples.map(Spanned::span),
        })
    }

    /// The basis of `d` with every state's selection in `kept`, or the reason it cannot be
    /// built, at the value to change.
    pub(super) fn basis(
        &self,
        d: &Discretisation,
        kept: &[HarmonicSelection],
        degree: Option<u32>,
    ) -> Result<SpectralBasis, CliError> {
        SpectralBasis::build(d.harmonics, kept, degree, d.samples)
            .map_err(|e| self.basis_error(d, e))
    }

    /// [`Checker::basis`]'s checks without building the basis, before the memory estimate.
    pub(super) fn check_discretisation(
        &self,
        d: &Discretisation,
        kept: &[HarmonicSelection],
        degree: Option<u32>,
    ) -> Result<(), CliError> {
        SpectralBasis::check(d.harmonics, kept, degree, d.samples)
            .map(|_| ())
            .map_err(|e| self.basis_error(d, e))
    }

    fn basis_error(&self, d: &Discretisation, e: BasisError) -> CliError {
        let from_flag = self.overrides.harmonics.is_some();
        let samples_span = d.samples_span.clone().unwrap_or(d.harmonics_span.clone());
        let selection_span = |state: usize| {
            d.selections
                .iter()
                .find(|(i, _, _)| *i == state)
                .map_or(d.harmonics_span.clone(), |(_, _, span)| span.clone())
        };
        let range = format!("between 1 and {MAX_HARMONICS}");
        match e {
            BasisError::Harmonics { h } if from_flag => self.at(
                &d.harmonics_span,
                format!("--harmonics {h}: the harmonic count H must be {range}"),
            ),
            BasisError::Harmonics { h } => self.at(
                &d.harmonics_span,
                format!("the harmonic count H (`max`) must be {range}, got {h}"),
            ),
            BasisError::TooFewSamples { samples, h } => {
                self.at(
                    &samples_span,
                    format!(
                    "{samples} samples cannot resolve H = {h}{}: at least 2H + 1 = {} are needed",
                    if from_flag { " (H from --harmonics)" } else { "" },
                    2 * h + 1
                ),
                )
            }
            BasisError::TooManySamples {
                samples,
                by_default: false,
                ..
            } => self.at(
                &samples_span,
                format!("`samples` must be at most {MAX_SAMPLES}, got {samples}"),
            ),
            BasisError::IndexAboveLimit { state, k } => self.at(
                &selection_span(state),
                format!("harmonic index {k} is above the limit {MAX_HARMONICS}"),
            ),
            BasisError::EmptyState { state, h } => {
                let empty_list = d
                    .selections
                    .iter()
                    .any(|(i, s, _)| *i == state && *s == HarmonicSelection::List(Vec::new()));
                let msg = if empty_list {
                    "an empty list keeps no harmonic; list at least one k (0 is the mean)"
                        .to_string()
                } else {
                    format!(
                        "every harmonic listed is above H = {h}{}, so this state would keep \
                         nothing and be pinned to zero; list at least one k <= {h} (0 is the mean)",
                        if from_flag { " (from --harmonics)" } else { "" }
                    )
                };
                self.at(&selection_span(state), msg)
            }
            other => self.at(&d.harmonics_span, other.to_string()),
        }
    }
}
