//! Systems `x' = f(x, t, p)` defined by equation strings, as [`hb_core::Dynamics`]: the
//! implementor behind the `hb` spec's `[system] states = [...]`, `equations = {...}`, usable
//! from Rust without a spec file.
//!
//! [`EquationSystem::builder`] takes the states with their equations, the parameters with
//! their defaults and the frequency rule (forced at a named parameter, or autonomous):
//!
//! ```
//! use hb_core::{Dynamics, FrequencyKind, HbProblem};
//! use hb_systems::equations::EquationSystem;
//!
//! let duffing = EquationSystem::builder("duffing")
//!     .state("x", "v")
//!     .state("v", "-2*zeta*v - x - gamma*x^3 + F*cos(Omega*t)")
//!     .parameter("zeta", 0.05)
//!     .parameter("gamma", 0.1)
//!     .parameter("F", 0.5)
//!     .parameter("Omega", 1.0)
//!     .forced_by("Omega")
//!     .build()?;
//! assert_eq!(duffing.info().frequency(), FrequencyKind::Parameter(3));
//! assert_eq!(duffing.info().hints().polynomial_degree, Some(3));
//! let sol = HbProblem::new(&duffing, 5)?.solve(None)?;
//! assert!(sol.converged());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Errors are [`EquationError`] values; [`EquationError::location`] says which state,
//! parameter or equation (and where in its text) each is about:
//!
//! ```
//! use hb_systems::equations::{EquationSystem, Location};
//!
//! let err = EquationSystem::builder("bad")
//!     .state("x", "v")
//!     .state("v", "-k*x")
//!     .autonomous()
//!     .build()
//!     .unwrap_err();
//! assert_eq!(err.location(), Location::Equation { state: "v", offset: Some(1) });
//! assert!(err.to_string().starts_with("unknown name `k` in the equation of `v`"));
//! ```
//!
//! # Why exmex
//!
//! [exmex](https://docs.rs/exmex) is a maintained expression crate that parses to a flat,
//! quickly evaluated form and, with its `partial` feature, computes symbolic partial
//! derivatives as new expressions. So the Jacobian required by [`hb_core::Dynamics`] is exact:
//! each `df_i/dx_j` is differentiated once, at construction, and then evaluated like the
//! right-hand side. No expression parser is written here.
//!
//! # The equation language
//!
//! States, parameters and `t`; numbers `1`, `2.5`, `.5`, `1e-3`; `+ - * / ^`, unary `-` and
//! `+`, parentheses; the functions `sin cos tan exp log sqrt abs sinh cosh tanh` (also `ln`,
//! `log2`, `log10`, `asin acos atan asinh acosh atanh`; `log` is the natural logarithm); the
//! constant `pi`. Where exmex's defaults differ from that, the gap is bridged:
//!
//! * a restricted operator factory (`dialect::Ops`) without exmex's constants `e`, `E`, `PI`,
//!   `TAU`, `π`, `τ` (they would shadow user names) and without `min`, `max`, `atan2` (no
//!   derivatives), plus the constant `pi`;
//! * a literal matcher with exponents (`dialect::Literals`; exmex's default reads `1e-3` as
//!   `1`, `e`, `-3`);
//! * a checking pass (`syntax`) that gives readable errors, reads `-x^2` as `-(x^2)` (exmex
//!   binds unary minus tighter: `(-x)^2`), rejects the ambiguous chain `a^b^c`, and rewrites
//!   `abs`, which exmex cannot differentiate, into a product with a hidden sign operator.
//!
//! # Evaluation without allocation
//!
//! exmex parses and differentiates; it does not evaluate. At construction each equation and
//! each derivative is read back into a tree exactly as exmex reads it (`trace`: exmex
//! evaluates the text once over trees instead of numbers, with the same operator factory),
//! each variable resolved once to a state index, a parameter index or `t`. The trees of the
//! right-hand side, and those of the Jacobian, are compiled into one flat instruction list each
//! (`program`), which an evaluation runs over `x`, `p` and `t` directly with a small stack
//! array: no allocation and no copy of the inputs, however many names and terms an equation
//! has, and the same values as exmex's own `eval`, bit for bit (tested on random equations
//! against it). No `RefCell` (the trait needs `Sync`), no lock, no thread-local. The module
//! `program` says why exmex's `eval` is not used (it copies every node per call; measured).
//!
//! # Sparsity, constants and degree
//!
//! Entry `(i, j)` of the Jacobian pattern exists when equation `i` mentions state `j` and the
//! derivative does not simplify to `0`. It is constant when the derivative has a zero
//! derivative by every state and by `t` (it may use parameters). The polynomial degree comes
//! from repeated symbolic differentiation (`degree`).

