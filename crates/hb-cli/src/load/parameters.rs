//! `[parameters]` and `--set`: the final value of every parameter of the system.

use std::ops::Range;

use hb_core::Dynamics;

use super::{list, Checker};
use crate::error::CliError;
use crate::spec::Spec;

/// Where a parameter's value came from, for messages.
#[derive(Clone, Debug)]
pub(super) enum Origin {
    Default,
    File(Range<usize>),
    Flag,
}

impl Checker<'_> {
    pub(super) fn parameters(
        &self,
        spec: &Spec,
        sys: &dyn Dynamics,
        system_span: &Range<usize>,
    ) -> Result<Vec<(String, f64, Origin)>, CliError> {
        let mut params: Vec<(String, f64, Origin)> = sys
            .info()
            .parameters()
            .iter()
            .map(|p| (p.name.clone(), p.default, Origin::Default))
            .collect();
        let names: Vec<String> = params.iter().map(|p| p.0.clone()).collect();
        if let Some(table) = &spec.parameters {
            for (k, v) in table.get_ref() {
                let Some(p) = params.iter_mut().find(|p| p.0 == *k.get_ref()) else {
                    return Err(self.at(
                        &k.span(),
                        format!(
                            "system `{}` has no parameter `{}` (it has: {})",
                            sys.info().name(),
                            k.get_ref(),
                            list(&names)
                        ),
                    ));
                };
                if !v.get_ref().is_finite() {
                    return Err(self.at(
                        &v.span(),
                        format!("parameter `{}` must be finite", k.get_ref()),
                    ));
                }
                p.1 = *v.get_ref();
                p.2 = Origin::File(v.span());
            }
        }
        for a in &self.overrides.set {
            let Some(p) = params.iter_mut().find(|p| p.0 == a.name) else {
                return Err(self.at(
                    system_span,
                    format!(
                        "--set {}={}: system `{}` has no parameter `{}` (it has: {})",
                        a.name,
                        a.value,
                        sys.info().name(),
                        a.name,
                        list(&names)
                    ),
                ));
            };
            p.1 = a.value;
            p.2 = Origin::Flag;
        }
        Ok(params)
    }
}
