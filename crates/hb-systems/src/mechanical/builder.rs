//! [`MechanicalSystemBuilder`]: a [`MechanicalSystem`] piece by piece, and [`Matrix`], the
//! matrices it takes (dense rows or sparse triplets, entries numbers or parameter expressions).

use hb_core::{ForcePattern, FrequencyKind, MatrixPatterns, Parameter, SystemInfo};

use super::element::{Coef, Element, ElementKind, Law, Value};
use super::error::MechanicalError;
use super::expressions::{ForceLaw, Forcing, ParameterExpressions};
use super::{Compiled, DampingValues, MatrixValues, MechanicalSystem};

/// A matrix given densely (rows) or by its non-zero entries; entries are numbers or
/// expressions in the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    rows: usize,
    /// The length of every row (dense input), to find ragged rows.
    row_lengths: Vec<usize>,
    cols: usize,
    entries: Vec<(usize, usize, Value)>,
}

impl Matrix {
    /// A dense matrix from its rows; numeric zeros are left out of the sparsity pattern.
    pub fn dense(rows: Vec<Vec<Value>>) -> Self {
        let row_lengths: Vec<usize> = rows.iter().map(Vec::len).collect();
        let cols = row_lengths.iter().copied().max().unwrap_or(0);
        let entries = rows
            .into_iter()
            .enumerate()
            .flat_map(|(i, r)| r.into_iter().enumerate().map(move |(j, v)| (i, j, v)))
            .filter(|(_, _, v)| *v != Value::Number(0.0))
            .collect();
        Self {
            rows: row_lengths.len(),
            row_lengths,
            cols,
            entries,
        }
    }

    /// A `rows x cols` matrix from `(row, col, value)` entries (0-based; repeated positions add).
    pub fn sparse(rows: usize, cols: usize, entries: Vec<(usize, usize, Value)>) -> Self {
        Self {
            rows,
            row_lengths: Vec::new(),
            cols,
            entries,
        }
    }

    /// The `n x n` identity.
    pub fn identity(n: usize) -> Self {
        Self::sparse(n, n, (0..n).map(|i| (i, i, Value::Number(1.0))).collect())
    }

    /// `(rows, cols)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    /// The given entries `(row, col, value)`, 0-based (numeric zeros of dense rows left out).
    pub fn entries(&self) -> &[(usize, usize, Value)] {
        &self.entries
    }

    #[cfg(test)]
    pub(crate) fn entries_for_tests(&self) -> Vec<(usize, usize, f64)> {
        self.entries
            .iter()
            .filter_map(|(i, j, v)| match v {
                Value::Number(x) => Some((*i, *j, *x)),
                Value::Expression(_) => None,
            })
            .collect()
    }
}

/// How the damping is given.
#[derive(Clone, Debug, PartialEq)]
enum Damping {
    None,
    Matrix(Matrix),
    Rayleigh(Value, Value),
}

/// Collects the dofs, parameters, matrices, elements, forcing and frequency rule of a
/// [`MechanicalSystem`]; [`MechanicalSystemBuilder::build`] checks and compiles them.
#[derive(Clone, Debug, PartialEq)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct MechanicalSystemBuilder {
    name: String,
    dofs: Vec<String>,
    parameters: Vec<(String, f64)>,
    mass: Option<Matrix>,
    damping: Damping,
    stiffness: Option<Matrix>,
    elements: Vec<Element>,
    forcing: Vec<(String, String)>,
    frequency: Option<String>,
    autonomous: bool,
}

impl MechanicalSystem {
    /// A builder of the structure called `name`.
    pub fn builder(name: impl Into<String>) -> MechanicalSystemBuilder {
        MechanicalSystemBuilder {
            name: name.into(),
            dofs: Vec::new(),
            parameters: Vec::new(),
            mass: None,
            damping: Damping::None,
            stiffness: None,
            elements: Vec::new(),
            forcing: Vec::new(),
            frequency: None,
            autonomous: false,
        }
    }
}

impl MechanicalSystemBuilder {
    /// The dofs `q`, in order.
    pub fn dofs<S: Into<String>>(mut self, dofs: impl IntoIterator<Item = S>) -> Self {
        self.dofs = dofs.into_iter().map(Into::into).collect();
        self
    }

    /// Adds the parameter `name` with its default.
    pub fn parameter(mut self, name: impl Into<String>, default: f64) -> Self {
        self.parameters.push((name.into(), default));
        self
    }