#![warn(missing_docs)]

#[cfg(test)]
mod against_exmex;
mod builder;
mod columns;
mod compiled;
mod degree;
mod dialect;
mod error;
mod op;
mod program;
mod syntax;
#[cfg(test)]
mod tests;
mod trace;

pub use builder::EquationSystemBuilder;
pub use error::{EquationError, Location};

use std::collections::HashMap;

use exmex::Express;
use hb_core::{Dynamics, FrequencyKind, JacobianEntry, Parameter, SampleBatch, SystemInfo};

use compiled::{Compiled, Origin, Slot};
use dialect::{Expr, FUNCTIONS, PI_NAME, TIME};
use program::Program;
use syntax::{Role, SyntaxError};

/// A system `x' = f(x, t, p)` given by one expression string per state.
///
/// Built once with [`EquationSystem::builder`] or [`EquationSystem::new`] (parsing, checking and differentiating everything);
/// afterwards evaluation only reads it, so it is `Send + Sync` and can be shared.
#[derive(Clone, Debug)]
pub struct EquationSystem {
    /// Name, states, parameters (described as "user-defined"), frequency rule and the
    /// polynomial degree found by `degree`.
    info: SystemInfo,
    /// The equations as the user wrote them, in state order.
    equations: Vec<String>,
    /// The right-hand sides, `f_i` written into `out[i]`.
    rhs: Program,
    /// The pattern's derivatives, in pattern order.
    jacobian: Program,
    /// The derivatives as exmex prints them, in pattern order.
    jacobian_text: Vec<String>,
    pattern: Vec<JacobianEntry>,
}

/// The stack size of the thread that builds a [`EquationSystem`], see [`EquationSystem::new`].
const CONSTRUCTION_STACK: usize = 256 << 20;

const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<EquationSystem>();
};

impl EquationSystem {
    /// Builds the system `name` with states `states` (in the order of `x`), one equation
    /// `state' = expression` per state (`equations`: state name to expression, any order), the
    /// parameters `parameters` (names and defaults, in the order of `p`) and the frequency
    /// rule `frequency`.
    ///
    /// Parses every equation, checks that it only uses states, parameters, `t`, `pi` and the
    /// supported functions, and differentiates it symbolically by every state it uses.
    pub fn new<K, V>(
        name: impl Into<String>,
        states: Vec<String>,
        equations: impl IntoIterator<Item = (K, V)>,
        parameters: Vec<(String, f64)>,
        frequency: FrequencyKind,
    ) -> Result<Self, EquationError>
    where
        K: AsRef<str>,
        V: AsRef<str>,
    {
        let name = name.into();
        let equations: Vec<(String, String)> = equations
            .into_iter()
            .map(|(k, v)| (k.as_ref().to_string(), v.as_ref().to_string()))
            .collect();
        // exmex parses and differentiates recursively, with stack frames of tens of kilobytes
        // per nesting level: about 30 binary operators overflow a 2 MiB thread stack (the Rust
        // default for spawned threads), and an overflow aborts the process. So the
        // construction runs on its own thread with a large stack (reserved, not committed,
        // memory). Joining it also turns a panic inside exmex, which the checks in `syntax`
        // are meant to rule out, into an error instead of unwinding into the caller.
        std::thread::scope(|scope| {
            let handle = std::thread::Builder::new()
                .name("hb-equations".into())
                .stack_size(CONSTRUCTION_STACK)
                .spawn_scoped(scope, || {
                    Self::build(name, states, equations, parameters, frequency)
                })
                .map_err(|e| EquationError::Internal {
                    message: format!("cannot start the thread that parses the equations: {e}"),
                })?;
            handle.join().unwrap_or_else(|_| {
                Err(EquationError::Internal {
                    message: "exmex panicked while parsing or differentiating the equations".into(),
                })
            })
        })
    }

