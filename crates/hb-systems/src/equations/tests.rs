//! Tests of [`EquationSystem`]: conformance, agreement with the builtin Duffing, the builder,
//! errors and their locations, hostile input, semantics of the equation language, allocation
//! and cost.

use super::*;
use hb_core::check::{check_dynamics, SplitMix};
use hb_core::{HbProblem, SampleBatch, SampleScratch};
use std::panic::{catch_unwind, AssertUnwindSafe};

const DUFFING_V: &str = "-2*zeta*v - x - gamma*x^3 + F*cos(Omega*t)";

fn duffing_params() -> Vec<(String, f64)> {
    [("zeta", 0.05), ("gamma", 0.1), ("F", 0.5), ("Omega", 1.0)]
        .iter()
        .map(|(n, v)| (n.to_string(), *v))
        .collect()
}

fn user_duffing() -> EquationSystem {
    EquationSystem::new(
        "user-duffing",
        vec!["x".into(), "v".into()],
        [("x", "v"), ("v", DUFFING_V)],
        duffing_params(),
        FrequencyKind::Parameter(3),
    )
    .unwrap()
}

/// A one-or-two-state system with parameters `a`, `b` (defaults 0.7, -1.3).
fn system(states: &[&str], equations: &[(&str, &str)]) -> Result<EquationSystem, EquationError> {
    EquationSystem::new(
        "test",
        states.iter().map(|s| s.to_string()).collect(),
        equations.iter().copied(),
        vec![("a".into(), 0.7), ("b".into(), -1.3)],
        FrequencyKind::Autonomous,
    )
}

/// States x, v with `x' = eq`, `v' = a`.
fn one(eq: &str) -> Result<EquationSystem, EquationError> {
    system(&["x", "v"], &[("x", eq), ("v", "a")])
}

/// The user Duffing with exactly the builtin's parameters (the builtin may have more than the
/// four of the issue, e.g. a linear stiffness `alpha`).
fn builtin_like() -> EquationSystem {
    let params: Vec<(String, f64)> = crate::Duffing
        .info()
        .parameters()
        .iter()
        .map(|p| (p.name.clone(), p.default))
        .collect();
    let eq = if params.iter().any(|(n, _)| n == "alpha") {
        "-2*zeta*v - alpha*x - gamma*x^3 + F*cos(Omega*t)"
    } else {
        DUFFING_V
    };
    EquationSystem::new(
        "user-duffing",
        vec!["x".into(), "v".into()],
        [("x", "v"), ("v", eq)],
        params,
        crate::Duffing.info().frequency(),
    )
    .unwrap()
}

fn defaults(sys: &dyn Dynamics) -> Vec<f64> {
    sys.info().parameters().iter().map(|p| p.default).collect()
}

#[test]
fn duffing_conforms_and_has_the_builtin_structure() {
    let sys = user_duffing();
    let p = defaults(&sys);
    check_dynamics(&sys, &p, 2.0, 20).unwrap();
    assert_eq!(sys.info().hints().polynomial_degree, Some(3));
    assert_eq!(
        sys.jacobian_pattern(),
        vec![
            JacobianEntry::constant(0, 1),
            JacobianEntry::varying(1, 0),
            JacobianEntry::constant(1, 1),
        ]
    );
    assert_eq!(sys.jacobian_pattern(), crate::Duffing.jacobian_pattern());
    assert_eq!(
        sys.info().state_names(),
        crate::Duffing.info().state_names()
    );
    assert_eq!(sys.info().frequency(), crate::Duffing.info().frequency());
    let names: Vec<String> = sys
        .info()
        .parameters()
        .iter()
        .map(|p| p.name.clone())
        .collect();
    assert_eq!(names, ["zeta", "gamma", "F", "Omega"]);
    assert!(sys
        .info()
        .parameters()
        .iter()
        .all(|p| p.description == "user-defined"));
    assert_eq!(defaults(&sys), defaults(&crate::Duffing)[..4]);
    assert_eq!(sys.info().name(), "user-duffing");
    assert_eq!(sys.equation(1), Some(DUFFING_V));
    assert_eq!(sys.equation(2), None);
    assert_eq!(sys.jacobian_expressions().len(), 3);
}

