//! [`Program`]: several expression trees compiled into one flat instruction list over `f64`,
//! evaluated at a point `(t, x, p)` into an output slice, with a small fixed stack and no
//! allocation.
//!
//! The machine has an accumulator and a stack. A binary operator whose operand is a leaf (a
//! state, a parameter, `t` or a number) reads it directly (`Right`, `Left`), so most
//! instructions neither push nor pop; two subtrees are evaluated the deeper first
//! (Sethi-Ullman order), so the stack never holds more values than the tree's Strahler number,
//! at most `log2` of its number of leaves plus one: the 64 slots of the largest stack size
//! cannot be exceeded by an expression that fits in memory, however many names, numbers and
//! operators it has ([`Program::new`] checks it anyway). Evaluating a subtree earlier or
//! later does not change a value (no operation has side effects), and every operator keeps
//! its operand order and its function ([`Bin::apply`], [`Fun::apply`], as in exmex's
//! evaluation), so each result is the one exmex computes, bit for bit (a `NaN` may carry
//! another payload). A power by the number 2, 3 or 4 is its own instruction, the
//! multiplications [`super::op::pow`] does for it; the identities `u - 0`, `u + (-0)`, `u * 1`,
//! `u / 1` that exmex's derivatives are full of are dropped.
//!
//! Why not exmex's own `eval`: it copies the value of every node of its flat form into a fresh
//! 32-slot `SmallVec` before evaluating it (`eval_flatex_cloning`; allocating above 32 nodes),
//! and takes the variables as one slice in alphabetical order, which the caller must fill. On
//! the user Duffing at H = 7 (callgrind, instructions per call) that made a residual cost
//! 55,400 instructions against the builtin's 12,000 (4.6x) and a Jacobian 74,700 against 23,900
//! (3.1x); with this evaluator they are 20,400 and 30,400 (docs/performance.md, `user_defined`).

use super::op::{pow, Bin, Fun};
use super::trace::Node;

/// Where an instruction reads a value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Operand {
    /// `x[i]`.
    State(usize),
    /// `p[k]`.
    Parameter(usize),
    /// `t`.
    Time,
    /// A number.
    Number(f64),
}

impl Operand {
    #[inline(always)]
    fn value(self, t: f64, x: &[f64], p: &[f64]) -> f64 {
        match self {
            Operand::State(i) => x[i],
            Operand::Parameter(k) => p[k],
            Operand::Time => t,
            Operand::Number(v) => v,
        }
    }
}

/// One instruction; `acc` is the accumulator. The four arithmetic operators with a leaf
/// operand have one instruction per operand kind (one dispatch per instruction, the point of
/// this layout); `Right` and `Left` are the general forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Ins {
    /// Pushes `acc`, then `acc` = x[i].
    LoadState(usize),
    /// Pushes `acc`, then `acc` = p[k].
    LoadParameter(usize),
    /// Pushes `acc`, then `acc` = t.
    LoadTime,
    /// Pushes `acc`, then `acc` = a number.
    LoadNumber(f64),
    /// `acc = acc + operand`, the operand x[i].
    AddState(usize),
    /// `acc = acc + operand`, the operand p[k].
    AddParameter(usize),
    /// `acc = acc + operand`, the operand t.
    AddTime,
    /// `acc = acc + operand`, the operand a number.
    AddNumber(f64),
    /// `acc = acc - operand`, the operand x[i].
    SubState(usize),
    /// `acc = acc - operand`, the operand p[k].
    SubParameter(usize),
    /// `acc = acc - operand`, the operand t.
    SubTime,
    /// `acc = acc - operand`, the operand a number.
    SubNumber(f64),
    /// `acc = acc * operand`, the operand x[i].
    MulState(usize),
    /// `acc = acc * operand`, the operand p[k].
    MulParameter(usize),
    /// `acc = acc * operand`, the operand t.
    MulTime,
    /// `acc = acc * operand`, the operand a number.
    MulNumber(f64),
    /// `acc = acc / operand`, the operand x[i].
    DivState(usize),
    /// `acc = acc / operand`, the operand p[k].
    DivParameter(usize),
    /// `acc = acc / operand`, the operand t.
    DivTime,
    /// `acc = acc / operand`, the operand a number.
    DivNumber(f64),
    /// `acc = operand - acc`, the operand x[i].
    RevSubState(usize),
    /// `acc = operand - acc`, the operand p[k].
    RevSubParameter(usize),
    /// `acc = operand - acc`, the operand t.
    RevSubTime,
    /// `acc = operand - acc`, the operand a number.
    RevSubNumber(f64),
    /// `acc = operand / acc`, the operand x[i].
    RevDivState(usize),
    /// `acc = operand / acc`, the operand p[k].
    RevDivParameter(usize),
    /// `acc = operand / acc`, the operand t.
    RevDivTime,
    /// `acc = operand / acc`, the operand a number.
    RevDivNumber(f64),
    /// `acc = acc op operand`.
    Right(Bin, Operand),
    /// `acc = operand op acc`.
    Left(Bin, Operand),
    /// `acc = pop() op acc`.
    Pop(Bin),
    /// `acc = acc op pop()`.
    PopSwapped(Bin),
    /// `acc = f(acc)`.
    Fun(Fun),
    /// `acc = acc ^ 2`.
    Square,
    /// `acc = acc ^ 3`.
    Cube,
    /// `acc = acc ^ 4`.
    Fourth,
    /// `out[i] = acc`; empties the stack.
    Store(usize),
}