    fn build(
        name: String,
        states: Vec<String>,
        equations: Vec<(String, String)>,
        parameters: Vec<(String, f64)>,
        frequency: FrequencyKind,
    ) -> Result<Self, EquationError> {
        let symbols = Symbols::new(&name, &states, &parameters)?;
        if let FrequencyKind::Parameter(index) = frequency {
            if index >= parameters.len() {
                return Err(EquationError::FrequencyOutOfRange {
                    index,
                    count: parameters.len(),
                });
            }
        }
        let equations = order_equations(&states, equations)?;

        let mut rhs = Vec::with_capacity(states.len());
        let mut jacobian = Vec::new();
        let mut pattern = Vec::new();
        let mut degree = Some(0);
        for (row, (state, text)) in states.iter().zip(&equations).enumerate() {
            let eq = Equation::compile(state, text, &symbols)?;
            for (col, d) in eq.derivatives()? {
                pattern.push(if compiled::depends_on_state_or_time(&d) {
                    JacobianEntry::varying(row, col)
                } else {
                    JacobianEntry::constant(row, col)
                });
                jacobian.push(d);
            }
            degree = match (degree, eq.degree()) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            rhs.push(eq.compiled);
        }
        let parameters = parameters
            .iter()
            .map(|(n, v)| Parameter::new(n, *v, "user-defined"))
            .collect();
        let program = |of: &[Compiled]| {
            let trees: Vec<_> = of.iter().map(|c| c.node().clone()).collect();
            // Each tree was checked alone (`Compiled::new`), and a program needs no more
            // stack than its largest tree.
            Program::new(&trees).map_err(|message| EquationError::Internal { message })
        };
        let (rhs_program, jacobian_program) = (program(&rhs)?, program(&jacobian)?);
        Ok(Self {
            info: SystemInfo::new(name, states, parameters, frequency)
                .with_polynomial_degree(degree),
            equations,
            rhs: rhs_program,
            jacobian: jacobian_program,
            jacobian_text: jacobian
                .iter()
                .map(|d| d.expr().unparse().to_string())
                .collect(),
            pattern,
        })
    }

    /// The equation of state `state` as given, or `None` past the last state.
    pub fn equation(&self, state: usize) -> Option<&str> {
        self.equations.get(state).map(String::as_str)
    }

    /// The symbolic Jacobian: each pattern entry with its derivative as exmex prints it
    /// (variables in braces, e.g. `-1.0-((({x}^2.0)*3.0)*{gamma})`).
    pub fn jacobian_expressions(&self) -> Vec<(JacobianEntry, String)> {
        self.pattern
            .iter()
            .zip(&self.jacobian_text)
            .map(|(e, d)| (*e, d.clone()))
            .collect()
    }
}

impl Dynamics for EquationSystem {
    fn info(&self) -> &SystemInfo {
        &self.info
    }

    fn rhs(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.rhs.eval(t, x, p, out);
    }

    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        self.jacobian.eval(t, x, p, values);
    }

    /// Every sample at once: each instruction over a column of samples.
    fn rhs_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        self.rhs.eval_samples(&at, out);
    }

    fn jacobian_samples(&self, batch: &mut SampleBatch<'_>) {
        let (at, out) = batch.parts();
        self.jacobian.eval_samples(&at, out);
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        self.pattern.clone()
    }
}

/// The names equations may use, checked for validity and uniqueness.
struct Symbols {
    states: Vec<String>,
    parameters: Vec<String>,
    slots: HashMap<String, Slot>,
}

