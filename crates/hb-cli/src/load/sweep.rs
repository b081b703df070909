//! `[sweep]`: one or two parameter axes (hb-core's [`Axis`]) and the outputs at every grid
//! point.

use hb_core::branch::sweep::Axis;
use hb_core::Dynamics;
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::spec::{AxisSpec, SweepSpec};

/// The most values an axis of `[sweep]` may have.
pub const MAX_SWEEP_COUNT: usize = 100_000;

/// `[sweep]`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The row axis.
    pub rows: Axis,
    /// The column axis, if any.
    pub columns: Option<Axis>,
    /// The outputs (valid output names of the system).
    pub outputs: Vec<String>,
}

/// The axis of `count` values from `from` to `to` in parameter `index` (named `name`): the one
/// place the loader makes an [`Axis`] (where hb-core takes an index, this line changes).
fn axis(_index: usize, name: &str, from: f64, to: f64, count: usize) -> Axis {
    Axis::linspace(name, from, to, count)
}

impl Checker<'_> {
    /// One axis, with the index of its parameter.
    fn sweep_axis(
        &self,
        a: &Spanned<AxisSpec>,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<(usize, Axis), CliError> {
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
        Ok((index, axis(index, &names[index], from, to, count)))
    }

    pub(super) fn sweep(
        &self,
        w: &SweepSpec,
        sys: &dyn Dynamics,
        names: &[String],
    ) -> Result<Sweep, CliError> {
        let (row_index, rows) = self.sweep_axis(&w.rows, sys, names)?;
        let columns = match &w.columns {
            Some(c) => {
                let (index, axis) = self.sweep_axis(c, sys, names)?;
                if index == row_index {
                    return Err(self.at(
                        &c.get_ref().parameter.span(),
                        format!(
                            "`columns` sweeps `{}` like `rows`: choose another parameter",
                            names[index]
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
        for o in w.outputs.get_ref() {
            self.output_name(o.get_ref(), &o.span(), sys, "")?;
            outputs.push(o.get_ref().clone());
        }
        Ok(Sweep {
            rows,
            columns,
            outputs,
        })
    }
}
