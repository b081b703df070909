//! [`Compiled`]: an exmex expression with its variables resolved to states, parameters and
//! `t`, and its tree ([`Node`]) for [`super::program::Program`].

use exmex::{Differentiate, ExError, Express, MatchLiteral, MissingOpMode};

use super::dialect::{self, Expr, Literals, PrintedLiterals};
use super::program::{Operand, Program};
use super::trace::{self, Node};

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

impl From<Slot> for Operand {
    fn from(s: Slot) -> Self {
        match s {
            Slot::State(i) => Operand::State(i),
            Slot::Parameter(k) => Operand::Parameter(k),
            Slot::Time => Operand::Time,
        }
    }
}

/// Where the text of an expression comes from, which decides how its literals are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Origin {
    /// An equation as parsed (its text is the equation's).
    Parsed,
    /// Made by exmex (a derivative; its text is exmex's printout).
    Derived,
}

/// An expression, for each of its variables in exmex's (alphabetical) order its slot, and its
/// tree.
#[derive(Clone, Debug)]
pub(super) struct Compiled {
    expr: Expr,
    slots: Vec<Slot>,
    node: Node,
}

impl Compiled {
    /// Resolves the variables of `expr` with `resolve` and records its tree. Errors name an
    /// unresolved variable, say why exmex could not read its text again, or that its
    /// evaluation would need too large a stack.
    pub(super) fn new(
        expr: Expr,
        origin: Origin,
        resolve: impl Fn(&str) -> Option<Slot>,
    ) -> Result<Self, String> {
        let slots = expr
            .var_names()
            .iter()
            .map(|n| resolve(n).ok_or_else(|| format!("unknown name `{n}`")))
            .collect::<Result<Vec<_>, _>>()?;
        fn tree<L: MatchLiteral>(
            expr: &Expr,
            resolve: impl Fn(&str) -> Option<Slot>,
        ) -> Result<Node, String> {
            trace::trace::<L>(expr.unparse(), |n| resolve(n).map(Operand::from))
        }
        let node = match origin {
            Origin::Parsed => tree::<Literals>(&expr, resolve)?,
            Origin::Derived => tree::<PrintedLiterals>(&expr, resolve)?,
        };
        // Checked here, where the error can name the equation; a program of several trees
        // needs the stack of its largest.
        Program::new(std::slice::from_ref(&node))?;
        Ok(Self { expr, slots, node })
    }

    /// The expression.
    pub(super) fn expr(&self) -> &Expr {
        &self.expr
    }

    /// The slot of each variable, in the expression's variable order.
    pub(super) fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// The tree.
    pub(super) fn node(&self) -> &Node {
        &self.node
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

/// Whether `c` depends on a state or on `t`: whether one of them occurs in its tree.
///
/// The tree is exmex's simplified expression as printed and read again, not the variables
/// exmex gives a derivative (those of the expression it came from, so `var_names()`
/// over-reports). (Asking whether the derivative by each of them vanishes would be wrong for
/// the sign operator of `abs`, whose symbolic derivative is zero, and costly: it
/// differentiates every entry again.)
pub(super) fn depends_on_state_or_time(c: &Compiled) -> bool {
    c.node()
        .any_leaf(&|o| matches!(o, Operand::State(_) | Operand::Time))
}