#[test]
fn duffing_agrees_with_the_builtin_pointwise() {
    let (user, builtin) = (builtin_like(), crate::Duffing);
    let np = builtin.info().parameters().len();
    let mut rng = SplitMix::new(42);
    let (mut fu, mut fb) = ([0.0; 2], [0.0; 2]);
    let (mut ju, mut jb) = ([0.0; 3], [0.0; 3]);
    for _ in 0..1000 {
        let x = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let t = rng.uniform(-10.0, 10.0);
        let p: Vec<f64> = (0..np).map(|_| rng.uniform(-2.0, 2.0)).collect();
        user.rhs(t, &x, &p, &mut fu);
        builtin.rhs(t, &x, &p, &mut fb);
        user.jacobian(t, &x, &p, &mut ju);
        builtin.jacobian(t, &x, &p, &mut jb);
        for (u, b) in fu.iter().zip(&fb).chain(ju.iter().zip(&jb)) {
            let tol = 1e-14 * b.abs().max(1.0);
            assert!(
                (u - b).abs() <= tol,
                "{u} vs {b} at x = {x:?}, t = {t}, p = {p:?}"
            );
        }
    }
}

#[test]
fn duffing_solves_like_the_builtin() {
    let user = builtin_like();
    let a = HbProblem::new(&user, 7).unwrap().solve(None).unwrap();
    let b = HbProblem::new(&crate::Duffing, 7)
        .unwrap()
        .solve(None)
        .unwrap();
    assert!(a.converged() && b.converged());
    let (ca, cb) = (a.orbit.coefficients(), b.orbit.coefficients());
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(cb) {
        assert!((x - y).abs() <= 1e-10, "{x} vs {y}");
    }
    assert_eq!(a.orbit.omega(), b.orbit.omega());
}

#[test]
fn pattern_constants_and_zero_derivatives() {
    // a*x: constant; sin(t)*v: varying (time); x - x: no entry.
    let sys = system(
        &["x", "v"],
        &[("x", "a*x + sin(t)*v"), ("v", "v - v + b*b")],
    )
    .unwrap();
    assert_eq!(
        sys.jacobian_pattern(),
        vec![JacobianEntry::constant(0, 0), JacobianEntry::varying(0, 1)]
    );
    check_dynamics(&sys, &defaults(&sys), 2.0, 10).unwrap();
    // x^2: varying; exp(a)*v: constant (parameters only).
    let sys = system(&["x", "v"], &[("x", "x^2"), ("v", "exp(a)*v + cos(x)")]).unwrap();
    assert_eq!(
        sys.jacobian_pattern(),
        vec![
            JacobianEntry::varying(0, 0),
            JacobianEntry::varying(1, 0),
            JacobianEntry::constant(1, 1),
        ]
    );
}

#[test]
fn polynomial_degrees() {
    let cases: &[(&str, Option<u32>)] = &[
        ("1", Some(0)),
        ("a*cos(b*t) + sin(t)^2", Some(0)),
        ("x", Some(1)),
        ("-a*x + b*v", Some(1)),
        ("x*v", Some(2)),
        ("-x^2", Some(2)),
        ("(x + v)^3", Some(3)),
        ("x^2*v^3 + cos(t)*x", Some(5)),
        ("x^8", Some(8)),
        ("x^4*v^4", Some(8)),
        ("x^9", None),
        ("x^4*v^5", None),
        ("x^2.5", None),
        ("x^a", None),
        ("sin(x)", None),
        ("exp(x*v)", None),
        ("1/(1 + x^2)", None),
        ("sqrt(x)", None),
        ("abs(x)", None),
        ("abs(a)*x", Some(1)),
        // Identically 0, but exmex does not collect like terms: d/dx = (x+x)-(x*2), d2/dx2 folds
        // to 0. An over-estimate, never an under-estimate.
        ("x*x - x^2", Some(1)),
        ("tanh(x + v)", None),
    ];
    for (eq, want) in cases {
        let sys = one(eq).unwrap();
        assert_eq!(sys.info().hints().polynomial_degree, *want, "{eq}");
    }
}

