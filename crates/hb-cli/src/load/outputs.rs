//! Output names (`amplitude(x)`, a system's own `v_net`, ...) as `[target]`, `--output` and
//! `[sweep] outputs` give them, read by [`crate::output_name::parse`].

use std::ops::Range;

use hb_core::{Dynamics, Output};

use super::{list, Checker};
use crate::error::CliError;

impl Checker<'_> {
    /// The output `name` of `sys`: one of its own or a generic functional of a state
    /// (`prefix` starts the message, e.g. the flag). A functional of one harmonic that the
    /// basis does not keep is refused (it would read 0 whatever the orbit).
    pub(super) fn output_name(
        &self,
        name: &str,
        span: &Range<usize>,
        sys: &dyn Dynamics,
        prefix: &str,
    ) -> Result<Output, CliError> {
        if let Ok(output) = crate::output_name::parse(name, sys) {
            let missing = output
                .reads_harmonic()
                .zip(self.kept.as_ref())
                .filter(|((i, k), (h, kept))| kept.get(*i).is_some_and(|sel| !sel.keeps(*k, *h)));
            if let Some(((i, k), (h, _))) = missing {
                let state = &sys.info().state_names()[i];
                let what = if k == 0 {
                    format!("the mean of `{state}`")
                } else {
                    format!("harmonic {k} of `{state}`")
                };
                return Err(self.at(
                    span,
                    format!(
                        "{prefix}`{name}` reads {what}, which the basis does not keep (H = {h} \
                         and the state's selection); raise H or change [harmonics] select"
                    ),
                ));
            }
            return Ok(output);
        }
        let own = hb_core::model::output::names(sys);
        Err(self.at(
            span,
            format!(
                "{prefix}system `{}` has no output `{name}` (its own outputs: {}; for any state \
                 x of {}: mean(x), amplitude(x), harmonic(x, k), cos(x, k), sin(x, k), phase(x, k), \
                 rms(x), max(x), min(x))",
                sys.info().name(),
                list(own),
                list(sys.info().state_names())
            ),
        ))
    }
}
