//! The memory check: a spec whose estimated memory exceeds the limit is refused, at the key
//! that sets the largest component, before anything of the problem's size is allocated.

use std::ops::Range;

use hb_core::resources::{estimate, ComponentKind, Workload};
use hb_core::{ContinuationOptions, Dynamics, HarmonicSelection, HbError, NewtonOptions};
use toml::Spanned;

use super::{Checker, Purpose, Sweep, Target};
use crate::error::CliError;
use crate::memory::{breakdown, memory_limit, MEMORY_LIMIT_ENV};
use crate::size::format_bytes;
use crate::spec::Spec;

impl Checker<'_> {
    /// Estimates the memory `purpose` needs with these sizes ([`hb_core::resources`]) and
    /// refuses it, at `[harmonics] max` (or `samples`, or the `--harmonics` flag), when it
    /// exceeds [`memory_limit`]; `selections` has one selection per state.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn check_memory(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        purpose: Purpose,
        (harmonics, samples, selections): (usize, Option<usize>, &[HarmonicSelection]),
        newton: &NewtonOptions,
        solve_stability: bool,
        continuation: Option<&ContinuationOptions>,
        target: Option<&Target>,
        sweep: Option<&Sweep>,
        system_span: &Range<usize>,
    ) -> Result<(), CliError> {
        let default_points = ContinuationOptions::new(0, 0.0, 1.0).max_points;
        let mut workload = match purpose {
            Purpose::Continue | Purpose::Modes => {
                Workload::continuation(continuation.map_or(default_points, |c| c.max_points))
            }
            Purpose::Target => Workload::target(target.map_or(1, |t| t.free.len()), default_points),
            Purpose::Sweep => match sweep {
                Some(w) => Workload::sweep(
                    w.rows.axis.values.len(),
                    w.columns.as_ref().map_or(1, |c| c.axis.values.len()),
                    w.outputs.len(),
                ),
                None => Workload::sweep(1, 1, 1),
            },
            Purpose::Solve | Purpose::Validate | Purpose::Simulate => Workload::solve(),
        };
        // What skips Hill's method skips its dense eigenproblem's memory.
        workload.stability &= match purpose {
            Purpose::Continue => continuation.is_none_or(|c| c.stability),
            Purpose::Solve | Purpose::Validate | Purpose::Target => solve_stability,
            _ => true,
        };
        let e = estimate(
            sys,
            harmonics,
            selections,
            samples,
            newton.linear_solver,
            &workload,
        )
        .map_err(|e| CliError::from_core(&self.source.name, e))?;
        let limit = memory_limit()?;
        let parts = match e.check(limit.bytes) {
            Ok(()) => return Ok(()),
            Err(HbError::TooLarge { components, .. }) => components,
            Err(other) => return Err(CliError::from_core(&self.source.name, other)),
        };
        let table = spec.harmonics.as_ref().map(Spanned::get_ref);
        let max_span = table.and_then(|h| h.max.as_ref()).map(Spanned::span);
        let samples_span = table.and_then(|h| h.samples.as_ref()).map(Spanned::span);
        let points_span = spec
            .continuation
            .as_ref()
            .and_then(|c| c.get_ref().max_points.as_ref())
            .map(Spanned::span);
        let count_span = spec
            .sweep
            .as_ref()
            .map(|w| w.get_ref().rows.get_ref().count.span());
        let largest = e.components.first().map(|c| c.kind);
        let (span, prefix, advice) = match (self.overrides.harmonics, samples_span, max_span) {
            (_, Some(span), _) if largest == Some(ComponentKind::Samples) => {
                (span, String::new(), "lower [harmonics] samples".to_string())
            }
            _ if largest == Some(ComponentKind::Branch) && points_span.is_some() => (
                points_span.unwrap_or_default(),
                String::new(),
                "lower [continuation] max_points".to_string(),
            ),
            _ if largest == Some(ComponentKind::Grid) && count_span.is_some() => (
                count_span.unwrap_or_default(),
                String::new(),
                "lower the [sweep] counts".to_string(),
            ),
            (Some(h), _, _) => (
                system_span.clone(),
                format!("--harmonics {h}: "),
                "lower --harmonics".to_string(),
            ),
            (None, _, Some(span)) => (span, String::new(), "lower [harmonics] max".to_string()),
            (None, _, None) => (
                system_span.clone(),
                String::new(),
                "lower the harmonic count".to_string(),
            ),
        };
        Err(self.at(
            &span,
            format!(
                "{prefix}the problem needs about {} ({}), above the limit of {} ({}); {advice} \
                 or pass --force to run anyway ({MEMORY_LIMIT_ENV} sets the limit)",
                format_bytes(e.total),
                breakdown(e.total, &parts),
                format_bytes(limit.bytes),
                limit.origin
            ),
        ))
    }
}