/// Equation text and the same function written in Rust, over states x, v, parameters a, b.
type Case = (&'static str, fn(f64, f64, f64, f64, f64) -> f64);

#[test]
fn semantics_of_the_equation_language() {
    let cases: &[Case] = &[
        ("-x^2", |x, _, _, _, _| -(x * x)),
        ("-x^2*v", |x, v, _, _, _| -(x * x) * v),
        ("a*-x^2", |x, _, a, _, _| a * -(x * x)),
        ("-sin(x)^2", |x, _, _, _, _| -(x.sin().powi(2))),
        ("-(x)^2", |x, _, _, _, _| -(x * x)),
        ("2^-x", |x, _, _, _, _| 2f64.powf(-x)),
        ("x^-2", |x, _, _, _, _| x.powi(-2)),
        ("(x^2)^3", |x, _, _, _, _| x.powi(6)),
        ("x^(2^3)", |x, _, _, _, _| x.powi(8)),
        ("8/x/2", |x, _, _, _, _| 8.0 / x / 2.0),
        ("8-x-2", |x, _, _, _, _| 8.0 - x - 2.0),
        ("a/b*x", |x, _, a, b, _| a / b * x),
        ("a-b+x", |x, _, a, b, _| a - b + x),
        ("x - 2 + 3", |x, _, _, _, _| x - 2.0 + 3.0),
        ("x / 2 * 3", |x, _, _, _, _| x / 2.0 * 3.0),
        ("2 - 3 + x", |x, _, _, _, _| 2.0 - 3.0 + x),
        ("x--v", |x, v, _, _, _| x + v),
        ("+x", |x, _, _, _, _| x),
        ("1e-3*x + 2.5E2 + .5 + 5.", |x, _, _, _, _| {
            1e-3 * x + 250.0 + 0.5 + 5.0
        }),
        ("pi*t", |_, _, _, _, t| std::f64::consts::PI * t),
        ("sin(x)*cos(v) + tan(a)", |x, v, a, _, _| {
            x.sin() * v.cos() + a.tan()
        }),
        ("exp(x) + log(abs(v)) + sqrt(abs(x))", |x, v, _, _, _| {
            x.exp() + v.abs().ln() + x.abs().sqrt()
        }),
        ("tanh(x) + sinh(v) + cosh(a)", |x, v, a, _, _| {
            x.tanh() + v.sinh() + a.cosh()
        }),
        ("abs(x - v)", |x, v, _, _, _| (x - v).abs()),
        ("2^sin(x)", |x, _, _, _, _| 2f64.powf(x.sin())),
        ("-abs(v)^3", |_, v, _, _, _| -(v.abs().powi(3))),
        ("x*(v + a)*b", |x, v, a, b, _| x * (v + a) * b),
    ];
    let mut rng = SplitMix::new(3);
    for (eq, f) in cases {
        let sys = one(eq).unwrap_or_else(|e| panic!("{eq}: {e}"));
        check_dynamics(&sys, &defaults(&sys), 1.5, 5).unwrap_or_else(|e| panic!("{eq}: {e}"));
        for _ in 0..20 {
            let x = [rng.uniform(0.2, 1.7), rng.uniform(-1.7, -0.2)];
            let p = [rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0)];
            let t = rng.uniform(0.0, 5.0);
            let mut out = [0.0; 2];
            sys.rhs(t, &x, &p, &mut out);
            let want = f(x[0], x[1], p[0], p[1], t);
            assert!(
                (out[0] - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{eq}: {} vs {want}",
                out[0]
            );
        }
    }
}

#[test]
fn abs_has_the_sign_derivative() {
    let sys = one("abs(x)*v").unwrap();
    let mut j = [0.0; 3];
    for (x, want) in [(1.5, 2.0), (-1.5, -2.0), (0.0, 0.0)] {
        sys.jacobian(0.0, &[x, 2.0], &[0.7, -1.3], &mut j);
        assert_eq!(sys.jacobian_pattern()[0], JacobianEntry::varying(0, 0));
        assert_eq!(j[0], want, "d/dx at x = {x}");
        assert_eq!(j[1], x.abs(), "d/dv at x = {x}");
    }
}

#[test]
fn every_error_variant() {
    use EquationError as E;
    let eqs = [("x", "v"), ("v", "-x")];
    let xv = || vec!["x".to_string(), "v".to_string()];
    let p = |n: &str, v: f64| vec![(n.to_string(), v)];
    let none: Vec<(String, f64)> = Vec::new();
    let auto = FrequencyKind::Autonomous;
    let err = |r: Result<EquationSystem, EquationError>| r.unwrap_err();

    type Expect = fn(&EquationError) -> bool;
    let cases: Vec<(EquationError, Expect)> = vec![
        (
            err(EquationSystem::new("s", vec![], eqs, none.clone(), auto)),
            |e| matches!(e, E::NoStates { system } if system == "s"),
        ),
        (
            err(EquationSystem::new(
                "s",
                vec!["x".into(), "x".into()],
                eqs,
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::DuplicateState { name } if name == "x"),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                eqs,
                vec![("a".into(), 1.0), ("a".into(), 2.0)],
                auto,
            )),
            |e| matches!(e, E::DuplicateParameter { name } if name == "a"),
        ),
        (
            err(EquationSystem::new("s", xv(), eqs, p("x", 1.0), auto)),
            |e| matches!(e, E::NameClash { name, first: "a state", second: "a parameter" } if name == "x"),
        ),
        (
            err(EquationSystem::new(
                "s",
                vec!["t".into()],
                [("t", "1")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::NameClash { name, first: "a state", second: "the time variable t" } if name == "t"),
        ),
        (
            err(EquationSystem::new("s", xv(), eqs, p("t", 1.0), auto)),
            |e| {
                matches!(
                    e,
                    E::NameClash {
                        second: "the time variable t",
                        ..
                    }
                )
            },
        ),
        (
            err(EquationSystem::new(
                "s",
                vec!["2x".into()],
                [("2x", "1")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::InvalidName { kind: "state", .. }),
        ),
        (
            err(EquationSystem::new("s", xv(), eqs, p("a b", 1.0), auto)),
            |e| {
                matches!(
                    e,
                    E::InvalidName {
                        kind: "parameter",
                        ..
                    }
                )
            },
        ),
        (
            err(EquationSystem::new(
                "s",
                vec!["".into()],
                [("", "1")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::InvalidName { .. }),
        ),
        (
            err(EquationSystem::new(
                "s",
                vec!["sin".into()],
                [("sin", "1")],
                none.clone(),
                auto,
            )),
            |e| {
                matches!(
                    e,
                    E::ReservedName {
                        what: "function",
                        ..
                    }
                )
            },
        ),
        (
            err(EquationSystem::new("s", xv(), eqs, p("pi", 3.0), auto)),
            |e| {
                matches!(
                    e,
                    E::ReservedName {
                        what: "constant",
                        ..
                    }
                )
            },
        ),
        (
            err(EquationSystem::new("s", xv(), eqs, p("a", f64::NAN), auto)),
            |e| matches!(e, E::NonFiniteDefault { .. }),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                eqs,
                p("a", 1.0),
                FrequencyKind::Parameter(1),
            )),
            |e| matches!(e, E::FrequencyOutOfRange { index: 1, count: 1 }),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::MissingEquation { state } if state == "v"),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v"), ("v", "x"), ("y", "1")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::UnknownEquation { name, .. } if name == "y"),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v"), ("v", "x"), ("v", "1")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::DuplicateEquation { state } if state == "v"),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v +"), ("v", "x")],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::Parse { state, equation, .. } if state == "x" && equation == "v +"),
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v"), ("v", "-k*x")],
                p("c", 1.0),
                auto,
            )),
            |e| {
                matches!(e, E::UnknownSymbol { state, symbol, what: "name", allowed, .. }
                if state == "v" && symbol == "k" && allowed.contains("`c`") && allowed.contains("`x`"))
            },
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v"), ("v", "foo(x)")],
                none.clone(),
                auto,
            )),
            |e| {
                matches!(e, E::UnknownSymbol { symbol, what: "function", allowed, .. }
                if symbol == "foo" && allowed.contains("tanh"))
            },
        ),
        (
            err(EquationSystem::new(
                "s",
                xv(),
                [("x", "v"), ("v", &"x+".repeat(6000))],
                none.clone(),
                auto,
            )),
            |e| matches!(e, E::TooComplex { state, .. } if state == "v"),
        ),
    ];
    for (e, ok) in &cases {
        assert!(ok(e), "unexpected: {e:?}");
        assert!(!e.to_string().is_empty());
    }
    let internal = E::Internal {
        message: "m".into(),
    };
    assert!(internal.to_string().contains("internal"));
    // `Derivative` is not reachable from user input: every dialect function has an exmex
    // derivative. It is produced here directly from a derivative exmex cannot take.
    let max = exmex::parse::<f64>("max(x, 1)").unwrap();
    let e = compiled::derivative(&Expr::parse("x").unwrap(), "x").unwrap();
    assert!(e.is_some());
    use exmex::Differentiate;
    assert!(max.partial(0).is_err());
    let sample = E::Derivative {
        state: "x".into(),
        variable: "x".into(),
        message: "m".into(),
    };
    assert!(sample.to_string().contains("differentiate"));
}

