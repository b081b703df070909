//! [`Program::eval_samples`]: a compiled program run over all collocation samples of an orbit
//! at once, each instruction applied to a column of samples, so that the interpreter's
//! dispatch is paid once per instruction and column instead of once per instruction and
//! sample.
//!
//! The samples are taken [`WIDTH`] at a time (the last chunk ends at the last sample and may
//! overlap the one before: its overlapping samples are computed again, to the same values, so
//! that every chunk has the full width the compiler unrolls and vectorises for; fewer samples
//! than that take a slower path of the same code); the machine's accumulator and stack are
//! columns of that width, in one fixed array on the call stack sized by the program's depth
//! (at most [`MAX_STACK`] slots, checked when it was compiled), so nothing allocates however
//! many names, numbers and slots an expression has. The top of the stack is the accumulator
//! (a push moves the top, nothing is copied). Each sample sees the operations of
//! [`Program::eval`] in the same order with the same functions ([`Bin::apply`],
//! [`Fun::apply`], [`pow`]), so the values are those of [`Program::eval`] at each sample,
//! bit for bit, and therefore exmex's.

use hb_core::Samples;

use super::op::{pow, Bin};
use super::program::{Ins, Operand, Program, MAX_STACK};

/// The samples one column holds.
const WIDTH: usize = 16;

/// One column of the machine.
type Column = [f64; WIDTH];

impl Program {
    /// Writes expression `i` at every sample of `at` into `out[i * N .. (i + 1) * N]` (as far
    /// as `out` reaches), `N = at.len()`. The states are read state-major from `at`.
    pub(super) fn eval_samples(&self, at: &Samples<'_>, out: &mut [f64]) {
        // Two stack sizes, so that the common small expression does not clear 8 kB.
        if self.depth() < 8 {
            self.columns::<8>(at, out)
        } else {
            self.columns::<{ MAX_STACK + 1 }>(at, out)
        }
    }

    fn columns<const S: usize>(&self, at: &Samples<'_>, out: &mut [f64]) {
        let n = at.len();
        let mut stack = [[0.0; WIDTH]; S];
        if n < WIDTH {
            Chunk { at, j0: 0, w: n }.run(self.code(), &mut stack, out);
            return;
        }
        let mut j0 = 0;
        loop {
            Chunk { at, j0, w: WIDTH }.full(self.code(), &mut stack, out);
            if j0 + WIDTH == n {
                return;
            }
            j0 = (j0 + WIDTH).min(n - WIDTH);
        }
    }
}

/// Samples `j0 .. j0 + w` of `at`.
struct Chunk<'c, 'a> {
    at: &'c Samples<'a>,
    j0: usize,
    w: usize,
}

/// An operand over a chunk: a column of values or one value for all.
#[derive(Clone, Copy)]
enum Arg<'c> {
    Column(&'c [f64]),
    Scalar(f64),
}