impl Ins {
    /// `Load` of `o`.
    fn load(o: Operand) -> Ins {
        match o {
            Operand::State(a) => Ins::LoadState(a),
            Operand::Parameter(a) => Ins::LoadParameter(a),
            Operand::Time => Ins::LoadTime,
            Operand::Number(a) => Ins::LoadNumber(a),
        }
    }

    /// `acc = acc op o`, or `acc = o op acc` if `reversed`.
    fn with(op: Bin, o: Operand, reversed: bool) -> Ins {
        // `+` and `*` are commutative in floating point too (the same value, NaN for NaN).
        let fused = match (op, reversed) {
            (Bin::Add, _) => "Add",
            (Bin::Mul, _) => "Mul",
            (Bin::Sub, false) => "Sub",
            (Bin::Div, false) => "Div",
            (Bin::Sub, true) => "RevSub",
            (Bin::Div, true) => "RevDiv",
            (_, false) => return Ins::Right(op, o),
            (_, true) => return Ins::Left(op, o),
        };
        match (fused, o) {
            ("Add", Operand::State(a)) => Ins::AddState(a),
            ("Add", Operand::Parameter(a)) => Ins::AddParameter(a),
            ("Add", Operand::Time) => Ins::AddTime,
            ("Add", Operand::Number(a)) => Ins::AddNumber(a),
            ("Sub", Operand::State(a)) => Ins::SubState(a),
            ("Sub", Operand::Parameter(a)) => Ins::SubParameter(a),
            ("Sub", Operand::Time) => Ins::SubTime,
            ("Sub", Operand::Number(a)) => Ins::SubNumber(a),
            ("Mul", Operand::State(a)) => Ins::MulState(a),
            ("Mul", Operand::Parameter(a)) => Ins::MulParameter(a),
            ("Mul", Operand::Time) => Ins::MulTime,
            ("Mul", Operand::Number(a)) => Ins::MulNumber(a),
            ("Div", Operand::State(a)) => Ins::DivState(a),
            ("Div", Operand::Parameter(a)) => Ins::DivParameter(a),
            ("Div", Operand::Time) => Ins::DivTime,
            ("Div", Operand::Number(a)) => Ins::DivNumber(a),
            ("RevSub", Operand::State(a)) => Ins::RevSubState(a),
            ("RevSub", Operand::Parameter(a)) => Ins::RevSubParameter(a),
            ("RevSub", Operand::Time) => Ins::RevSubTime,
            ("RevSub", Operand::Number(a)) => Ins::RevSubNumber(a),
            ("RevDiv", Operand::State(a)) => Ins::RevDivState(a),
            ("RevDiv", Operand::Parameter(a)) => Ins::RevDivParameter(a),
            ("RevDiv", Operand::Time) => Ins::RevDivTime,
            ("RevDiv", Operand::Number(a)) => Ins::RevDivNumber(a),
            _ => Ins::Right(op, o),
        }
    }
}

/// The largest stack a program may need.
pub(super) const MAX_STACK: usize = 64;

/// Expressions compiled to one instruction list; [`Program::eval`] writes the value of
/// expression `i` into `out[i]`.
#[derive(Clone, Debug, Default)]
pub(super) struct Program {
    code: Vec<Ins>,
    /// The most stack slots the code uses.
    depth: usize,
}