    /// The mass matrix `M` (required; symmetric positive definite).
    pub fn mass(mut self, m: Matrix) -> Self {
        self.mass = Some(m);
        self
    }

    /// The damping matrix `D` (default: none).
    pub fn damping(mut self, d: Matrix) -> Self {
        self.damping = Damping::Matrix(d);
        self
    }

    /// Rayleigh damping `D = a M + b K`; `a`, `b` numbers or parameter names.
    pub fn rayleigh(mut self, a: impl Into<Value>, b: impl Into<Value>) -> Self {
        self.damping = Damping::Rayleigh(a.into(), b.into());
        self
    }

    /// The stiffness matrix `K` (default: zero).
    pub fn stiffness(mut self, k: Matrix) -> Self {
        self.stiffness = Some(k);
        self
    }

    /// Adds a local nonlinear element.
    pub fn element(mut self, e: Element) -> Self {
        self.elements.push(e);
        self
    }

    /// The external force on `dof`: an expression in `t` and the parameters.
    pub fn forcing(mut self, dof: impl Into<String>, expression: impl Into<String>) -> Self {
        self.forcing.push((dof.into(), expression.into()));
        self
    }

    /// The structure is forced at the frequency parameter `name`.
    pub fn forced_by(mut self, name: impl Into<String>) -> Self {
        self.frequency = Some(name.into());
        self.autonomous = false;
        self
    }

    /// The structure is autonomous (its frequency is an unknown; e.g. a nonlinear mode).
    pub fn autonomous(mut self) -> Self {
        self.frequency = None;
        self.autonomous = true;
        self
    }

    fn coef(&self, v: &Value, what: &str) -> Result<Coef, MechanicalError> {
        match v {
            Value::Number(x) => Ok(Coef::Const(*x)),
            Value::Expression(name) => self
                .parameters
                .iter()
                .position(|(n, _)| n == name.trim())
                .map(Coef::Param)
                .ok_or_else(|| MechanicalError::UnknownParameter {
                    name: name.clone(),
                    context: what.to_string(),
                    known: self
                        .parameters
                        .iter()
                        .map(|p| p.0.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                }),
        }
    }

    fn defaults(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.1).collect()
    }

    /// Checks the shape of `m` and compiles it: pattern (expressions first) and values.
    fn matrix(
        &self,
        name: &'static str,
        m: &Matrix,
    ) -> Result<(Vec<(usize, usize)>, MatrixValues), MechanicalError> {
        let n = self.dofs.len();
        let shape = |message: String| MechanicalError::Shape {
            matrix: name,
            message,
        };
        if let Some((i, &len)) = m.row_lengths.iter().enumerate().find(|(_, &l)| l != n) {
            return Err(shape(format!(
                "row {} has {len} entries, expected {n} (one per dof)",
                i + 1
            )));
        }
        if m.rows != n || m.cols != n {
            return Err(shape(format!(
                "it is {} x {}, expected {n} x {n} (one row and column per dof)",
                m.rows, m.cols
            )));
        }
        if let Some((i, j, _)) = m.entries.iter().find(|(i, j, _)| *i >= n || *j >= n) {
            return Err(shape(format!("entry ({i}, {j}) is outside {n} x {n}")));
        }
        let mut pattern = Vec::new();
        let (mut texts, mut whats, mut constants, mut cpos) = (vec![], vec![], vec![], vec![]);
        for (i, j, v) in &m.entries {
            match v {
                Value::Expression(t) => {
                    pattern.push((*i, *j));
                    texts.push(t.clone());
                    whats.push(format!("{name}[{}][{}]", i + 1, j + 1));
                }
                Value::Number(x) => {
                    if !x.is_finite() {
                        return Err(shape(format!("entry ({i}, {j}) is not finite")));
                    }
                    cpos.push((*i, *j));
                    constants.push(*x);
                }
            }
        }
        let n_expr = pattern.len();
        pattern.extend(cpos);
        let expressions = ParameterExpressions::new(&texts, &whats, &self.parameters)?;
        Ok((
            pattern,
            MatrixValues {
                expressions,
                n_expr,
                constants,
            },
        ))
    }