#[test]
fn an_equation_may_use_any_number_of_names() {
    // Once limited to 64 distinct names (a stack buffer of exmex's variables); the compiled
    // evaluator reads them where they are.
    let many: Vec<String> = (0..70).map(|i| format!("p{i}")).collect();
    let params: Vec<(String, f64)> = many.iter().map(|n| (n.clone(), 1.0)).collect();
    let sys = EquationSystem::new(
        "s",
        vec!["x".into()],
        [("x", many.join("+") + "+x")],
        params,
        FrequencyKind::Autonomous,
    )
    .unwrap();
    let p: Vec<f64> = (0..70).map(|k| k as f64).collect();
    let mut f = [0.0];
    sys.rhs(0.0, &[0.5], &p, &mut f);
    assert_eq!(f[0], 69.0 * 70.0 / 2.0 + 0.5);
}

#[test]
fn the_builder_builds_what_new_builds() {
    // The parameter named before it is added: resolved at `build`.
    let built = EquationSystem::builder("user-duffing")
        .forced_by("Omega")
        .state("x", "v")
        .state("v", DUFFING_V)
        .parameter("zeta", 0.05)
        .parameter("gamma", 0.1)
        .parameter("F", 0.5)
        .parameter("Omega", 1.0)
        .build()
        .unwrap();
    let new = user_duffing();
    assert_eq!(built.info().name(), new.info().name());
    assert_eq!(built.info().state_names(), new.info().state_names());
    assert_eq!(built.info().parameters(), new.info().parameters());
    assert_eq!(built.info().frequency(), FrequencyKind::Parameter(3));
    assert_eq!(built.jacobian_pattern(), new.jacobian_pattern());
    assert_eq!(built.jacobian_expressions(), new.jacobian_expressions());
    assert_eq!(
        built.info().hints().polynomial_degree,
        new.info().hints().polynomial_degree
    );
    assert_eq!(built.equation(1), Some(DUFFING_V));
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    let p = defaults(&new);
    built.rhs(0.3, &[0.5, -0.2], &p, &mut a);
    new.rhs(0.3, &[0.5, -0.2], &p, &mut b);
    assert_eq!(a, b);
    // `frequency` and `autonomous` set the rule directly; the last call wins.
    let vdp = EquationSystem::builder("vdp")
        .state("x", "v")
        .state("v", "mu*(1 - x^2)*v - x")
        .parameter("mu", 1.0)
        .forced_by("mu")
        .autonomous()
        .build()
        .unwrap();
    assert_eq!(vdp.info().frequency(), FrequencyKind::Autonomous);
    let by_index = EquationSystem::builder("s")
        .state("x", "-x + cos(w*t)")
        .parameter("w", 2.0)
        .frequency(FrequencyKind::Parameter(0))
        .build()
        .unwrap();
    assert_eq!(by_index.info().frequency(), FrequencyKind::Parameter(0));
}