impl Program {
    /// Compiles `trees`, expression `i` to be written into `out[i]`. An error if the stack
    /// would need more than 64 slots (a tree with about `2^63` leaves, so never in practice).
    pub(super) fn new(trees: &[Node]) -> Result<Self, String> {
        let mut code = Vec::new();
        for (i, tree) in trees.iter().enumerate() {
            let mut arena = Vec::new();
            let root = lower(tree, &mut arena);
            emit(&arena, root, &mut code);
            code.push(Ins::Store(i));
        }
        let depth = depth(&code);
        if depth > MAX_STACK {
            return Err(format!(
                "its evaluation needs {depth} stack slots, at most {MAX_STACK} are supported"
            ));
        }
        Ok(Self { code, depth })
    }

    /// The instructions.
    pub(super) fn code(&self) -> &[Ins] {
        &self.code
    }

    /// The most stack slots the code uses (at most [`MAX_STACK`]).
    pub(super) fn depth(&self) -> usize {
        self.depth
    }

    /// Writes expression `i` at `(t, x, p)` into `out[i]` (as far as `out` reaches).
    #[inline]
    pub(super) fn eval(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        // Two stack sizes, so that the common small expression does not clear 512 bytes.
        if self.depth <= 8 {
            self.run::<8>(t, x, p, out)
        } else {
            self.run::<MAX_STACK>(t, x, p, out)
        }
    }

    #[inline]
    fn run<const N: usize>(&self, t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        let mut stack = [0.0; N];
        let mut sp = 0;
        let mut acc = 0.0;
        for ins in &self.code {
            match *ins {
                Ins::LoadState(a) => {
                    stack[sp] = acc;
                    sp += 1;
                    acc = x[a];
                }
                Ins::LoadParameter(a) => {
                    stack[sp] = acc;
                    sp += 1;
                    acc = p[a];
                }
                Ins::LoadTime => {
                    stack[sp] = acc;
                    sp += 1;
                    acc = t;
                }
                Ins::LoadNumber(a) => {
                    stack[sp] = acc;
                    sp += 1;
                    acc = a;
                }
                Ins::AddState(a) => acc += x[a],
                Ins::AddParameter(a) => acc += p[a],
                Ins::AddTime => acc += t,
                Ins::AddNumber(a) => acc += a,
                Ins::SubState(a) => acc -= x[a],
                Ins::SubParameter(a) => acc -= p[a],
                Ins::SubTime => acc -= t,
                Ins::SubNumber(a) => acc -= a,
                Ins::MulState(a) => acc *= x[a],
                Ins::MulParameter(a) => acc *= p[a],
                Ins::MulTime => acc *= t,
                Ins::MulNumber(a) => acc *= a,
                Ins::DivState(a) => acc /= x[a],
                Ins::DivParameter(a) => acc /= p[a],
                Ins::DivTime => acc /= t,
                Ins::DivNumber(a) => acc /= a,
                Ins::RevSubState(a) => acc = x[a] - acc,
                Ins::RevSubParameter(a) => acc = p[a] - acc,
                Ins::RevSubTime => acc = t - acc,
                Ins::RevSubNumber(a) => acc = a - acc,
                Ins::RevDivState(a) => acc = x[a] / acc,
                Ins::RevDivParameter(a) => acc = p[a] / acc,
                Ins::RevDivTime => acc = t / acc,
                Ins::RevDivNumber(a) => acc = a / acc,
                Ins::Right(op, o) => acc = op.apply(acc, o.value(t, x, p)),
                Ins::Left(op, o) => acc = op.apply(o.value(t, x, p), acc),
                Ins::Fun(f) => acc = f.apply(acc),
                Ins::Pop(op) => {
                    sp -= 1;
                    acc = op.apply(stack[sp], acc);
                }
                Ins::PopSwapped(op) => {
                    sp -= 1;
                    acc = op.apply(acc, stack[sp]);
                }
                Ins::Square => acc = pow(acc, 2.0),
                Ins::Cube => acc = pow(acc, 3.0),
                Ins::Fourth => acc = pow(acc, 4.0),
                Ins::Store(i) => {
                    if let Some(o) = out.get_mut(i) {
                        *o = acc;
                    }
                    sp = 0;
                }
            }
        }
    }
}

