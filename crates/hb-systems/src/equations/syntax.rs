//! Checking an equation string and turning it into the text handed to exmex.
//!
//! This is a lexer and a two-state (operand / operator) validator, not a parser: it builds no
//! tree. It exists because exmex accepts some strings with a meaning nobody intends and
//! reports others cryptically:
//!
//! * exmex binds unary operators tighter than binary ones, so `-x^2` is `(-x)^2` and
//!   `-sin(x)^2` is `(-sin(x))^2`. The usual reading is `-(x^2)`; parentheses are inserted
//!   around `a^b` whenever a unary sign precedes it.
//! * exmex evaluates `a^b^c` as `(a^b)^c`; the usual reading is `a^(b^c)`. Chains are
//!   rejected with a hint.
//! * `x y` or `2x` fail with "we have 0 ops and 2 node"; `foo(x)` with "a number/variable
//!   cannot be on the right of a closing parenthesis". Both get a message naming the problem.
//! * `{...}` is an exmex variable with an arbitrary name (`{` alone is a variable named ``),
//!   `,` calls binary functions; neither is part of the equation language.
//! * `abs` has no exmex derivative and is rewritten (see [`super::dialect::SIGN_OP`]).
//!
//! Everything that passes is a well-formed infix expression over numbers, known names,
//! `+ - * / ^`, parentheses and one-argument function calls, so exmex parses it.

use super::dialect::{self, FUNCTIONS, SIGN_OP};

/// The longest equation accepted, in characters.
pub(super) const MAX_CHARS: usize = 10_000;

/// The deepest parenthesis nesting accepted (exmex and its derivatives recurse on it).
pub(super) const MAX_DEPTH: usize = 32;

/// The longest text handed to exmex after rewriting (nested `abs` doubles its argument).
pub(super) const MAX_REWRITTEN: usize = 40_000;

/// The most operators and function calls accepted. exmex differentiates recursively with
/// stack frames of tens of kilobytes per level; see `CONSTRUCTION_STACK` in the parent module.
pub(super) const MAX_OPERATORS: usize = 120;

/// What a name in an equation refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Role {
    /// A state variable.
    State,
    /// A parameter, the time `t` or the constant `pi`.
    Other,
}

/// Why an equation was rejected. Offsets are byte offsets into the equation text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum SyntaxError {
    /// Malformed: the message says where (by column) and what; `offset` is where, when one
    /// place is at fault (not for an empty equation).
    Parse {
        message: String,
        offset: Option<usize>,
    },
    /// A name that is not a state, parameter, `t` or `pi`, at `offset`.
    UnknownVariable { name: String, offset: usize },
    /// A call at `offset` of something that is not a function.
    UnknownFunction { name: String, offset: usize },
    /// Over one of the size limits.
    TooComplex(String),
}

impl SyntaxError {
    /// A malformed equation, at byte `offset`.
    fn at(offset: usize, message: String) -> Self {
        Self::Parse {
            message,
            offset: Some(offset),
        }
    }
}

/// An equation checked and rewritten for exmex.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Prepared {
    /// The text to parse with exmex.
    pub text: String,
    /// `false` when the equation is visibly not a polynomial in the states: a function of a
    /// state (including `abs`, whose symbolic second derivative vanishes), a division by a
    /// state, or a power of a state with an exponent other than a literal whole number, or with
    /// a state in the exponent. `true` leaves the decision to symbolic differentiation.
    pub maybe_polynomial: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Num,
    Var(Role),
    Func,
    /// `+` or `-` in front of an operand.
    Sign,
    /// `+ - * / ^` between operands.
    Bin,
    Open,
    Close,
}

#[derive(Clone, Copy, Debug)]
struct Tok<'a> {
    text: &'a str,
    /// 1-based character column.
    col: usize,
    /// Byte offset in the equation.
    start: usize,
    kind: Kind,
}

/// Checks `equation` and returns the text for exmex. `role` classifies names (`None`:
/// unknown).
pub(super) fn prepare(
    equation: &str,
    role: impl Fn(&str) -> Option<Role>,
) -> Result<Prepared, SyntaxError> {
    let chars = equation.chars().count();
    if chars > MAX_CHARS {
        return Err(SyntaxError::TooComplex(format!(
            "it has {chars} characters, at most {MAX_CHARS} are accepted"
        )));
    }
    let toks = lex(equation, &role)?;
    let operators = toks
        .iter()
        .filter(|t| matches!(t.kind, Kind::Bin | Kind::Sign | Kind::Func))
        .count();
    if operators > MAX_OPERATORS {
        return Err(SyntaxError::TooComplex(format!(
            "it has {operators} operators and function calls, at most {MAX_OPERATORS} are \
             accepted"
        )));
    }
    let matching = validate(&toks)?;
    Rewriter::new(&toks, &matching)?.finish()
}