    /// Checks everything and compiles the structure.
    pub fn build(self) -> Result<MechanicalSystem, MechanicalError> {
        let n = self.dofs.len();
        if n == 0 {
            return Err(MechanicalError::Dofs(format!(
                "structure `{}` has no dofs",
                self.name
            )));
        }
        for (i, d) in self.dofs.iter().enumerate() {
            if self.dofs[..i].contains(d) {
                return Err(MechanicalError::Dofs(format!("dof `{d}` is listed twice")));
            }
        }
        let frequency = if self.autonomous {
            FrequencyKind::Autonomous
        } else {
            let name = self.frequency.as_deref().ok_or_else(|| {
                MechanicalError::Frequency(
                    "no frequency rule: forced by a parameter, or autonomous".into(),
                )
            })?;
            let i = self
                .parameters
                .iter()
                .position(|p| p.0 == name)
                .ok_or_else(|| {
                    MechanicalError::Frequency(format!(
                        "the frequency parameter `{name}` is not a parameter"
                    ))
                })?;
            FrequencyKind::Parameter(i)
        };
        let Some(mass) = &self.mass else {
            return Err(MechanicalError::Mass("is required".into()));
        };
        let (mass_pattern, mass_values) = self.matrix("M", mass)?;
        let zero = Matrix::sparse(n, n, Vec::new());
        let (stiff_pattern, stiff_values) =
            self.matrix("K", self.stiffness.as_ref().unwrap_or(&zero))?;
        let (damp_pattern, damping) = match &self.damping {
            Damping::None => (Vec::new(), None),
            Damping::Matrix(d) => {
                let (p, v) = self.matrix("D", d)?;
                (p, Some(DampingValues::Matrix(Box::new(v))))
            }
            Damping::Rayleigh(a, b) => {
                let a = self.coef(a, "the Rayleigh coefficient a")?;
                let b = self.coef(b, "the Rayleigh coefficient b")?;
                let mut p = mass_pattern.clone();
                p.extend_from_slice(&stiff_pattern);
                (p, Some(DampingValues::Rayleigh(a, b)))
            }
        };
        // Elements.
        let dof = |name: &str| self.dofs.iter().position(|d| d == name);
        let defaults = self.defaults();
        let mut elements = Vec::new();
        let mut force = ForcePattern::default();
        let mut degree = Some(1u32);
        let (mut switches, mut internal_names) = (0usize, Vec::new());
        for (index, el) in self.elements.iter().enumerate() {
            let kind = el.kind.name();
            let bad = |message: String| MechanicalError::Element {
                index,
                kind,
                message,
            };
            if el.dofs.is_empty() || el.dofs.len() > 2 {
                return Err(bad(format!(
                    "acts on one dof or a pair, got {}",
                    el.dofs.len()
                )));
            }
            let mut idx = Vec::new();
            for d in &el.dofs {
                idx.push(dof(d).ok_or_else(|| {
                    bad(format!(
                        "there is no dof `{d}` (dofs: {})",
                        self.dofs.join(", ")
                    ))
                })?);
            }
            if idx.len() == 2 && idx[0] == idx[1] {
                return Err(bad("its two dofs are the same".into()));
            }
            let what = |v: &str| format!("{v} of element {index} ({kind})");
            let positive = |c: Coef, v: &str, allow_zero: bool| {
                let x = c.at(&defaults);
                if x.is_finite() && (x > 0.0 || (allow_zero && x == 0.0)) {
                    Ok(c)
                } else {
                    Err(bad(format!(
                        "{v} must be {}, got {x}",
                        if allow_zero { "at least 0" } else { "positive" }
                    )))
                }
            };
            let law = match &el.kind {
                ElementKind::CubicSpring { k3 } => Law::Cubic(self.coef(k3, &what("k3"))?),
                ElementKind::UnilateralSpring { gap, stiffness } => Law::Unilateral {
                    gap: positive(self.coef(gap, &what("gap"))?, "gap", true)?,
                    stiffness: positive(
                        self.coef(stiffness, &what("stiffness"))?,
                        "stiffness",
                        false,
                    )?,
                },
                ElementKind::Jenkins {
                    stiffness,
                    slip_force,
                } => Law::Jenkins {
                    stiffness: positive(
                        self.coef(stiffness, &what("stiffness"))?,
                        "stiffness",
                        false,
                    )?,
                    slip: positive(
                        self.coef(slip_force, &what("slip_force"))?,
                        "slip_force",
                        false,
                    )?,
                },
                ElementKind::Force { law } => Law::Expression(Box::new(ForceLaw::new(
                    law,
                    &format!("force law of element {index}"),
                    &self.parameters,
                )?)),
            };
            degree = match (degree, law.degree()) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            let (a, b) = (idx[0], idx.get(1).copied());
            let entries = Compiled::entries(a, b);
            let (uq, uv) = law.uses();
            let (q_offset, v_offset) = (force.by_q.len(), force.by_v.len());
            if uq {
                force.by_q.extend(entries.iter().map(|e| e.0));
            }
            if uv {
                force.by_v.extend(entries.iter().map(|e| e.0));
            }
            let switch =
                matches!(law, Law::Unilateral { .. } | Law::Jenkins { .. }).then_some(switches);
            switches += usize::from(switch.is_some());
            let internal = matches!(law, Law::Jenkins { .. }).then_some(internal_names.len());
            if internal.is_some() {
                internal_names.push(format!("slider_{index}"));
            }
            elements.push(Compiled {
                law,
                a,
                b,
                q_offset,
                v_offset,
                switch,
                internal,
            });
        }
        if elements
            .iter()
            .any(|e| matches!(e.law, Law::Unilateral { .. } | Law::Jenkins { .. }))
        {
            degree = Some(super::KINK_DEGREE);
        }
        let hysteretic = elements
            .iter()
            .any(|e| matches!(e.law, Law::Jenkins { .. }));
        // Forcing.
        let mut texts = vec!["0".to_string(); n];
        let mut excited = Vec::new();
        for (d, text) in &self.forcing {
            let i = dof(d).ok_or_else(|| MechanicalError::UnknownDof { dof: d.clone() })?;
            texts[i] = text.clone();
            excited.push(i);
        }
        excited.sort_unstable();
        excited.dedup();
        let forcing = Forcing::new(&self.dofs, &texts, &self.parameters)?;
        let info = SystemInfo::new(
            self.name.clone(),
            self.dofs.clone(),
            self.parameters
                .iter()
                .map(|(n, v)| Parameter::new(n, *v, "user-defined"))
                .collect(),
            frequency,
        )
        .with_polynomial_degree(degree);
        let system = MechanicalSystem {
            info,
            patterns: MatrixPatterns {
                mass: mass_pattern,
                damping: damp_pattern,
                stiffness: stiff_pattern,
            },
            mass: mass_values,
            damping,
            stiffness: stiff_values,
            forcing,
            excited,
            elements,
            force_pattern: force,
            hysteretic,
            switches,
            internal_names,
        };
        check_mass(&system, &defaults)?;
        Ok(system)
    }
}

