//! [`Compiled`]: an exmex expression with its variables resolved to states, parameters and
//! `t`, evaluated without allocating.

use exmex::{Differentiate, ExError, Express, MissingOpMode};

use super::dialect::{self, Expr};

/// The most distinct variables one expression may use (the size of the stack buffer).
pub(super) const MAX_VARIABLES: usize = 64;

/// Where the value of one expression variable comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Slot {
    /// `x[i]`.
    State(usize),
    /// `p[k]`.
    Parameter(usize),
    /// The time `t`.
    Time,
}

/// An expression and, for each of its variables in exmex's (alphabetical) order, its slot.
#[derive(Clone, Debug)]
pub(super) struct Compiled {
    expr: Expr,
    slots: Vec<Slot>,
}

impl Compiled {
    /// Resolves the variables of `expr` with `resolve`. Errors name an unresolved variable or
    /// say that there are too many.
    pub(super) fn new(expr: Expr, resolve: impl Fn(&str) -> Option<Slot>) -> Result<Self, String> {
        let names = expr.var_names();
        if names.len() > MAX_VARIABLES {
            return Err(format!(
                "it uses {} distinct names, at most {MAX_VARIABLES} are supported",
                names.len()
            ));
        }
        let slots = names
            .iter()
            .map(|n| resolve(n).ok_or_else(|| format!("unknown name `{n}`")))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { expr, slots })
    }

    /// The expression.
    pub(super) fn expr(&self) -> &Expr {
        &self.expr
    }

    /// The slot of each variable, in the expression's variable order.
    pub(super) fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// Evaluates at `(t, x, p)`. NaN if exmex reports an error (which the construction rules
    /// out: the buffer always has exactly one value per variable).
    #[inline]
    pub(super) fn eval(&self, t: f64, x: &[f64], p: &[f64]) -> f64 {
        // Two stack buffer sizes, so that the common small expression does not clear 512 bytes.
        if self.slots.len() <= 8 {
            self.eval_with::<8>(t, x, p)
        } else {
            self.eval_with::<MAX_VARIABLES>(t, x, p)
        }
    }

    #[inline]
    fn eval_with<const N: usize>(&self, t: f64, x: &[f64], p: &[f64]) -> f64 {
        let mut buf = [0.0; N];
        for (b, s) in buf.iter_mut().zip(&self.slots) {
            *b = match *s {
                Slot::State(i) => x[i],
                Slot::Parameter(k) => p[k],
                Slot::Time => t,
            };
        }
        self.expr.eval(&buf[..self.slots.len()]).unwrap_or(f64::NAN)
    }
}

/// `d expr / d var`, or `None` when `expr` does not use `var` or exmex simplifies the
/// derivative to `0`.
pub(super) fn derivative(expr: &Expr, var: &str) -> Result<Option<Expr>, ExError> {
    let Some(index) = expr.var_names().iter().position(|n| n == var) else {
        return Ok(None);
    };
    // PerOperand only affects operators without a registered derivative; the only one in the
    // dialect is the hidden sign operator of the `abs` rewrite.
    let d = expr
        .clone()
        .partial_relaxed(index, MissingOpMode::PerOperand)?;
    Ok((!dialect::is_zero(&d)).then_some(d))
}

/// Whether `c` depends on a state or on `t`: whether one of them occurs in the expression as
/// exmex simplified it.
///
/// exmex gives a derivative the variables of the expression it came from, so `var_names()`
/// over-reports; the simplified text is parsed again to see which variables remain. (Asking
/// whether the derivative by each of them vanishes would be wrong for the sign operator of
/// `abs`, whose symbolic derivative is zero, and costly: it differentiates every entry again.)
/// If the text does not parse again, every variable counts (the safe answer).
pub(super) fn depends_on_state_or_time(c: &Compiled) -> bool {
    let reparsed = Expr::parse(c.expr().unparse());
    let used = |name: &str| match &reparsed {
        Ok(e) => e.var_names().iter().any(|n| n == name),
        Err(_) => true,
    };
    c.expr()
        .var_names()
        .iter()
        .zip(c.slots())
        .any(|(name, s)| matches!(s, Slot::State(_) | Slot::Time) && used(name))
}