impl Symbols {
    fn new(
        system: &str,
        states: &[String],
        parameters: &[(String, f64)],
    ) -> Result<Self, EquationError> {
        if states.is_empty() {
            return Err(EquationError::NoStates {
                system: system.to_string(),
            });
        }
        let mut slots = HashMap::new();
        slots.insert(TIME.to_string(), Slot::Time);
        let what = |s: &Slot| match s {
            Slot::State(_) => "a state",
            Slot::Parameter(_) => "a parameter",
            Slot::Time => "the time variable t",
        };
        let named = states
            .iter()
            .enumerate()
            .map(|(i, n)| (n, Slot::State(i), "state"))
            .chain(
                parameters
                    .iter()
                    .enumerate()
                    .map(|(k, (n, _))| (n, Slot::Parameter(k), "parameter")),
            );
        for (name, slot, kind) in named {
            check_name(kind, name)?;
            if let Some(prev) = slots.get(name.as_str()) {
                return Err(match (prev, slot) {
                    (Slot::State(_), Slot::State(_)) => {
                        EquationError::DuplicateState { name: name.clone() }
                    }
                    (Slot::Parameter(_), Slot::Parameter(_)) => {
                        EquationError::DuplicateParameter { name: name.clone() }
                    }
                    (prev, slot) => {
                        let (first, second) = match prev {
                            Slot::Time => (what(&slot), what(prev)),
                            _ => (what(prev), what(&slot)),
                        };
                        EquationError::NameClash {
                            name: name.clone(),
                            first,
                            second,
                        }
                    }
                });
            }
            slots.insert(name.clone(), slot);
        }
        for (name, value) in parameters {
            if !value.is_finite() {
                return Err(EquationError::NonFiniteDefault {
                    name: name.clone(),
                    value: *value,
                });
            }
        }
        Ok(Self {
            states: states.to_vec(),
            parameters: parameters.iter().map(|(n, _)| n.clone()).collect(),
            slots,
        })
    }

    fn slot(&self, name: &str) -> Option<Slot> {
        self.slots.get(name).copied()
    }

    fn role(&self, name: &str) -> Option<Role> {
        match self.slot(name) {
            Some(Slot::State(_)) => Some(Role::State),
            Some(_) => Some(Role::Other),
            None if name == PI_NAME => Some(Role::Other),
            None => None,
        }
    }

    /// What an equation may use in place of an unknown name.
    fn allowed_names(&self) -> String {
        let mut s = format!("the states {}", quoted_list(&self.states));
        if !self.parameters.is_empty() {
            s.push_str(&format!(
                ", the parameters {}",
                quoted_list(&self.parameters)
            ));
        }
        s + ", the time `t` and the constant `pi`"
    }
}

fn check_name(kind: &'static str, name: &str) -> Result<(), EquationError> {
    let invalid = |reason: String| EquationError::InvalidName {
        kind,
        name: name.to_string(),
        reason,
    };
    let mut chars = name.chars();
    match chars.next() {
        None => return Err(invalid("it is empty".into())),
        Some(c) if !dialect::is_ident_start(c) => {
            return Err(invalid(format!(
                "it starts with `{c}`; names start with a letter (a-z, A-Z, Greek) or `_`"
            )))
        }
        _ => {}
    }
    if let Some(c) = chars.find(|c| !dialect::is_ident_char(*c)) {
        return Err(invalid(format!(
            "it contains `{c}`; names use letters (a-z, A-Z, Greek), digits and `_`"
        )));
    }
    let what = if FUNCTIONS.contains(&name) {
        "function"
    } else if name == PI_NAME {
        "constant"
    } else {
        return Ok(());
    };
    Err(EquationError::ReservedName {
        kind,
        name: name.to_string(),
        what,
    })
}

