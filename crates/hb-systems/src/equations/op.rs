//! The operators and functions of the equation language as values ([`Bin`], [`Fun`]): what
//! each computes, in one place for both of their users, exmex's operator factory over `f64`
//! ([`super::dialect::Ops`]) and the compiled evaluator ([`super::program`]), which therefore
//! compute the same numbers.

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Bin {
    /// `a ^ b`: [`pow`].
    Pow,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `sign(a) * b` with `sign(0) = 0` and `NaN` for a `NaN` `a`: the hidden operator of the
    /// `abs` rewrite ([`super::dialect::SIGN_OP`]).
    SignTimes,
}

impl Bin {
    /// `a op b`.
    #[inline(always)]
    pub(super) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Pow => pow(a, b),
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::SignTimes => sign_times(a, b),
        }
    }
}

/// `a ^ b`: `a*a`, `(a*a)*a` and `(a*a)*(a*a)` for `b` = 2, 3, 4 (as a builtin system writes
/// them; `powf` costs about a hundred instructions more and may differ in the last bit),
/// `powf` otherwise. The same at zero, infinities and `NaN`.
#[inline(always)]
pub(super) fn pow(a: f64, b: f64) -> f64 {
    if b == 2.0 {
        a * a
    } else if b == 3.0 {
        a * a * a
    } else if b == 4.0 {
        let s = a * a;
        s * s
    } else {
        a.powf(b)
    }
}

fn sign_times(a: f64, b: f64) -> f64 {
    if a > 0.0 {
        b
    } else if a < 0.0 {
        -b
    } else if a == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// A function of one argument (unary minus included; unary plus is the identity and has no
/// value here).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Fun {
    /// `-a`.
    Neg,
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `tan`.
    Tan,
    /// `asin`.
    Asin,
    /// `acos`.
    Acos,
    /// `atan`.
    Atan,
    /// `sinh`.
    Sinh,
    /// `cosh`.
    Cosh,
    /// `tanh`.
    Tanh,
    /// `asinh`.
    Asinh,
    /// `acosh`.
    Acosh,
    /// `atanh`.
    Atanh,
    /// `exp`.
    Exp,
    /// `sqrt`.
    Sqrt,
    /// The natural logarithm (`ln`, `log`).
    Ln,
    /// `log2`.
    Log2,
    /// `log10`.
    Log10,
}

/// The function of each [`Fun`], in one table for the value at one point ([`Fun::apply`]) and
/// at many ([`Fun::apply_all`]).
macro_rules! functions {
    ($($fun:ident => $f:expr,)*) => {
        impl Fun {
            /// `f(a)`.
            #[inline(always)]
            pub(super) fn apply(self, a: f64) -> f64 {
                match self {
                    $(Fun::$fun => $f(a),)*
                }
            }

            /// `a_j = f(a_j)` for every `j`: [`Fun::apply`] with the choice of function made
            /// once.
            #[inline(always)]
            pub(super) fn apply_all(self, a: &mut [f64]) {
                match self {
                    $(Fun::$fun => a.iter_mut().for_each(|u| *u = $f(*u)),)*
                }
            }
        }
    };
}

functions! {
    Neg => |a: f64| -a,
    Sin => f64::sin,
    Cos => f64::cos,
    Tan => f64::tan,
    Asin => f64::asin,
    Acos => f64::acos,
    Atan => f64::atan,
    Sinh => f64::sinh,
    Cosh => f64::cosh,
    Tanh => f64::tanh,
    Asinh => f64::asinh,
    Acosh => f64::acosh,
    Atanh => f64::atanh,
    Exp => f64::exp,
    Sqrt => f64::sqrt,
    Ln => f64::ln,
    Log2 => f64::log2,
    Log10 => f64::log10,
}

/// A value exmex computes with: `f64` for exmex's own evaluation, a recorded expression tree
/// ([`super::trace::Node`]) for compiling.
pub(super) trait Value: Clone {
    /// `a op b`.
    fn bin(op: Bin, a: Self, b: Self) -> Self;
    /// `f(a)`.
    fn fun(f: Fun, a: Self) -> Self;
    /// A constant.
    fn number(v: f64) -> Self;
}

impl Value for f64 {
    #[inline(always)]
    fn bin(op: Bin, a: f64, b: f64) -> f64 {
        op.apply(a, b)
    }
    #[inline(always)]
    fn fun(f: Fun, a: f64) -> f64 {
        f.apply(a)
    }
    fn number(v: f64) -> f64 {
        v
    }
}
