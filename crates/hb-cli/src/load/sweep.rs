//! `[sweep]`: one or two parameter axes (hb-core's [`Axis`], named) and the outputs at every
//! grid point.

use hb_core::branch::sweep::Axis;
use hb_core::{Dynamics, Output};
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::spec::{AxisSpec, SweepSpec};

/// The most values an axis of `[sweep]` may have.
pub const MAX_SWEEP_COUNT: usize = 100_000;

/// An axis with the name of its parameter (for headers, JSON and figures).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedAxis {
    /// The parameter's name.
    pub name: String,
    /// The parameter index and values, as hb-core takes them.
    pub axis: Axis,
}

/// `[sweep]`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The row axis.
    pub rows: NamedAxis,
    /// The column axis, if any.
    pub columns: Option<NamedAxis>,
    /// The output names as the spec gives them.
    pub output_names: Vec<String>,
    /// The same outputs, typed (as hb-core's sweep takes them).
    pub outputs: Vec<Output>,
}

impl Checker<'_> {
    /// One axis, with the index of its parameter.
    fn sweep_axis(
        &self,
        a: &Spanned<AxisSpec>,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<NamedAxis, CliError> {
        let spec = a.get_ref();
        let index = self.param_index(&spec.parameter, names, sys)?;
        self.interval(&spec.from, &spec.to, false, sys, index, names)?;
        let count = *spec.count.get_ref();
        if count == 0 || count > MAX_SWEEP_COUNT {
            return Err(self.at(
                &spec.count.span(),
                format!("`count` must be between 1 and {MAX_SWEEP_COUNT}, got {count}"),
            ));
        }
        let (from, to) = (*spec.from.get_ref(), *spec.to.get_ref());
        let axis = Axis::linspace(index, from, to, count);
        if let Some(v) = axis.values.iter().find(|v| !v.is_finite()) {
            // `to - from` overflows (e.g. from = -1.7e308, to = 1.7e308).
            return Err(self.at(
                &spec.to.span(),
                format!(
                    "the width `to - from` = {} of this axis is not a finite number (a value \
                     came out as {v}): narrow the interval",
                    hb_core::error::number(to - from)
                ),
            ));
        }
        Ok(NamedAxis {
            name: names[index].clone(),
            axis,
        })
    }

    pub(super) fn sweep(
        &self,
        w: &SweepSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<Sweep, CliError> {
        let rows = self.sweep_axis(&w.rows, sys, names)?;
        let columns = match &w.columns {
            Some(c) => {
                let axis = self.sweep_axis(c, sys, names)?;
                if axis.axis.parameter == rows.axis.parameter {
                    return Err(self.at(
                        &c.get_ref().parameter.span(),
                        format!(
                            "`columns` sweeps `{}` like `rows`: choose another parameter",
                            axis.name
                        ),
                    ));
                }
                Some(axis)
            }
            None => None,
        };
        if w.outputs.get_ref().is_empty() {
            return Err(self.at(
                &w.outputs.span(),
                format!(
                    "`outputs` must name at least one output (e.g. {})",
                    hb_core::model::output::names(sys)
                        .first()
                        .map_or("\"mean(x)\"".to_string(), |n| format!("\"{n}\""))
                ),
            ));
        }
        let mut outputs = Vec::new();
        let mut output_names = Vec::new();
        for o in w.outputs.get_ref() {
            outputs.push(self.output_name(o.get_ref(), &o.span(), sys, "")?);
            output_names.push(o.get_ref().clone());
        }
        Ok(Sweep {
            rows,
            columns,
            output_names,
            outputs,
        })
    }
}