/// Whether the innermost open parenthesis of `toks` (the tokens so far) opens a function's
/// argument, e.g. `cos(` in `cos(t`.
fn inside_call(toks: &[Tok<'_>]) -> bool {
    let mut depth = 0usize;
    for (i, t) in toks.iter().enumerate().rev() {
        match t.kind {
            Kind::Close => depth += 1,
            Kind::Open if depth == 0 => {
                return i > 0 && matches!(toks[i - 1].kind, Kind::Func);
            }
            Kind::Open => depth -= 1,
            _ => {}
        }
    }
    false
}

fn lex<'a>(
    text: &'a str,
    role: &impl Fn(&str) -> Option<Role>,
) -> Result<Vec<Tok<'a>>, SyntaxError> {
    let mut toks: Vec<Tok<'a>> = Vec::new();
    let mut iter = text.char_indices().enumerate().peekable();
    while let Some((col0, (start, c))) = iter.next() {
        let col = col0 + 1;
        if c.is_whitespace() {
            continue;
        }
        let mut take_while = |pred: fn(char) -> bool| {
            let mut end = start + c.len_utf8();
            while let Some((_, (i, d))) = iter.peek().copied() {
                if !pred(d) {
                    break;
                }
                end = i + d.len_utf8();
                iter.next();
            }
            end
        };
        let after_operand = matches!(
            toks.last().map(|t| t.kind),
            Some(Kind::Num | Kind::Var(_) | Kind::Close)
        );
        let kind = if c.is_ascii_digit() || c == '.' {
            let Some(num) = dialect::number_prefix(&text[start..]) else {
                return Err(SyntaxError::at(
                    start,
                    format!("`.` at column {col} is not part of a number"),
                ));
            };
            let end = start + num.len();
            while iter.peek().is_some_and(|(_, (i, _))| *i < end) {
                iter.next();
            }
            toks.push(Tok {
                text: num,
                col,
                start,
                kind: Kind::Num,
            });
            continue;
        } else if dialect::is_ident_start(c) {
            let end = take_while(dialect::is_ident_char);
            let name = &text[start..end];
            toks.push(Tok {
                text: name,
                col,
                start,
                kind: if FUNCTIONS.contains(&name) {
                    Kind::Func
                } else {
                    // Resolved below, once we know whether a `(` follows.
                    Kind::Var(Role::Other)
                },
            });
            continue;
        } else {
            match c {
                '+' | '-' if !after_operand => Kind::Sign,
                '+' | '-' | '*' | '/' | '^' => Kind::Bin,
                '(' => Kind::Open,
                ')' => Kind::Close,
                ',' => {
                    let message = if inside_call(&toks) {
                        format!("`,` at column {col}: functions take one argument")
                    } else {
                        format!(
                            "a stray `,` at column {col}: an equation is one expression (each \
                             state's equation is its own key, e.g. {{ x = \"v\", v = \"-x\" }})"
                        )
                    };
                    return Err(SyntaxError::at(start, message));
                }
                _ => {
                    return Err(SyntaxError::at(
                        start,
                        format!(
                            "unexpected character `{c}` at column {col}; equations use numbers, \
                             names, + - * / ^, parentheses and functions"
                        ),
                    ))
                }
            }
        };
        toks.push(Tok {
            text: &text[start..start + c.len_utf8()],
            col,
            start,
            kind,
        });
    }
    // Resolve names now that the next token is known.
    for k in 0..toks.len() {
        let called = toks.get(k + 1).is_some_and(|t| t.kind == Kind::Open);
        let t = toks[k];
        match t.kind {
            Kind::Func if !called => {
                return Err(SyntaxError::at(
                    t.start,
                    format!(
                        "function `{0}` at column {1} must be followed by `(`, as in `{0}(x)`",
                        t.text, t.col
                    ),
                ))
            }
            Kind::Var(_) => match role(t.text) {
                Some(r) => toks[k].kind = Kind::Var(r),
                None if called => {
                    return Err(SyntaxError::UnknownFunction {
                        name: t.text.to_string(),
                        offset: t.start,
                    })
                }
                None => {
                    return Err(SyntaxError::UnknownVariable {
                        name: t.text.to_string(),
                        offset: t.start,
                    })
                }
            },
            _ => {}
        }
    }
    Ok(toks)
}

