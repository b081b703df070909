//! The compiled evaluator ([`super::program`]) against exmex's own evaluation of the same
//! expressions, the independent reference: random equations of the whole language and their
//! symbolic derivatives, at random points, must give the same `f64`, bit for bit, one point
//! at a time ([`Program::eval`]) and all samples of a batch at once ([`Program::eval_samples`],
//! with a full-width chunk, an overlapping last chunk and a batch shorter than a chunk).

use exmex::Express;
use hb_core::check::SplitMix;
use hb_core::{SampleBatch, SampleScratch};

use super::compiled::{self, Compiled, Origin, Slot};
use super::dialect::{Expr, FUNCTIONS};
use super::program::Program;
use super::syntax::{self, Role};

/// A random equation over the states `x`, `v`, the parameters `a`, `b`, `t` and `pi`, with
/// every operator and function, sometimes without parentheses (so that exmex's priorities and
/// the `-x^2` and `abs` rewrites matter).
fn random_equation(rng: &mut SplitMix, depth: usize) -> String {
    const LEAVES: &[&str] = &[
        "x", "v", "a", "b", "t", "pi", "2", "3", "4", "0.5", "1e-3", "2.5E+1", "0", "1",
    ];
    let pick = |rng: &mut SplitMix, n: usize| (rng.uniform(0.0, n as f64) as usize).min(n - 1);
    if depth == 0 || rng.uniform(0.0, 1.0) < 0.25 {
        return LEAVES[pick(rng, LEAVES.len())].to_string();
    }
    let e = |rng: &mut SplitMix| random_equation(rng, depth - 1);
    match pick(rng, 5) {
        0 | 1 => {
            let op = ["+", "-", "*", "/", "^"][pick(rng, 5)];
            let (l, r) = (e(rng), e(rng));
            if rng.uniform(0.0, 1.0) < 0.5 {
                format!("{l} {op} {r}")
            } else {
                format!("({l}){op}({r})")
            }
        }
        2 => format!("{}({})", FUNCTIONS[pick(rng, FUNCTIONS.len())], e(rng)),
        3 => format!("-{}", e(rng)),
        _ => format!("({})", e(rng)),
    }
}

fn slot(name: &str) -> Option<Slot> {
    match name {
        "x" => Some(Slot::State(0)),
        "v" => Some(Slot::State(1)),
        "a" => Some(Slot::Parameter(0)),
        "b" => Some(Slot::Parameter(1)),
        "t" => Some(Slot::Time),
        _ => None,
    }
}