#[test]
fn every_error_has_its_location() {
    use EquationError as E;
    let err = |b: EquationSystemBuilder| b.build().unwrap_err();
    let xv = |v: &str| {
        EquationSystem::builder("s")
            .state("x", "v")
            .state("v", v)
            .parameter("a", 1.0)
    };
    let e = err(EquationSystem::builder("s").state("x", "1"));
    assert!(
        matches!(e, E::NoFrequency { ref system } if system == "s"),
        "{e:?}"
    );
    assert_eq!(e.location(), Location::Frequency);
    let e = err(xv("-x").forced_by("Omega"));
    assert_eq!(
        e,
        E::UnknownFrequency {
            name: "Omega".into(),
            parameters: "`a`".into()
        }
    );
    assert_eq!(e.location(), Location::Frequency);
    assert!(e.to_string().contains("`Omega` is not a parameter"), "{e}");
    let e = err(EquationSystem::builder("s").state("x", "1").forced_by("w"));
    assert!(e.to_string().ends_with("the parameters are: none"), "{e}");
    let e = err(xv("-x").frequency(FrequencyKind::Parameter(1)));
    assert_eq!(e.location(), Location::Frequency);
    let e = err(EquationSystem::builder("s").autonomous());
    assert_eq!(e.location(), Location::System);

    // Names: the state or parameter at fault; a clash names the shared name.
    let auto = |b: EquationSystemBuilder| err(b.autonomous());
    let e = auto(xv("-x").state("x", "1"));
    assert_eq!(e.location(), Location::State("x"));
    let e = auto(xv("-x").parameter("a", 2.0));
    assert_eq!(e.location(), Location::Parameter("a"));
    let e = auto(xv("-x").parameter("b", f64::INFINITY));
    assert_eq!(e.location(), Location::Parameter("b"));
    let e = auto(xv("-x").parameter("x", 1.0));
    assert_eq!(e.location(), Location::Name("x"));
    let e = auto(EquationSystem::builder("s").state("t", "1"));
    assert_eq!(e.location(), Location::Name("t"));
    let e = auto(EquationSystem::builder("s").state("2x", "1"));
    assert_eq!(e.location(), Location::State("2x"));
    let e = auto(xv("-x").parameter("sin", 1.0));
    assert_eq!(e.location(), Location::Parameter("sin"));

    // Equations: the state, and the byte offset in its text where one place is at fault.
    let long = "x+".repeat(6000);
    let cases: &[(&str, Option<usize>)] = &[
        ("-a*x +", Some(6)),
        ("-a * k", Some(5)),
        ("-a * foo(x)", Some(5)),
        ("é", Some(0)),
        ("", None),
        (&long, None),
    ];
    for (v, offset) in cases {
        let e = auto(xv(v));
        let want = Location::Equation {
            state: "v",
            offset: *offset,
        };
        assert_eq!(e.location(), want, "{e}");
    }
    let e = err(EquationSystem::builder("s")
        .state("x", "1")
        .autonomous()
        .state("x", "2"));
    assert_eq!(e.location(), Location::State("x"));
    let missing = EquationSystem::new(
        "s",
        vec!["x".into(), "v".into()],
        [("x", "v")],
        vec![],
        FrequencyKind::Autonomous,
    )
    .unwrap_err();
    assert_eq!(
        missing.location(),
        Location::Equation {
            state: "v",
            offset: None
        }
    );
    let unknown = EquationSystem::new(
        "s",
        vec!["x".into()],
        [("x", "1"), ("y", "1")],
        vec![],
        FrequencyKind::Autonomous,
    )
    .unwrap_err();
    assert_eq!(
        unknown.location(),
        Location::Equation {
            state: "y",
            offset: None
        }
    );
    let e = E::Internal {
        message: "m".into(),
    };
    assert_eq!(e.location(), Location::System);
}