/// Checks the operand/operator alternation and the parentheses; returns for each `(` the
/// index of its `)` and vice versa.
fn validate(toks: &[Tok<'_>]) -> Result<Vec<usize>, SyntaxError> {
    if toks.is_empty() {
        return Err(SyntaxError::Parse {
            message: "the equation is empty".into(),
            offset: None,
        });
    }
    let mut matching = vec![usize::MAX; toks.len()];
    let mut open: Vec<usize> = Vec::new();
    let mut want_operand = true;
    let describe = |t: &Tok<'_>| format!("`{}` at column {}", t.text, t.col);
    for (k, t) in toks.iter().enumerate() {
        if want_operand {
            match t.kind {
                Kind::Num | Kind::Var(_) => want_operand = false,
                Kind::Func => {} // validated to be followed by `(`
                Kind::Sign => {}
                Kind::Open => {
                    open.push(k);
                    if open.len() > MAX_DEPTH {
                        return Err(SyntaxError::TooComplex(format!(
                            "parentheses nest deeper than {MAX_DEPTH} levels"
                        )));
                    }
                }
                Kind::Bin | Kind::Close => {
                    // `x**3` (Python, Fortran) is the likely intent of `*` after `*`.
                    let power = t.text == "*" && k > 0 && toks[k - 1].text == "*";
                    let hint = if power {
                        " (powers are written `^`: `x^3`, not `x**3`)"
                    } else {
                        ""
                    };
                    return Err(SyntaxError::at(
                        t.start,
                        format!(
                            "{} where a number, name or `(` was expected{hint}",
                            describe(t)
                        ),
                    ));
                }
            }
        } else {
            match t.kind {
                Kind::Bin => want_operand = true,
                Kind::Close => {
                    let Some(o) = open.pop() else {
                        return Err(SyntaxError::at(
                            t.start,
                            format!("{} has no matching `(`", describe(t)),
                        ));
                    };
                    matching[o] = k;
                    matching[k] = o;
                }
                _ => {
                    return Err(SyntaxError::at(
                        t.start,
                        format!(
                            "missing operator between `{}` and {} (write `*` for products)",
                            toks[k - 1].text,
                            describe(t)
                        ),
                    ))
                }
            }
        }
    }
    if want_operand {
        // Not empty (checked above): the offset is just past the last token.
        let end = toks.last().map_or(0, |t| t.start + t.text.len());
        return Err(SyntaxError::at(
            end,
            "the equation ends where a number, name or `(` was expected".into(),
        ));
    }
    if let Some(&o) = open.last() {
        return Err(SyntaxError::at(
            toks[o].start,
            format!("{} is never closed", describe(&toks[o])),
        ));
    }
    Ok(matching)
}

/// Inserts parentheses around powers after unary signs, rejects power chains, expands `abs`.
struct Rewriter<'t, 'a> {
    toks: &'t [Tok<'a>],
    matching: &'t [usize],
    /// `(` to emit before token `k`.
    opens: Vec<u32>,
    /// `)` to emit after token `k`.
    closes: Vec<u32>,
}