impl<'c> Chunk<'c, '_> {
    fn state(&self, i: usize) -> Arg<'c> {
        Arg::Column(&self.at.state(i)[self.j0..self.j0 + self.w])
    }

    fn time(&self) -> Arg<'c> {
        Arg::Column(&self.at.times()[self.j0..self.j0 + self.w])
    }

    fn parameter(&self, k: usize) -> Arg<'c> {
        Arg::Scalar(self.at.parameters()[k])
    }

    fn arg(&self, o: Operand) -> Arg<'c> {
        match o {
            Operand::State(i) => self.state(i),
            Operand::Parameter(k) => self.parameter(k),
            Operand::Time => self.time(),
            Operand::Number(v) => Arg::Scalar(v),
        }
    }

    /// [`Chunk::run`] for a chunk of [`WIDTH`] samples, with that width known to the compiler.
    #[inline(never)]
    fn full(&self, code: &[Ins], stack: &mut [Column], out: &mut [f64]) {
        debug_assert_eq!(self.w, WIDTH);
        Chunk { w: WIDTH, ..*self }.run(code, stack, out)
    }

    /// Runs `code` over the chunk; `stack[sp]` is the accumulator.
    #[inline(always)]
    fn run(&self, code: &[Ins], stack: &mut [Column], out: &mut [f64]) {
        let (n, w) = (self.at.len(), self.w);
        let mut sp = 0;
        for ins in code {
            let acc = &mut stack[sp][..w];
            match *ins {
                Ins::LoadState(a) => sp = load(stack, sp, w, self.state(a)),
                Ins::LoadParameter(a) => sp = load(stack, sp, w, self.parameter(a)),
                Ins::LoadTime => sp = load(stack, sp, w, self.time()),
                Ins::LoadNumber(a) => sp = load(stack, sp, w, Arg::Scalar(a)),
                Ins::AddState(a) => binary(acc, self.state(a), Bin::Add, false),
                Ins::AddParameter(a) => binary(acc, self.parameter(a), Bin::Add, false),
                Ins::AddTime => binary(acc, self.time(), Bin::Add, false),
                Ins::AddNumber(a) => binary(acc, Arg::Scalar(a), Bin::Add, false),
                Ins::SubState(a) => binary(acc, self.state(a), Bin::Sub, false),
                Ins::SubParameter(a) => binary(acc, self.parameter(a), Bin::Sub, false),
                Ins::SubTime => binary(acc, self.time(), Bin::Sub, false),
                Ins::SubNumber(a) => binary(acc, Arg::Scalar(a), Bin::Sub, false),
                Ins::MulState(a) => binary(acc, self.state(a), Bin::Mul, false),
                Ins::MulParameter(a) => binary(acc, self.parameter(a), Bin::Mul, false),
                Ins::MulTime => binary(acc, self.time(), Bin::Mul, false),
                Ins::MulNumber(a) => binary(acc, Arg::Scalar(a), Bin::Mul, false),
                Ins::DivState(a) => binary(acc, self.state(a), Bin::Div, false),
                Ins::DivParameter(a) => binary(acc, self.parameter(a), Bin::Div, false),
                Ins::DivTime => binary(acc, self.time(), Bin::Div, false),
                Ins::DivNumber(a) => binary(acc, Arg::Scalar(a), Bin::Div, false),
                Ins::RevSubState(a) => binary(acc, self.state(a), Bin::Sub, true),
                Ins::RevSubParameter(a) => binary(acc, self.parameter(a), Bin::Sub, true),
                Ins::RevSubTime => binary(acc, self.time(), Bin::Sub, true),
                Ins::RevSubNumber(a) => binary(acc, Arg::Scalar(a), Bin::Sub, true),
                Ins::RevDivState(a) => binary(acc, self.state(a), Bin::Div, true),
                Ins::RevDivParameter(a) => binary(acc, self.parameter(a), Bin::Div, true),
                Ins::RevDivTime => binary(acc, self.time(), Bin::Div, true),
                Ins::RevDivNumber(a) => binary(acc, Arg::Scalar(a), Bin::Div, true),
                Ins::Right(op, o) => binary(acc, self.arg(o), op, false),
                Ins::Left(op, o) => binary(acc, self.arg(o), op, true),
                Ins::Fun(f) => f.apply_all(acc),
                Ins::Pop(op) => sp = pop(stack, sp, w, op, false),
                Ins::PopSwapped(op) => sp = pop(stack, sp, w, op, true),
                Ins::Square => acc.iter_mut().for_each(|u| *u = pow(*u, 2.0)),
                Ins::Cube => acc.iter_mut().for_each(|u| *u = pow(*u, 3.0)),
                Ins::Fourth => acc.iter_mut().for_each(|u| *u = pow(*u, 4.0)),
                Ins::Store(i) => {
                    let from = i * n + self.j0;
                    if let Some(o) = out.get_mut(from..from + w) {
                        o.copy_from_slice(acc);
                    }
                    sp = 0;
                }
            }
        }
    }
}

/// Pushes `arg` (the accumulator becomes it); returns the new top.
#[inline(always)]
fn load(stack: &mut [Column], sp: usize, w: usize, arg: Arg<'_>) -> usize {
    let top = &mut stack[sp + 1][..w];
    match arg {
        Arg::Column(c) => top.copy_from_slice(c),
        Arg::Scalar(v) => top.fill(v),
    }
    sp + 1
}

/// `acc = f(acc, arg)` at each sample.
#[inline(always)]
fn right(acc: &mut [f64], arg: Arg<'_>, f: impl Fn(f64, f64) -> f64) {
    match arg {
        Arg::Column(c) => acc.iter_mut().zip(c).for_each(|(u, &v)| *u = f(*u, v)),
        Arg::Scalar(v) => acc.iter_mut().for_each(|u| *u = f(*u, v)),
    }
}

/// `acc = acc op arg`, or `arg op acc` if `reversed`, with the choice of operator made once
/// (each arm is [`Bin::apply`] of a known operator).
#[inline(always)]
fn binary(acc: &mut [f64], arg: Arg<'_>, op: Bin, reversed: bool) {
    match (op, reversed) {
        (Bin::Add, _) => right(acc, arg, |u, v| Bin::Add.apply(u, v)),
        (Bin::Mul, _) => right(acc, arg, |u, v| Bin::Mul.apply(u, v)),
        (Bin::Sub, false) => right(acc, arg, |u, v| Bin::Sub.apply(u, v)),
        (Bin::Sub, true) => right(acc, arg, |u, v| Bin::Sub.apply(v, u)),
        (Bin::Div, false) => right(acc, arg, |u, v| Bin::Div.apply(u, v)),
        (Bin::Div, true) => right(acc, arg, |u, v| Bin::Div.apply(v, u)),
        (op, false) => right(acc, arg, |u, v| op.apply(u, v)),
        (op, true) => right(acc, arg, |u, v| op.apply(v, u)),
    }
}

/// `acc = pop() op acc` (or `acc op pop()` if `swapped`); returns the new top.
#[inline(always)]
fn pop(stack: &mut [Column], sp: usize, w: usize, op: Bin, swapped: bool) -> usize {
    let (below, top) = stack.split_at_mut(sp);
    let (under, acc) = (&mut below[sp - 1][..w], &top[0][..w]);
    binary(under, Arg::Column(acc), op, swapped);
    sp - 1
}