/// Equations that must be rejected (or accepted) without a panic.
const HOSTILE: &[&str] = &[
    "",
    " ",
    "\t\n",
    "x +",
    "(((",
    ")))",
    "1/0",
    "0/0",
    "x^^2",
    "sin()",
    "foo(x)",
    "x y",
    "2x",
    "x(v)",
    "sin x",
    "sin",
    "cos(",
    "exp)",
    "()",
    "(,)",
    ",",
    "x,v",
    "{x}",
    "{",
    "}",
    "{}",
    "@",
    "x@v",
    "x # v",
    "x $ v",
    "\\x",
    "'x'",
    "\"x\"",
    "x'",
    "x;",
    "x = v",
    "x == v",
    "x < v",
    "!x",
    "x!",
    "x&&v",
    "x||v",
    "e",
    "E",
    "PI",
    "TAU",
    "π",
    "τ",
    "µ",
    "é",
    "αβγ",
    "x\u{0}",
    "\u{feff}x",
    "x\u{200b}",
    "日本",
    "🙂",
    "x🙂",
    "1e",
    "1e+",
    "1e-",
    "1e308*1e308",
    "1e400",
    ".",
    "..",
    "1..2",
    "1.2.3",
    "--x",
    "---x^2",
    "+-+-x",
    "x--",
    "^x",
    "*x",
    "/x",
    "x/",
    "x^",
    "-",
    "+",
    "*",
    "abs",
    "abs()",
    "abs(abs(abs(x)))",
    "min(x,v)",
    "max(x)",
    "atan2(x,v)",
    "log(0)",
    "sqrt(-1)",
    "acosh(0)",
    "x^0.5",
    "0^0",
    "(-8)^(1/3)",
    "x^-0",
    "t",
    "pi",
    "pix",
    "xpi",
    "sinx",
    "sin_x",
    "ln(x)",
    "log10(x)",
    "log2(x)",
    "x^2^3",
    "NaN",
    "inf",
    "Infinity",
    "1/(x-x)",
    "(x)(v)",
    "x)(v",
    "sin(x)(v)",
    "sin(x,v)",
];