impl<'t, 'a> Rewriter<'t, 'a> {
    fn new(toks: &'t [Tok<'a>], matching: &'t [usize]) -> Result<Self, SyntaxError> {
        let mut rw = Self {
            toks,
            matching,
            opens: vec![0; toks.len()],
            closes: vec![0; toks.len()],
        };
        for k in 0..toks.len() {
            let is_pow = toks[k].kind == Kind::Bin && toks[k].text == "^";
            if is_pow {
                let exp_end = rw.operand_end(rw.skip_signs(k + 1));
                if let Some(next) = toks.get(exp_end).filter(|t| t.text == "^") {
                    return Err(SyntaxError::at(
                        toks[k].start,
                        format!(
                            "`^` at columns {} and {} form a chain `a^b^c`; write `(a^b)^c` \
                             or `a^(b^c)`",
                            toks[k].col, next.col
                        ),
                    ));
                }
            }
            let starts_signs =
                toks[k].kind == Kind::Sign && (k == 0 || toks[k - 1].kind != Kind::Sign);
            if starts_signs {
                let base = rw.skip_signs(k);
                let base_end = rw.operand_end(base);
                if toks.get(base_end).is_some_and(|t| t.text == "^") {
                    let exp_end = rw.operand_end(rw.skip_signs(base_end + 1));
                    rw.opens[base] += 1;
                    rw.closes[exp_end - 1] += 1;
                }
            }
        }
        Ok(rw)
    }

    fn skip_signs(&self, mut k: usize) -> usize {
        while self.toks[k].kind == Kind::Sign {
            k += 1;
        }
        k
    }

    /// One past the operand starting at `k` (a number, a name, a call or a group).
    fn operand_end(&self, k: usize) -> usize {
        match self.toks[k].kind {
            Kind::Func => self.matching[k + 1] + 1,
            Kind::Open => self.matching[k] + 1,
            _ => k + 1,
        }
    }

    fn finish(self) -> Result<Prepared, SyntaxError> {
        let mut text = String::new();
        self.render(0, self.toks.len(), &mut text)?;
        let maybe_polynomial = self.maybe_polynomial();
        Ok(Prepared {
            text,
            maybe_polynomial,
        })
    }

    fn has_state(&self, from: usize, to: usize) -> bool {
        self.toks[from..to]
            .iter()
            .any(|t| t.kind == Kind::Var(Role::State))
    }

    /// See [`Prepared::maybe_polynomial`].
    fn maybe_polynomial(&self) -> bool {
        let toks = self.toks;
        (0..toks.len()).all(|k| match (toks[k].kind, toks[k].text) {
            (Kind::Func, _) => !self.has_state(k + 2, self.matching[k + 1]),
            (Kind::Bin, "/") => {
                // The divisor: an operand, raised to a power if `^` follows (`^` binds tighter).
                let start = self.skip_signs(k + 1);
                let mut end = self.operand_end(start);
                if toks.get(end).is_some_and(|t| t.text == "^") {
                    end = self.operand_end(self.skip_signs(end + 1));
                }
                !self.has_state(start, end)
            }
            (Kind::Bin, "^") => {
                let base_start = match toks[k - 1].kind {
                    Kind::Close => {
                        let open = self.matching[k - 1];
                        if open > 0 && toks[open - 1].kind == Kind::Func {
                            open - 1
                        } else {
                            open
                        }
                    }
                    _ => k - 1,
                };
                let exp_start = k + 1;
                let exp_end = self.operand_end(self.skip_signs(exp_start));
                let whole = exp_end == exp_start + 1
                    && toks[exp_start].kind == Kind::Num
                    && toks[exp_start]
                        .text
                        .parse::<f64>()
                        .is_ok_and(|e| e.fract() == 0.0 && e <= f64::from(u32::MAX));
                !self.has_state(exp_start, exp_end) && (whole || !self.has_state(base_start, k))
            }
            _ => true,
        })
    }

    fn render(&self, from: usize, to: usize, out: &mut String) -> Result<(), SyntaxError> {
        let mut k = from;
        while k < to {
            for _ in 0..self.opens[k] {
                out.push_str("( ");
            }
            let last = if self.toks[k].kind == Kind::Func && self.toks[k].text == "abs" {
                let close = self.matching[k + 1];
                let mut inner = String::new();
                self.render(k + 2, close, &mut inner)?;
                if inner.len() > MAX_REWRITTEN {
                    return Err(too_long());
                }
                // abs(u) = (u) * ((u) @ 1), see dialect::SIGN_OP.
                out.push_str(&format!("( ( {inner}) * ( ( {inner}) {SIGN_OP} 1 ) ) "));
                close
            } else {
                out.push_str(self.toks[k].text);
                out.push(' ');
                k
            };
            for _ in 0..self.closes[last] {
                out.push_str(") ");
            }
            if out.len() > MAX_REWRITTEN {
                return Err(too_long());
            }
            k = last + 1;
        }
        Ok(())
    }
}

