//! The exmex dialect of user equations: which operators, functions, constants and numeric
//! literals exmex is allowed to see.
//!
//! exmex's default [`exmex::FloatOpsFactory`] is not used as is: it defines the constants `e`,
//! `E`, `PI`, `π`, `TAU` and `τ` (which would silently shadow states or parameters with those
//! names), binary functions `min`, `max` and `atan2` without derivatives, and no `pi`. Its
//! default literal matcher has no exponent notation (`1e-3` fails). [`Ops`] and [`Literals`]
//! fix both; [`Expr`] is the expression type used everywhere in this module.

use exmex::{BinOp, FlatEx, MakeOperators, MatchLiteral, Operator};

use super::op::{Bin, Fun, Value};

/// The name of the time variable.
pub(super) const TIME: &str = "t";

/// The one named constant.
pub(super) const PI_NAME: &str = "pi";

/// The functions an equation may call, each with one argument in parentheses.
///
/// `abs` is not an exmex operator: [`super::syntax`] rewrites `abs(u)` as
/// `(u) * ((u) @ 1)`, see [`SIGN_OP`]. Every other name here is an exmex operator with an exact
/// derivative.
pub(super) const FUNCTIONS: &[&str] = &[
    "abs", "acos", "acosh", "asin", "asinh", "atan", "atanh", "cos", "cosh", "exp", "ln", "log",
    "log10", "log2", "sin", "sinh", "sqrt", "tan", "tanh",
];

/// A hidden binary operator `a @ b = sign(a) * b` (with `sign(0) = 0`), only introduced by the
/// `abs` rewrite; users cannot type `@`.
///
/// exmex has no derivative for `abs`, nor can one be registered. It differentiates an operator
/// it does not know per operand when asked to ([`exmex::MissingOpMode::PerOperand`]):
/// `d(a @ b) = a' @ b'`. So `abs(u) = u * (u @ 1)` differentiates to
/// `u' * (u @ 1) + u * (u' @ 0) = sign(u) u'`, the exact derivative away from `u = 0` and the
/// symmetric (central-difference) value `0` at `u = 0`.
pub(super) const SIGN_OP: &str = "@";

/// The operators of user equations (an exmex operator factory), over `f64` for exmex's own
/// evaluation and over [`super::trace::Node`] for compiling; what each computes is
/// [`Bin::apply`] and [`Fun::apply`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Ops;

impl<T: Value> MakeOperators<T> for Ops {
    fn make<'a>() -> Vec<Operator<'a, T>> {
        // Priorities as in exmex's FloatOpsFactory; "-" above "+" and "/" above "*" give the
        // same values as left-to-right evaluation.
        let bin = |prio, is_commutative, apply: fn(T, T) -> T| BinOp {
            apply,
            prio,
            is_commutative,
        };
        vec![
            Operator::make_bin("^", bin(4, false, |a, b| T::bin(Bin::Pow, a, b))),
            Operator::make_bin("*", bin(2, true, |a, b| T::bin(Bin::Mul, a, b))),
            Operator::make_bin("/", bin(3, false, |a, b| T::bin(Bin::Div, a, b))),
            Operator::make_bin_unary("+", bin(0, true, |a, b| T::bin(Bin::Add, a, b)), |a| a),
            Operator::make_bin_unary("-", bin(1, false, |a, b| T::bin(Bin::Sub, a, b)), |a| {
                T::fun(Fun::Neg, a)
            }),
            Operator::make_bin(SIGN_OP, bin(5, false, |a, b| T::bin(Bin::SignTimes, a, b))),
            Operator::make_unary("sin", |a| T::fun(Fun::Sin, a)),
            Operator::make_unary("cos", |a| T::fun(Fun::Cos, a)),
            Operator::make_unary("tan", |a| T::fun(Fun::Tan, a)),
            Operator::make_unary("asin", |a| T::fun(Fun::Asin, a)),
            Operator::make_unary("acos", |a| T::fun(Fun::Acos, a)),
            Operator::make_unary("atan", |a| T::fun(Fun::Atan, a)),
            Operator::make_unary("sinh", |a| T::fun(Fun::Sinh, a)),
            Operator::make_unary("cosh", |a| T::fun(Fun::Cosh, a)),
            Operator::make_unary("tanh", |a| T::fun(Fun::Tanh, a)),
            Operator::make_unary("asinh", |a| T::fun(Fun::Asinh, a)),
            Operator::make_unary("acosh", |a| T::fun(Fun::Acosh, a)),
            Operator::make_unary("atanh", |a| T::fun(Fun::Atanh, a)),
            Operator::make_unary("exp", |a| T::fun(Fun::Exp, a)),
            Operator::make_unary("sqrt", |a| T::fun(Fun::Sqrt, a)),
            Operator::make_unary("ln", |a| T::fun(Fun::Ln, a)),
            Operator::make_unary("log", |a| T::fun(Fun::Ln, a)),
            Operator::make_unary("log2", |a| T::fun(Fun::Log2, a)),
            Operator::make_unary("log10", |a| T::fun(Fun::Log10, a)),
            Operator::make_constant(PI_NAME, T::number(std::f64::consts::PI)),
        ]
    }
}

