//! An exmex expression as a tree ([`Node`]), recorded by letting exmex evaluate it once over
//! trees instead of numbers.
//!
//! exmex keeps its flat form private; what it offers is parsing with a caller's operator
//! factory over any value type. So the text exmex parsed (or printed, for a derivative) is
//! parsed again over [`Node`], with the same factory ([`super::dialect::Ops`]) and literals,
//! and evaluated with one leaf per variable: each operator exmex applies builds a node. The
//! tree is exactly exmex's reading of the text (its priorities, its order of operations, its
//! constant folding), which [`super::program`] then compiles.

use std::str::FromStr;

use exmex::{Express, FlatEx, MatchLiteral};

use super::dialect::Ops;
use super::op::{Bin, Fun, Value};
use super::program::Operand;

/// An expression tree over states, parameters, `t` and numbers.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Node {
    /// A value read from the inputs, or a number.
    Leaf(Operand),
    /// `f(a)`.
    Unary(Fun, Box<Node>),
    /// `a op b`.
    Binary(Bin, Box<Node>, Box<Node>),
}

impl Node {
    /// Whether some leaf satisfies `pred`.
    pub(super) fn any_leaf(&self, pred: &impl Fn(Operand) -> bool) -> bool {
        match self {
            Node::Leaf(o) => pred(*o),
            Node::Unary(_, a) => a.any_leaf(pred),
            Node::Binary(_, a, b) => a.any_leaf(pred) || b.any_leaf(pred),
        }
    }

    fn as_number(&self) -> Option<f64> {
        match self {
            Node::Leaf(Operand::Number(v)) => Some(*v),
            _ => None,
        }
    }
}

/// Operations on numbers are done at once (with the same functions exmex's own evaluation
/// uses, so the folded number is the one it would compute).
impl Value for Node {
    fn bin(op: Bin, a: Node, b: Node) -> Node {
        match (a.as_number(), b.as_number()) {
            (Some(x), Some(y)) => Node::number(op.apply(x, y)),
            _ => Node::Binary(op, Box::new(a), Box::new(b)),
        }
    }

    fn fun(f: Fun, a: Node) -> Node {
        match a.as_number() {
            Some(x) => Node::number(f.apply(x)),
            None => Node::Unary(f, Box::new(a)),
        }
    }

    fn number(v: f64) -> Node {
        Node::Leaf(Operand::Number(v))
    }
}

/// exmex's default value (it needs one, e.g. for the value of an empty expression).
impl Default for Node {
    fn default() -> Self {
        Node::number(0.0)
    }
}

/// A literal, read as exmex reads it for `f64`.
impl FromStr for Node {
    type Err = std::num::ParseFloatError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        s.parse::<f64>().map(Node::number)
    }
}

/// The tree of `text` as exmex parses it with the literal matcher `L`, each variable read
/// through `resolve`. Errors say what failed (a parse error, an unresolved name).
pub(super) fn trace<L: MatchLiteral>(
    text: &str,
    resolve: impl Fn(&str) -> Option<Operand>,
) -> Result<Node, String> {
    let expr = FlatEx::<Node, Ops, L>::parse(text).map_err(|e| format!("exmex: {}", e.msg()))?;
    let vars = expr
        .var_names()
        .iter()
        .map(|n| {
            resolve(n)
                .map(Node::Leaf)
                .ok_or_else(|| format!("unknown name `{n}`"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    expr.eval(&vars).map_err(|e| format!("exmex: {}", e.msg()))
}