fn too_long() -> SyntaxError {
    SyntaxError::TooComplex(format!(
        "rewritten for exmex (`abs(u)` becomes `u * sign(u)`) it exceeds {MAX_REWRITTEN} \
         characters"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn role(name: &str) -> Option<Role> {
        match name {
            "x" | "v" => Some(Role::State),
            "a" | "b" | "t" | "pi" => Some(Role::Other),
            _ => None,
        }
    }

    fn text(eq: &str) -> String {
        prepare(eq, role).unwrap().text.split_whitespace().collect()
    }

    #[test]
    fn rewrites() {
        assert_eq!(text("-x^2"), "-(x^2)");
        assert_eq!(text("a*-x^-2*b"), "a*-(x^-2)*b");
        assert_eq!(text("--sin(x)^(a+1)"), "--(sin(x)^(a+1))");
        assert_eq!(text("-(x)^2"), "-((x)^2)");
        assert_eq!(text("x^2 - v^2"), "x^2-v^2");
        assert_eq!(text("2^-x"), "2^-x");
        assert_eq!(text("1e-3*x"), "1e-3*x");
        assert_eq!(text("abs(x)"), "((x)*((x)@1))");
        assert_eq!(text("-abs(-x^2)^2"), "-(((-(x^2))*((-(x^2))@1))^2)");
        let poly = |eq| prepare(eq, role).unwrap().maybe_polynomial;
        for eq in [
            "x*v^3", "abs(a)*x", "x/2", "x/a^2", "(x+v)^3", "a^b*x", "sin(a)^x",
        ] {
            assert_eq!(poly(eq), !eq.ends_with("^x"), "{eq}");
        }
        for eq in [
            "abs(x)", "sin(x)", "a/x", "a/(2*v)", "a/x^2", "x^2.5", "x^a", "2^x", "x^-1",
        ] {
            assert!(!poly(eq), "{eq}");
        }
        assert_eq!(text("x\t+\nv"), "x+v");
    }

    #[test]
    fn a_comma_is_called_what_it_is() {
        let message = |eq| match prepare(eq, role) {
            Err(SyntaxError::Parse { message, .. }) => message,
            other => format!("{other:?}"),
        };
        assert!(message("cos(t, x)").contains("functions take one argument"));
        assert!(message("sin((x + 1), v)").contains("functions take one argument"));
        for eq in ["x + , v", "x, v", "(x, v)", "cos(t) , x"] {
            assert!(message(eq).contains("a stray `,`"), "{eq}: {}", message(eq));
        }
    }

    #[test]
    fn rejects() {
        for bad in [
            "",
            " ",
            "x +",
            "(((",
            "x^^2",
            "sin()",
            "x y",
            "2x",
            "2 3",
            "x^2^3",
            "x^-v^2",
            "sin x",
            "sin",
            "()",
            "x)",
            "(x",
            ")x(",
            "x(v)",
            "1..2",
            ".",
            "x@v",
            "{x}",
            "x,v",
            "*x",
            "x*",
            "+",
            "-",
            "é",
            "µ+1",
            "1e",
            "x.v",
            "a b c",
            "sin(x)(v)",
            "abs",
        ] {
            assert!(prepare(bad, role).is_err(), "{bad:?} should be rejected");
        }
        assert_eq!(
            prepare("foo(x)", role),
            Err(SyntaxError::UnknownFunction {
                name: "foo".into(),
                offset: 0
            })
        );
        assert_eq!(
            prepare("x + y", role),
            Err(SyntaxError::UnknownVariable {
                name: "y".into(),
                offset: 4
            })
        );
        let deep = format!("{}x{}", "(".repeat(40), ")".repeat(40));
        assert!(matches!(
            prepare(&deep, role),
            Err(SyntaxError::TooComplex(_))
        ));
        let nested = format!("{}x{}", "abs(".repeat(20), ")".repeat(20));
        assert!(matches!(
            prepare(&nested, role),
            Err(SyntaxError::TooComplex(_))
        ));
    }

    #[test]
    fn python_powers_get_a_hint() {
        let message = |eq: &str| match prepare(eq, role) {
            Err(SyntaxError::Parse { message, .. }) => message,
            other => panic!("{eq:?}: {other:?}"),
        };
        assert!(message("-x**3").contains("powers are written `^`: `x^3`, not `x**3`"));
        // Not for other doubled operators.
        assert!(!message("x*/v").contains("x^3"));
    }

    #[test]
    fn offsets_point_at_the_fault() {
        let offset = |eq: &str| match prepare(eq, role) {
            Err(SyntaxError::Parse { offset, .. }) => offset,
            other => panic!("{eq:?}: {other:?}"),
        };
        let cases: &[(&str, Option<usize>)] = &[
            ("", None),
            ("x +", Some(3)),
            ("x + (v", Some(4)),
            ("x^^2", Some(2)),
            ("2x", Some(1)),
            ("x)", Some(1)),
            ("é + x", Some(0)),
            ("x + é", Some(4)),
            ("αx + é", Some(6)),
            ("x,v", Some(1)),
            ("sin + x", Some(0)),
            ("x^2^3", Some(1)),
            ("x + .", Some(4)),
        ];
        for (eq, want) in cases {
            assert_eq!(offset(eq), *want, "{eq:?}");
        }
    }
}