/// Numeric literals: `1`, `2.5`, `.5`, `5.`, `1e-3`, `2.5E+4` (an exmex literal matcher).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Literals;

impl MatchLiteral for Literals {
    fn is_literal(text: &str) -> Option<&str> {
        number_prefix(text)
    }
}

/// The numeric literals of the text exmex prints for an expression it made (a derivative):
/// those of [`Literals`] and the non-finite `inf` and `NaN` (Rust's `{:?}` of `f64`, which
/// exmex uses for numbers, e.g. a constant folded from `1/0`). Only for printed text, where
/// every variable is in braces (`{inf}`), so a state named `inf` is not a literal there.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PrintedLiterals;

impl MatchLiteral for PrintedLiterals {
    fn is_literal(text: &str) -> Option<&str> {
        number_prefix(text).or_else(|| {
            ["inf", "NaN"]
                .into_iter()
                .find(|w| text.starts_with(w))
                .map(|w| &text[..w.len()])
        })
    }
}

/// The expression type of user equations and their derivatives.
pub(super) type Expr = FlatEx<f64, Ops, Literals>;

/// The longest numeric literal at the start of `text`, if any: digits with an optional
/// fraction (or a fraction alone) and an optional exponent `e`/`E`, sign, digits. The result
/// always parses as `f64`.
pub(super) fn number_prefix(text: &str) -> Option<&str> {
    let b = text.as_bytes();
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let int = digits(0);
    let mut end = int;
    if b.get(end) == Some(&b'.') {
        let frac = digits(end + 1);
        if int == 0 && frac == 0 {
            return None;
        }
        end += 1 + frac;
    } else if int == 0 {
        return None;
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let mut k = end + 1;
        if matches!(b.get(k), Some(b'+' | b'-')) {
            k += 1;
        }
        let exp = digits(k);
        if exp > 0 {
            end = k + exp;
        }
    }
    Some(&text[..end])
}

/// Whether `c` may start an identifier (exmex: `[a-zA-Zα-ωΑ-Ω_]`).
pub(super) fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || ('α'..='ω').contains(&c) || ('Α'..='Ω').contains(&c)
}

/// Whether `c` may continue an identifier (exmex: `[a-zA-Zα-ωΑ-Ω_0-9]`).
pub(super) fn is_ident_char(c: char) -> bool {
    is_ident_start(c) || c.is_ascii_digit()
}

/// Whether an expression is identically zero as exmex simplified it (it prints as `0.0`).
///
/// Sufficient, not necessary: exmex folds constants and drops zero terms and factors but
/// does not collect like terms, so `x*x - x^2` differentiates to `(x+x)-(x*2.0)`, not `0.0`.
pub(super) fn is_zero(expr: &Expr) -> bool {
    use exmex::Express;
    expr.unparse().trim().parse::<f64>() == Ok(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_prefixes() {
        let cases = [
            ("1", Some("1")),
            ("2.5*x", Some("2.5")),
            (".5", Some(".5")),
            ("5.", Some("5.")),
            ("1e-3", Some("1e-3")),
            ("2.5E+4x", Some("2.5E+4")),
            ("1e", Some("1")),
            ("1e+", Some("1")),
            ("1ex", Some("1")),
            (".", None),
            (".e5", None),
            ("x1", None),
            ("", None),
            ("1..2", Some("1.")),
        ];
        for (text, want) in cases {
            let got = number_prefix(text);
            assert_eq!(got, want, "{text:?}");
            if let Some(n) = got {
                assert!(n.parse::<f64>().is_ok(), "{n:?}");
            }
        }
    }
}