/// exmex's value of `expr` at `(t, x, p)`.
fn exmex_value(expr: &Expr, t: f64, x: &[f64], p: &[f64]) -> f64 {
    let vars: Vec<f64> = expr
        .var_names()
        .iter()
        .map(|n| match slot(n) {
            Some(Slot::State(i)) => x[i],
            Some(Slot::Parameter(k)) => p[k],
            Some(Slot::Time) => t,
            None => panic!("unknown name {n}"),
        })
        .collect();
    expr.eval(&vars).unwrap()
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Checks one equation and its derivatives by `x` and `v`; `false` if the language rejects
/// it. Returns the number of expressions compared.
fn check(text: &str, points: &[([f64; 2], [f64; 2], f64)]) -> Option<usize> {
    let role = |n: &str| match slot(n) {
        Some(Slot::State(_)) => Some(Role::State),
        Some(_) => Some(Role::Other),
        None if n == "pi" => Some(Role::Other),
        None => None,
    };
    let prepared = syntax::prepare(text, role).ok()?;
    let expr = Expr::parse(&prepared.text).ok()?;
    let mut exprs = vec![(expr.clone(), Origin::Parsed)];
    for var in ["x", "v"] {
        if let Some(d) = compiled::derivative(&expr, var).unwrap() {
            exprs.push((d, Origin::Derived));
        }
    }
    let compiled: Vec<Compiled> = exprs
        .iter()
        .map(|(e, origin)| Compiled::new(e.clone(), *origin, slot).unwrap())
        .collect();
    let trees: Vec<_> = compiled.iter().map(|c| c.node().clone()).collect();
    let program = Program::new(&trees).unwrap();
    let mut out = vec![0.0; exprs.len()];
    for (x, p, t) in points {
        program.eval(*t, x, p, &mut out);
        for ((e, _), got) in exprs.iter().zip(&out) {
            let want = exmex_value(e, *t, x, p);
            assert!(
                same(*got, want),
                "{got} vs exmex {want} for {} (from {text:?}) at x = {x:?}, p = {p:?}, t = {t}",
                e.unparse()
            );
        }
    }
    // Batches: sample j at the state and time of point j % points.len(), at the parameters of
    // each point in turn; three rounds of the points (more than one chunk, the last
    // overlapping) and one round (less than a chunk).
    for (_, p, _) in points {
        let want: Vec<Vec<f64>> = points
            .iter()
            .map(|(x, _, t)| {
                exprs
                    .iter()
                    .map(|(e, _)| exmex_value(e, *t, x, p))
                    .collect()
            })
            .collect();
        for rounds in [3, 1] {
            let n = rounds * points.len();
            let at = |j: usize| &points[j % points.len()];
            let times: Vec<f64> = (0..n).map(|j| at(j).2).collect();
            let states: Vec<f64> = (0..2)
                .flat_map(|i| (0..n).map(move |j| at(j).0[i]))
                .collect();
            let mut values = vec![0.0; exprs.len() * n];
            let mut scratch = SampleScratch::new(2, exprs.len());
            let mut batch = SampleBatch::new(&times, &states, p, &mut values, &mut scratch)
                .expect("the lengths fit");
            let (samples, out) = batch.parts();
            program.eval_samples(&samples, out);
            for (j, c) in (0..n).flat_map(|j| (0..exprs.len()).map(move |c| (j, c))) {
                let (got, want) = (values[c * n + j], want[j % points.len()][c]);
                assert!(
                    same(got, want),
                    "batched {got} vs exmex {want} for {} (from {text:?}) at sample {j} of {n}, \
                     p = {p:?}",
                    exprs[c].0.unparse()
                );
            }
        }
    }
    Some(exprs.len())
}

#[test]
fn the_compiled_evaluator_computes_what_exmex_computes() {
    // exmex parses and differentiates recursively with large frames (see
    // `EquationSystem::new`): a large stack, as there.
    let run = || {
        let mut rng = SplitMix::new(7);
        let mut points = vec![
            ([0.0, -0.0], [0.0, 1.0], 0.0),
            ([-0.0, 0.0], [-1.0, 0.0], -0.0),
            ([1.0, -1.0], [2.0, -2.0], 1.0),
        ];
        for _ in 0..5 {
            points.push((
                [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)],
                [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)],
                rng.uniform(-5.0, 5.0),
            ));
        }
        let (mut equations, mut expressions) = (0, 0);
        for _ in 0..3000 {
            let text = random_equation(&mut rng, 4);
            if let Some(n) = check(&text, &points) {
                equations += 1;
                expressions += n;
            }
        }
        (equations, expressions)
    };
    let (equations, expressions) = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(run)
        .unwrap()
        .join()
        .unwrap();
    assert!(
        equations > 1500 && expressions > 3000,
        "{equations} equations, {expressions} expressions"
    );
}

#[test]
fn non_finite_constants_in_derivatives_are_read_back() {
    // `x*(1/0)` folds to `x*inf`; its derivative prints as `inf`.
    for text in ["x*(1/0)", "x*(0/0)", "x*(-1/0)", "sqrt(-1)*x^2"] {
        let n = check(text, &[([0.5, 2.0], [0.7, -1.3], 0.1)]);
        assert_eq!(n, Some(2), "{text}");
    }
}
