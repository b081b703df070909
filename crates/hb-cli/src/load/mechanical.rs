//! `[system] dofs` with `[matrices]`, `[[nonlinear]]` and `[forcing]`: a structure in
//! second-order form, built as hb-systems' `MechanicalSystem` and handed on as its first-order
//! view (which every command takes; problems balance the second-order form).

use std::ops::Range;
use std::path::Path;

use hb_core::{Dynamics, FirstOrder, FrequencyKind};
use hb_systems::mechanical::{
    matrix_market, Element, Matrix, MechanicalError, MechanicalSystem, Value,
};
use toml::Spanned;

use super::Checker;
use crate::error::CliError;
use crate::source::SourceFile;
use crate::spec::{NonlinearSpec, NumberOrName, Spec};

/// A matrix of `[matrices]` or Rayleigh coefficients.
enum Given {
    Matrix(Matrix),
    Rayleigh(Value, Value),
}

impl Checker<'_> {
    /// Builds the structure of `[system] dofs = [...]`.
    pub(super) fn mechanical(
        &self,
        spec: &Spec,
        dofs: &Spanned<Vec<Spanned<String>>>,
    ) -> Result<Box<dyn Dynamics>, CliError> {
        let (params, _, kind) = self.declared(spec)?;
        let Some(matrices) = &spec.matrices else {
            return Err(self.at(
                &dofs.span(),
                "a structure needs a [matrices] section with at least `M` (and usually `K`)",
            ));
        };
        let name = Path::new(&self.source.name).file_stem().map_or_else(
            || "structure".to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        let mut b = MechanicalSystem::builder(name)
            .dofs(dofs.get_ref().iter().map(|d| d.get_ref().clone()));
        for (n, v) in &params {
            b = b.parameter(n.clone(), *v);
        }
        b = match kind {
            FrequencyKind::Parameter(i) => b.forced_by(params[i].0.clone()),
            FrequencyKind::Autonomous => b.autonomous(),
        };
        let m = matrices.get_ref();
        let mut spans: Vec<(&str, Range<usize>)> = Vec::new();
        let Some(mass) = &m.M else {
            return Err(self.at(&matrices.span(), "[matrices] needs the mass matrix `M`"));
        };
        for (label, value) in [("M", Some(mass)), ("D", m.D.as_ref()), ("K", m.K.as_ref())] {
            let Some(value) = value else { continue };
            spans.push((label, value.span()));
            match self.given(label, value)? {
                Given::Matrix(x) => {
                    b = match label {
                        "M" => b.mass(x),
                        "D" => b.damping(x),
                        _ => b.stiffness(x),
                    }
                }
                Given::Rayleigh(a, c) => b = b.rayleigh(a, c),
            }
        }
        let mut element_spans = Vec::new();
        for el in spec.nonlinear.iter().flatten() {
            element_spans.push(el.span());
            b = b.element(self.element(el)?);
        }
        let mut forcing_spans = Vec::new();
        if let Some(f) = &spec.forcing {
            for (k, v) in f.get_ref() {
                forcing_spans.push((k.get_ref().clone(), k.span(), v.span()));
                b = b.forcing(k.get_ref().clone(), v.get_ref().clone());
            }
        }
        let structure = b.build().map_err(|e| {
            let span = match &e {
                MechanicalError::Shape { matrix, .. } => spans
                    .iter()
                    .find(|(l, _)| l == matrix)
                    .map(|(_, s)| s.clone()),
                MechanicalError::Mass(_) => Some(mass.span()),
                MechanicalError::Element { index, .. } => element_spans.get(*index).cloned(),
                MechanicalError::UnknownDof { dof } => forcing_spans
                    .iter()
                    .find(|(k, _, _)| k == dof)
                    .map(|(_, s, _)| s.clone()),
                MechanicalError::Expression { what, .. } => forcing_spans
                    .iter()
                    .find(|(k, _, _)| *what == format!("forcing of {k}"))
                    .map(|(_, _, v)| v.clone())
                    .or_else(|| {
                        what.strip_prefix("force law of element ")
                            .and_then(|i| i.parse::<usize>().ok())
                            .and_then(|i| element_spans.get(i).cloned())
                    })
                    .or_else(|| {
                        spans
                            .iter()
                            .find(|(l, _)| what.starts_with(l))
                            .map(|(_, s)| s.clone())
                    }),
                _ => None,
            };
            self.at(&span.unwrap_or_else(|| dofs.span()), e.to_string())
        })?;
        Ok(Box::new(FirstOrder::new(structure)))
    }

    /// One matrix of `[matrices]`: rows, `{ file = ... }` or (for `D`) `{ rayleigh = [a, b] }`.
    fn given(&self, label: &str, value: &Spanned<toml::Value>) -> Result<Given, CliError> {
        let span = value.span();
        let entry = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(Value::Number(*x)),
            toml::Value::Integer(i) => Some(Value::Number(*i as f64)),
            toml::Value::String(s) => Some(Value::Expression(s.clone())),
            _ => None,
        };
        match value.get_ref() {
            toml::Value::Array(rows) => {
                let mut out = Vec::new();
                for (i, r) in rows.iter().enumerate() {
                    let toml::Value::Array(r) = r else {
                        return Err(self.at(
                            &span,
                            format!(
                                "{label}: row {} must be a list of numbers or expressions",
                                i + 1
                            ),
                        ));
                    };
                    let mut row = Vec::new();
                    for (j, v) in r.iter().enumerate() {
                        row.push(entry(v).ok_or_else(|| {
                            self.at(
                                &span,
                                format!(
                                    "{label}[{}][{}]: expected a number or a parameter expression (a string)",
                                    i + 1,
                                    j + 1
                                ),
                            )
                        })?);
                    }
                    out.push(row);
                }
                Ok(Given::Matrix(Matrix::dense(out)))
            }
            toml::Value::Table(t) if t.len() == 1 && t.contains_key("file") => {
                let Some(toml::Value::String(file)) = t.get("file") else {
                    return Err(
                        self.at(&span, format!("{label}: `file` must be a path (a string)"))
                    );
                };
                self.matrix_file(label, file, &span).map(Given::Matrix)
            }
            toml::Value::Table(t) if label == "D" && t.len() == 1 && t.contains_key("rayleigh") => {
                let coef = |v: &toml::Value| match v {
                    toml::Value::String(s) => Some(Value::Expression(s.clone())),
                    other => entry(other),
                };
                match t.get("rayleigh") {
                    Some(toml::Value::Array(ab)) if ab.len() == 2 => {
                        match (coef(&ab[0]), coef(&ab[1])) {
                            (Some(a), Some(b)) => Ok(Given::Rayleigh(a, b)),
                            _ => Err(self.at(
                                &span,
                                "D: rayleigh = [a, b] takes numbers or parameter names",
                            )),
                        }
                    }
                    _ => Err(self.at(&span, "D: expected rayleigh = [a, b] (D = a M + b K)")),
                }
            }
            _ => Err(self.at(
                &span,
                format!(
                    "{label}: expected a list of rows{} or {{ file = \"{label}.mtx\" }}",
                    if label == "D" {
                        ", { rayleigh = [a, b] }"
                    } else {
                        ""
                    }
                ),
            )),
        }
    }

    /// Reads a Matrix Market file relative to the spec; its errors point into that file.
    fn matrix_file(
        &self,
        label: &str,
        file: &str,
        span: &Range<usize>,
    ) -> Result<Matrix, CliError> {
        let base = Path::new(&self.source.name)
            .parent()
            .unwrap_or(Path::new(""));
        let path = base.join(file);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            self.at(
                span,
                format!(
                    "{label}: cannot read the Matrix Market file `{}`: {e}",
                    path.display()
                ),
            )
        })?;
        let source = SourceFile::new(path.display().to_string(), text);
        matrix_market::parse(&source.text).map_err(|e| {
            let start = source
                .text
                .split_inclusive('\n')
                .take(e.line.saturating_sub(1))
                .map(str::len)
                .sum::<usize>();
            let end = source.text[start..]
                .find('\n')
                .map_or(source.text.len(), |k| start + k);
            CliError::at(&source, &(start..end), format!("{label}: {}", e.message))
        })
    }

    /// One `[[nonlinear]]` element with the keys its kind takes.
    fn element(&self, el: &Spanned<NonlinearSpec>) -> Result<Element, CliError> {
        let e = el.get_ref();
        let span = el.span();
        let value = |v: &Option<Spanned<NumberOrName>>, key: &str| -> Result<Value, CliError> {
            match v {
                Some(v) => Ok(match v.get_ref() {
                    NumberOrName::Number(x) => Value::Number(*x),
                    NumberOrName::Name(n) => Value::Expression(n.clone()),
                }),
                None => Err(self.at(
                    &span,
                    format!("a `{}` element needs `{key}`", e.kind.get_ref()),
                )),
            }
        };
        let dofs = e.dofs.get_ref().clone();
        let unexpected = |present: &[(&str, bool)]| -> Result<(), CliError> {
            match present.iter().find(|(_, p)| *p) {
                Some((k, _)) => Err(self.at(
                    &span,
                    format!("a `{}` element does not take `{k}`", e.kind.get_ref()),
                )),
                None => Ok(()),
            }
        };
        let (k3, gap, st, sl, fo) = (
            e.k3.is_some(),
            e.gap.is_some(),
            e.stiffness.is_some(),
            e.slip_force.is_some(),
            e.force.is_some(),
        );
        match e.kind.get_ref().as_str() {
            "cubic_spring" => {
                unexpected(&[("gap", gap), ("stiffness", st), ("slip_force", sl), ("force", fo)])?;
                Ok(Element::cubic_spring(dofs, value(&e.k3, "k3")?))
            }
            "unilateral_spring" => {
                unexpected(&[("k3", k3), ("slip_force", sl), ("force", fo)])?;
                Ok(Element::unilateral_spring(
                    dofs,
                    value(&e.gap, "gap")?,
                    value(&e.stiffness, "stiffness")?,
                ))
            }
            "jenkins" => {
                unexpected(&[("k3", k3), ("gap", gap), ("force", fo)])?;
                Ok(Element::jenkins(
                    dofs,
                    value(&e.stiffness, "stiffness")?,
                    value(&e.slip_force, "slip_force")?,
                ))
            }
            "force" => {
                unexpected(&[("k3", k3), ("gap", gap), ("stiffness", st), ("slip_force", sl)])?;
                let Some(law) = &e.force else {
                    return Err(self.at(&span, "a `force` element needs `force = \"expression in d, dv, t\"`"));
                };
                Ok(Element::force(dofs, law.get_ref()))
            }
            other => Err(self.at(
                &e.kind.span(),
                format!(
                    "unknown element kind `{other}`, expected cubic_spring, unilateral_spring, jenkins or force"
                ),
            )),
        }
    }
}
