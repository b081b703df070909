//! Expressions of a structure (matrix entries, forcing, force laws), compiled by the
//! [`EquationSystem`] machinery: each set of expressions is an equation system whose "states"
//! are the expressions' variables, so parsing, checking, symbolic derivatives and
//! allocation-free evaluation are exactly those of `equations/` (no second parser).

use hb_core::{Dynamics, FrequencyKind, JacobianEntry};

use super::error::MechanicalError;
use crate::equations::{EquationError, EquationSystem, Location};

/// Maps an [`EquationError`] about the equation of variable `names[k]` to a
/// [`MechanicalError::Expression`] about `whats[k]`.
fn expression_error(err: EquationError, names: &[String], whats: &[String]) -> MechanicalError {
    let (what, offset) = match err.location() {
        Location::Equation { state, offset } => (
            names
                .iter()
                .position(|n| n == state)
                .and_then(|k| whats.get(k).cloned())
                .unwrap_or_else(|| "an expression".to_string()),
            offset,
        ),
        _ => ("an expression".to_string(), None),
    };
    MechanicalError::Expression {
        what,
        offset,
        source: Box::new(err),
    }
}

/// Builds the equation system `names[k]' = texts[k]` over `parameters` (forced at index 0:
/// the frequency rule plays no part in evaluating expressions).
fn compile(
    names: Vec<String>,
    texts: &[String],
    whats: &[String],
    parameters: &[(String, f64)],
) -> Result<EquationSystem, MechanicalError> {
    let frequency = if parameters.is_empty() {
        FrequencyKind::Autonomous
    } else {
        FrequencyKind::Parameter(0)
    };
    EquationSystem::new(
        "expressions",
        names.clone(),
        names.iter().cloned().zip(texts.iter().cloned()),
        parameters.to_vec(),
        frequency,
    )
    .map_err(|e| expression_error(e, &names, whats))
}

/// Expressions in the parameters only (matrix entries): evaluated into a slice.
#[derive(Clone, Debug)]
pub(super) struct ParameterExpressions {
    system: Option<EquationSystem>,
}

impl ParameterExpressions {
    /// Compiles `texts` (described by `whats` in errors). They may use parameters, `pi` and
    /// functions; neither `t` nor anything else.
    pub(super) fn new(
        texts: &[String],
        whats: &[String],
        parameters: &[(String, f64)],
    ) -> Result<Self, MechanicalError> {
        if texts.is_empty() {
            return Ok(Self { system: None });
        }
        let names: Vec<String> = (0..texts.len()).map(|k| format!("hb_value_{k}")).collect();
        let system = compile(names, texts, whats, parameters)?;
        // Time is not an input of a matrix entry: refuse an expression that changes with t.
        let p: Vec<f64> = parameters.iter().map(|p| p.1).collect();
        let (mut a, mut b) = (vec![0.0; texts.len()], vec![0.0; texts.len()]);
        system.rhs(0.0, &[], &p, &mut a);
        system.rhs(1.2345, &[], &p, &mut b);
        if let Some(k) = (0..texts.len()).find(|&k| a[k].to_bits() != b[k].to_bits()) {
            return Err(MechanicalError::Expression {
                what: whats[k].clone(),
                offset: None,
                source: Box::new(EquationError::Internal {
                    message: "a matrix entry may use parameters only, not the time t".into(),
                }),
            });
        }
        Ok(Self {
            system: Some(system),
        })
    }

    /// Writes the values at parameters `p` into `out` (one per expression).
    pub(super) fn eval(&self, p: &[f64], out: &mut [f64]) {
        if let Some(s) = &self.system {
            s.rhs(0.0, &[], p, out);
        }
    }
}

/// One expression per dof in `t` and the parameters (the forcing `f_ex`).
#[derive(Clone, Debug)]
pub(super) struct Forcing {
    system: EquationSystem,
}

impl Forcing {
    /// Compiles `texts[i]` as the forcing of dof `dofs[i]` (`"0"` where none is given).
    pub(super) fn new(
        dofs: &[String],
        texts: &[String],
        parameters: &[(String, f64)],
    ) -> Result<Self, MechanicalError> {
        let whats: Vec<String> = dofs.iter().map(|d| format!("forcing of {d}")).collect();
        let system = compile(dofs.to_vec(), texts, &whats, parameters)?;
        if let Some(e) = system.jacobian_pattern().first() {
            return Err(MechanicalError::Expression {
                what: whats[e.row].clone(),
                offset: None,
                source: Box::new(EquationError::Internal {
                    message: format!(
                        "a forcing may use t and the parameters, not the dof `{}`",
                        dofs[e.col]
                    ),
                }),
            });
        }
        Ok(Self { system })
    }

    /// Writes `f_ex(t, p)` into `out`.
    pub(super) fn eval(&self, t: f64, p: &[f64], out: &mut [f64]) {
        self.system.rhs(t, &[], p, out);
    }
}

/// A force law `f(d, dv, t, p)` with its exact derivatives by `d` and `dv`.
#[derive(Clone, Debug)]
pub(super) struct ForceLaw {
    system: EquationSystem,
    /// Index into the law system's Jacobian values of `df/dd` and `df/ddv`, when present.
    by_d: Option<usize>,
    by_dv: Option<usize>,
    pattern_len: usize,
    /// The polynomial degree of the law in `(d, dv)`, when it is a polynomial.
    pub(super) degree: Option<u32>,
}

impl ForceLaw {
    /// Compiles `text` (described as `what` in errors).
    pub(super) fn new(
        text: &str,
        what: &str,
        parameters: &[(String, f64)],
    ) -> Result<Self, MechanicalError> {
        let names = vec!["d".to_string(), "dv".to_string()];
        let texts = vec![text.to_string(), "0".to_string()];
        let whats = vec![what.to_string(), what.to_string()];
        let system = compile(names, &texts, &whats, parameters)?;
        let pattern: Vec<JacobianEntry> = system.jacobian_pattern();
        let find = |col: usize| pattern.iter().position(|e| e.row == 0 && e.col == col);
        Ok(Self {
            by_d: find(0),
            by_dv: find(1),
            pattern_len: pattern.len(),
            degree: system.info().hints().polynomial_degree,
            system,
        })
    }

    /// `(f, df/dd, df/ddv)` at `(d, dv, t, p)`.
    pub(super) fn eval(&self, d: f64, dv: f64, t: f64, p: &[f64]) -> (f64, f64, f64) {
        let x = [d, dv];
        let mut f = [0.0; 2];
        self.system.rhs(t, &x, p, &mut f);
        // The law system has at most two Jacobian entries (by d and by dv, row 0).
        let mut j = [0.0; 4];
        self.system
            .jacobian(t, &x, p, &mut j[..self.pattern_len.min(4)]);
        let g = |i: Option<usize>| i.map_or(0.0, |i| j[i]);
        (f[0], g(self.by_d), g(self.by_dv))
    }

    /// Whether the law depends on the velocity.
    pub(super) fn uses_velocity(&self) -> bool {
        self.by_dv.is_some()
    }

    /// Whether the law depends on the displacement.
    pub(super) fn uses_displacement(&self) -> bool {
        self.by_d.is_some()
    }
}