/// A tree node with the stack it needs, children before parents.
struct Lowered {
    kind: Kind,
    need: usize,
}

enum Kind {
    Leaf(Operand),
    Unary(Fun, usize),
    /// `u^n` by multiplication, `n` in 2..=4.
    Power(u8, usize),
    Binary(Bin, usize, usize),
}

/// Appends `tree` to `arena` (children first) and returns its index.
fn lower(tree: &Node, arena: &mut Vec<Lowered>) -> usize {
    let leaf = |n: &Node| match n {
        Node::Leaf(o) => Some(*o),
        _ => None,
    };
    let (kind, need) = match tree {
        Node::Leaf(o) => (Kind::Leaf(*o), 1),
        Node::Unary(f, a) => {
            let a = lower(a, arena);
            (Kind::Unary(*f, a), arena[a].need)
        }
        Node::Binary(op, a, b) if is_identity(*op, leaf(b)) => return lower(a, arena),
        Node::Binary(op, a, b) => {
            let power = match (op, leaf(b)) {
                (Bin::Pow, Some(Operand::Number(e))) => {
                    [2u8, 3, 4].into_iter().find(|&n| e == f64::from(n))
                }
                _ => None,
            };
            let a = lower(a, arena);
            if let Some(n) = power {
                (Kind::Power(n, a), arena[a].need)
            } else {
                let b = lower(b, arena);
                let (na, nb) = (arena[a].need, arena[b].need);
                let need = match (&arena[a].kind, &arena[b].kind) {
                    (_, Kind::Leaf(_)) => na,
                    (Kind::Leaf(_), _) => nb,
                    _ if na == nb => na + 1,
                    _ => na.max(nb),
                };
                (Kind::Binary(*op, a, b), need)
            }
        }
    };
    arena.push(Lowered { kind, need });
    arena.len() - 1
}

/// Whether `u op b` is `u` for every `u`, bit for bit (up to the payload of a `NaN`): `u - 0`,
/// `u + (-0)`, `u * 1`, `u / 1` (exmex leaves such terms in derivatives, e.g.
/// `((-2.0*{zeta})-0.0)-0.0`). Not `u + 0`, which is `+0` for `u = -0`.
fn is_identity(op: Bin, b: Option<Operand>) -> bool {
    let Some(Operand::Number(b)) = b else {
        return false;
    };
    match op {
        Bin::Sub => b == 0.0 && b.is_sign_positive(),
        Bin::Add => b == 0.0 && b.is_sign_negative(),
        Bin::Mul | Bin::Div => b == 1.0,
        _ => false,
    }
}

/// Appends the code that leaves the value of `arena[at]` in the accumulator.
fn emit(arena: &[Lowered], at: usize, code: &mut Vec<Ins>) {
    match arena[at].kind {
        Kind::Leaf(o) => code.push(Ins::load(o)),
        Kind::Unary(f, a) => {
            emit(arena, a, code);
            code.push(Ins::Fun(f));
        }
        Kind::Power(n, a) => {
            emit(arena, a, code);
            code.push(match n {
                2 => Ins::Square,
                3 => Ins::Cube,
                _ => Ins::Fourth,
            });
        }
        Kind::Binary(op, a, b) => match (&arena[a].kind, &arena[b].kind) {
            (_, Kind::Leaf(o)) => {
                emit(arena, a, code);
                code.push(Ins::with(op, *o, false));
            }
            (Kind::Leaf(o), _) => {
                emit(arena, b, code);
                code.push(Ins::with(op, *o, true));
            }
            _ if arena[b].need > arena[a].need => {
                emit(arena, b, code);
                emit(arena, a, code);
                code.push(Ins::PopSwapped(op));
            }
            _ => {
                emit(arena, a, code);
                emit(arena, b, code);
                code.push(Ins::Pop(op));
            }
        },
    }
}

/// The most stack slots `code` uses.
fn depth(code: &[Ins]) -> usize {
    let (mut sp, mut max) = (0usize, 0);
    for ins in code {
        match ins {
            Ins::LoadState(_) | Ins::LoadParameter(_) | Ins::LoadTime | Ins::LoadNumber(_) => {
                sp += 1;
                max = max.max(sp);
            }
            Ins::Pop(_) | Ins::PopSwapped(_) => sp = sp.saturating_sub(1),
            Ins::Store(_) => sp = 0,
            _ => {}
        }
    }
    max
}