#[test]
fn hostile_equations_do_not_panic() {
    let long_sum = "x+".repeat(4000) + "x";
    let long_product = "x*".repeat(2000) + "x";
    let deep = "(".repeat(1000) + "x" + &")".repeat(1000);
    let deep_ok = "(".repeat(30) + "x" + &")".repeat(30);
    let deep_fn = "sin(".repeat(30) + "x" + &")".repeat(30);
    let deep_abs = "abs(".repeat(12) + "x" + &")".repeat(12);
    let long_name = "x".repeat(20_000);
    let power = "x^2*".repeat(300) + "x";
    // Just inside the limits: accepted, and must not overflow the construction stack.
    let sum_at_limit = "x*v+".repeat(39) + "a";
    let product_at_limit = "x*".repeat(110) + "v";
    let nest_at_limit = "sin(".repeat(31) + "x" + &")".repeat(31);
    let power_at_limit = "(x+v)^8*".repeat(10) + "a";
    let generated = [
        long_sum,
        long_product,
        deep,
        deep_ok,
        deep_fn,
        deep_abs,
        long_name,
        power,
        sum_at_limit,
        product_at_limit,
        nest_at_limit,
        power_at_limit,
    ];
    for eq in HOSTILE
        .iter()
        .copied()
        .chain(generated.iter().map(String::as_str))
    {
        let r = catch_unwind(AssertUnwindSafe(|| {
            let r = one(eq);
            if let Ok(sys) = &r {
                // Evaluate too: must not panic either.
                let p = defaults(sys);
                let mut out = vec![0.0; 2];
                let mut jac = vec![0.0; sys.jacobian_pattern().len()];
                sys.rhs(0.3, &[0.5, -0.25], &p, &mut out);
                sys.jacobian(0.3, &[0.5, -0.25], &p, &mut jac);
                let _ = sys.info().hints().polynomial_degree;
            }
            r.map(|_| ())
        }));
        let shown = eq.chars().take(40).collect::<String>();
        assert!(r.is_ok(), "panic on {shown:?}");
    }
}