/// `names` in backquotes, separated by commas (`none` if there are none).
fn quoted_list<S: AsRef<str>>(names: &[S]) -> String {
    if names.is_empty() {
        return "none".to_string();
    }
    names
        .iter()
        .map(|n| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The equation texts in state order.
fn order_equations(
    states: &[String],
    mut given: Vec<(String, String)>,
) -> Result<Vec<String>, EquationError> {
    given.sort_by(|a, b| a.0.cmp(&b.0));
    let mut ordered: Vec<Option<String>> = vec![None; states.len()];
    for (name, text) in given {
        let Some(i) = states.iter().position(|s| *s == name) else {
            return Err(EquationError::UnknownEquation {
                name,
                states: quoted_list(states),
            });
        };
        if ordered[i].is_some() {
            return Err(EquationError::DuplicateEquation { state: name });
        }
        ordered[i] = Some(text);
    }
    states
        .iter()
        .zip(ordered)
        .map(|(s, e)| e.ok_or_else(|| EquationError::MissingEquation { state: s.clone() }))
        .collect()
}

/// One equation during construction.
struct Equation<'s> {
    state: &'s str,
    compiled: Compiled,
    symbols: &'s Symbols,
    maybe_polynomial: bool,
}

impl<'s> Equation<'s> {
    fn compile(state: &'s str, text: &str, symbols: &'s Symbols) -> Result<Self, EquationError> {
        let parse = |message: String, offset: Option<usize>| EquationError::Parse {
            state: state.to_string(),
            equation: text.to_string(),
            message,
            offset,
        };
        let prepared = syntax::prepare(text, |n| symbols.role(n)).map_err(|e| match e {
            SyntaxError::Parse { message, offset } => parse(message, offset),
            SyntaxError::UnknownVariable { name, offset } => EquationError::UnknownSymbol {
                state: state.to_string(),
                equation: text.to_string(),
                symbol: name,
                what: "name",
                allowed: symbols.allowed_names(),
                offset,
            },
            SyntaxError::UnknownFunction { name, offset } => EquationError::UnknownSymbol {
                state: state.to_string(),
                equation: text.to_string(),
                symbol: name,
                what: "function",
                allowed: format!("the functions {}", FUNCTIONS.join(", ")),
                offset,
            },
            SyntaxError::TooComplex(reason) => EquationError::TooComplex {
                state: state.to_string(),
                reason,
            },
        })?;
        let expr =
            Expr::parse(&prepared.text).map_err(|e| parse(format!("exmex: {}", e.msg()), None))?;
        let compiled =
            Compiled::new(expr, Origin::Parsed, |n| symbols.slot(n)).map_err(|reason| {
                EquationError::TooComplex {
                    state: state.to_string(),
                    reason,
                }
            })?;
        Ok(Self {
            state,
            compiled,
            symbols,
            maybe_polynomial: prepared.maybe_polynomial,
        })
    }

    /// The state variables of the equation as `(state index, exmex name)`, by state index.
    fn state_vars(&self) -> Vec<(usize, &str)> {
        let mut v: Vec<(usize, &str)> = self
            .compiled
            .expr()
            .var_names()
            .iter()
            .zip(self.compiled.slots())
            .filter_map(|(n, s)| match s {
                Slot::State(i) => Some((*i, n.as_str())),
                _ => None,
            })
            .collect();
        v.sort_unstable();
        v
    }

    /// The non-zero `(column, d f / d x_column)`, by column.
    fn derivatives(&self) -> Result<Vec<(usize, Compiled)>, EquationError> {
        let mut out = Vec::new();
        for (col, var) in self.state_vars() {
            let d = compiled::derivative(self.compiled.expr(), var).map_err(|e| {
                EquationError::Derivative {
                    state: self.state.to_string(),
                    variable: var.to_string(),
                    message: e.msg().to_string(),
                }
            })?;
            if let Some(d) = d {
                let c = Compiled::new(d, Origin::Derived, |n| self.symbols.slot(n)).map_err(
                    |reason| EquationError::TooComplex {
                        state: self.state.to_string(),
                        reason: format!("its derivative by `{var}`: {reason}"),
                    },
                )?;
                out.push((col, c));
            }
        }
        Ok(out)
    }

    fn degree(&self) -> Option<u32> {
        if !self.maybe_polynomial {
            return None;
        }
        let vars: Vec<&str> = self.state_vars().into_iter().map(|(_, n)| n).collect();
        degree::polynomial_degree(self.compiled.expr(), &vars)
    }
}