/// `M` at the defaults must be symmetric and positive definite (Cholesky; diagonal `M` is
/// checked entry by entry).
fn check_mass(system: &MechanicalSystem, p: &[f64]) -> Result<(), MechanicalError> {
    let n = system.info.dim();
    let pos = &system.patterns.mass;
    let mut vals = vec![0.0; pos.len()];
    system.mass.eval(p, &mut vals);
    if pos.iter().all(|(i, j)| i == j) {
        let mut diag = vec![0.0; n];
        for (&(i, _), &v) in pos.iter().zip(&vals) {
            diag[i] += v;
        }
        return match diag.iter().position(|&v| !(v > 0.0 && v.is_finite())) {
            Some(i) => Err(MechanicalError::Mass(format!(
                "is not positive definite: the diagonal entry of dof `{}` is {}",
                system.info.state_names()[i],
                diag[i]
            ))),
            None => Ok(()),
        };
    }
    let mut dense = vec![0.0; n * n];
    for (&(i, j), &v) in pos.iter().zip(&vals) {
        dense[i * n + j] += v;
    }
    for i in 0..n {
        for j in 0..i {
            let (a, b) = (dense[i * n + j], dense[j * n + i]);
            if (a - b).abs() > 1e-12 * (a.abs() + b.abs()).max(1e-300) {
                return Err(MechanicalError::Mass(format!(
                    "is not symmetric: entry ({}, {}) is {a}, ({}, {}) is {b}",
                    i + 1,
                    j + 1,
                    j + 1,
                    i + 1
                )));
            }
        }
    }
    hb_core::model::first_order::cholesky_in_place(&mut dense, n).map_err(|e| {
        MechanicalError::Mass(format!(
            "is not positive definite (Cholesky pivot {} is {})",
            e.pivot + 1,
            e.value
        ))
    })?;
    Ok(())
}

const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<MechanicalSystem>();
};