#[test]
fn random_equations_do_not_panic() {
    let alphabet: Vec<char> = "xvabt pi()+-*/^.,e12 sinabsqrt{}@é".chars().collect();
    let mut rng = SplitMix::new(99);
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..4000 {
        let len = rng.uniform(0.0, 24.0) as usize;
        let eq: String = (0..len)
            .map(|_| alphabet[rng.uniform(0.0, alphabet.len() as f64) as usize])
            .collect();
        let r = catch_unwind(|| one(&eq).map(|s| s.info().hints().polynomial_degree));
        match r {
            Err(_) => panic!("panic on {eq:?}"),
            Ok(Ok(_)) => accepted += 1,
            Ok(Err(_)) => rejected += 1,
        }
    }
    // Tokens joined at random, so that many are well formed.
    let tokens = [
        "x", "v", "a", "t", "pi", "2", "1e-3", "+", "-", "*", "/", "^", "(", ")", "sin(", "abs(",
        "exp(", "-",
    ];
    for _ in 0..4000 {
        let len = rng.uniform(1.0, 14.0) as usize;
        let eq: String = (0..len)
            .map(|_| tokens[rng.uniform(0.0, tokens.len() as f64) as usize])
            .collect();
        let r = catch_unwind(|| {
            one(&eq).map(|s| {
                let mut j = vec![0.0; s.jacobian_pattern().len()];
                s.jacobian(0.1, &[0.3, 0.4], &[0.7, -1.3], &mut j);
                s.info().hints().polynomial_degree
            })
        });
        match r {
            Err(_) => panic!("panic on {eq:?}"),
            Ok(Ok(_)) => accepted += 1,
            Ok(Err(_)) => rejected += 1,
        }
    }
    assert!(accepted > 100 && rejected > 100, "{accepted} / {rejected}");
}

/// Counts allocations per thread, to show that evaluation does not allocate.
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    pub struct Counting;

    thread_local! {
        static COUNT: Cell<usize> = const { Cell::new(0) };
    }

    // SAFETY: forwards to `System`; only adds a thread-local counter (const-initialised, so
    // touching it does not allocate).
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            System.alloc(layout)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    /// Allocations made by this thread so far.
    pub fn count() -> usize {
        COUNT.with(|c| c.get())
    }
}

#[test]
fn evaluation_does_not_allocate() {
    let sys = user_duffing();
    let p = defaults(&sys);
    let (mut out, mut jac) = ([0.0; 2], [0.0; 3]);
    let before = counting::count();
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        sys.rhs(t, &[0.3, -0.2], &p, &mut out);
        sys.jacobian(t, &[0.3, -0.2], &p, &mut jac);
    }
    assert_eq!(counting::count() - before, 0, "rhs/jacobian allocated");

    // However many names and nodes (exmex's own evaluation allocated above 32 nodes).
    let big = "sin(a*x + b*v)*x^3 - exp(-a*t)*v^2 + ".repeat(8) + "sqrt(abs(x*v) + 1)";
    let sys = system(&["x", "v"], &[("x", &big), ("v", &big)]).unwrap();
    let mut jac = vec![0.0; sys.jacobian_pattern().len()];
    assert_eq!(jac.len(), 4);
    let before = counting::count();
    for k in 0..100 {
        let t = k as f64 * 0.01;
        sys.rhs(t, &[0.3, -0.2], &[0.7, -1.3], &mut out);
        sys.jacobian(t, &[0.3, -0.2], &[0.7, -1.3], &mut jac);
    }
    assert_eq!(counting::count() - before, 0, "a large equation allocated");

    // All samples at once: no allocation however many slots, with a batch of several
    // chunks and one shorter than a chunk.
    for n in [48, 5] {
        let times: Vec<f64> = (0..n).map(|j| j as f64 * 0.01).collect();
        let states = vec![0.3; 2 * n];
        let (mut f, mut j) = (vec![0.0; 2 * n], vec![0.0; 4 * n]);
        let (mut f_scratch, mut j_scratch) = (SampleScratch::new(2, 2), SampleScratch::new(2, 4));
        let before = counting::count();
        for _ in 0..10 {
            let p = [0.7, -1.3];
            let mut batch =
                SampleBatch::new(&times, &states, &p, &mut f, &mut f_scratch).expect("fits");
            sys.rhs_samples(&mut batch);
            let mut batch =
                SampleBatch::new(&times, &states, &p, &mut j, &mut j_scratch).expect("fits");
            sys.jacobian_samples(&mut batch);
        }
        assert_eq!(
            counting::count() - before,
            0,
            "a batch of {n} samples allocated"
        );
    }
}
