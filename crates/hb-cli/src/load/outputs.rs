//! Output names (`amplitude(x)`, a system's own `v_net`, ...) as `[target]`, `--output` and
//! `[sweep] outputs` give them, read by [`crate::output_name::parse`].

use std::ops::Range;

use hb_core::{Dynamics, Output};

use super::{list, Checker};
use crate::error::CliError;

impl Checker<'_> {
    /// The output `name` of `sys`: one of its own or a generic functional of a state
    /// (`prefix` starts the message, e.g. the flag).
    pub(super) fn output_name(
        &self,
        name: &str,
        span: &Range<usize>,
        sys: &dyn Dynamics,
        prefix: &str,
    ) -> Result<Output, CliError> {
        if let Ok(output) = crate::output_name::parse(name, sys) {
            return Ok(output);
        }
        let own = hb_core::model::output::names(sys);
        Err(self.at(
            span,
            format!(
                "{prefix}system `{}` has no output `{name}` (its own outputs: {}; for any state \
                 x of {}: mean(x), amplitude(x), harmonic(x, k), rms(x), max(x), min(x))",
                sys.info().name(),
                list(own),
                list(sys.info().state_names())
            ),
        ))
    }
}
