//! Structures built from matrices and elements against independent references: the same
//! model written as first-order equations, accurate time integration, and the builder's
//! refusals.

use hb_core::time::validation::{run_simulation, SimulationSetup};
use hb_core::{continuation, ContinuationOptions, EventKind, FirstOrder, HbProblem, Mechanical};

use super::*;
use crate::equations::EquationSystem;

fn rows(r: &[&[f64]]) -> Matrix {
    Matrix::dense(
        r.iter()
            .map(|x| x.iter().map(|&v| v.into()).collect())
            .collect(),
    )
}

/// Two masses, springs 1-1-1 to ground and between, Rayleigh `b = 0.02`, a cubic spring on q1
/// and a relative cubic spring between the masses.
fn two_dof() -> MechanicalSystem {
    MechanicalSystem::builder("two_dof")
        .dofs(["q1", "q2"])
        .parameter("F", 0.3)
        .parameter("Omega", 1.2)
        .parameter("kc", 0.2)
        .mass(Matrix::identity(2))
        .stiffness(rows(&[&[2.0, -1.0], &[-1.0, 2.0]]))
        .rayleigh(0.0, 0.02)
        .element(Element::cubic_spring(["q1"], 0.5))
        .element(Element::cubic_spring(["q1", "q2"], "kc"))
        .forcing("q1", "F*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap()
}

/// The same model as first-order equations.
fn two_dof_equations() -> EquationSystem {
    EquationSystem::builder("two_dof_first_order")
        .state("q1", "v1")
        .state("q2", "v2")
        .state(
            "v1",
            "-(2*q1 - q2) - 0.02*(2*v1 - v2) - 0.5*q1^3 - kc*(q1 - q2)^3 + F*cos(Omega*t)",
        )
        .state("v2", "-(2*q2 - q1) - 0.02*(2*v2 - v1) + kc*(q1 - q2)^3")
        .parameter("F", 0.3)
        .parameter("Omega", 1.2)
        .parameter("kc", 0.2)
        .forced_by("Omega")
        .build()
        .unwrap()
}

#[test]
fn second_order_form_agrees_with_the_first_order_equations() {
    let view = FirstOrder::new(two_dof());
    let eqs = two_dof_equations();
    let s2 = HbProblem::new(&view, 9).unwrap().solve(None).unwrap();
    let s1 = HbProblem::new(&eqs, 9).unwrap().solve(None).unwrap();
    assert!(s2.converged() && s1.converged());
    assert_eq!(
        s2.orbit.coefficients().len() * 2,
        s1.orbit.coefficients().len()
    );
    for i in 0..2 {
        for k in 1..=9 {
            let (a, b) = (
                s2.orbit.harmonic(i, k).unwrap(),
                s1.orbit.harmonic(i, k).unwrap(),
            );
            assert!(
                (a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-10,
                "{a:?} {b:?}"
            );
        }
    }
}

#[test]
fn a_mechanical_branch_has_the_folds_and_multipliers_of_the_first_order_one() {
    let view = FirstOrder::new(two_dof());
    let eqs = two_dof_equations();
    let options = ContinuationOptions::new(1, 1.0, 2.2);
    let b2 = continuation(
        &HbProblem::new(&view, 5).unwrap(),
        &options,
        None,
        &mut |_, _| true,
    )
    .unwrap();
    let b1 = continuation(
        &HbProblem::new(&eqs, 5).unwrap(),
        &options,
        None,
        &mut |_, _| true,
    )
    .unwrap();
    let folds = |b: &hb_core::Branch| -> Vec<f64> {
        b.events
            .iter()
            .filter(|e| e.kind == EventKind::Fold)
            .map(|e| e.parameter)
            .collect()
    };
    let (f2, f1) = (folds(&b2), folds(&b1));
    assert!(f2.len() >= 2, "the hardening resonance folds twice: {f2:?}");
    assert_eq!(f2.len(), f1.len());
    for (a, b) in f2.iter().zip(&f1) {
        assert!((a - b).abs() < 1e-5, "folds {a} vs {b}");
    }
    let st = b2.points[0].stability.as_ref().unwrap();
    assert_eq!(st.multipliers.len(), 4);
}

#[test]
fn a_unilateral_contact_agrees_with_time_integration() {
    // x'' + 0.1 x' + x + max(x - 0.3, 0) = 0.5 cos(1.3 t); H = 40: the kink's spectrum
    // decays like k^-3, so the extremes agree to about 1e-3 (not to machine precision).
    let s = MechanicalSystem::builder("contact")
        .dofs(["x"])
        .parameter("Omega", 1.3)
        .mass(Matrix::identity(1))
        .damping(rows(&[&[0.1]]))
        .stiffness(rows(&[&[1.0]]))
        .element(Element::unilateral_spring(["x"], 0.3, 1.0))
        .forcing("x", "0.5*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap();
    assert_eq!(s.info().hints().polynomial_degree, Some(KINK_DEGREE));
    let view = FirstOrder::new(s);
    let sol = HbProblem::new(&view, 40).unwrap().solve(None).unwrap();
    assert!(sol.converged(), "{:?}", sol.report);
    let setup = SimulationSetup {
        periods: 300,
        ..SimulationSetup::default()
    };
    let run = run_simulation(&view, &sol.parameters, &setup).unwrap();
    let (lo, hi) = sol.orbit.extremes(0);
    let m = &run.last_period[0];
    assert!((hi - m.max).abs() < 2e-3, "max {hi} vs {}", m.max);
    assert!((lo - m.min).abs() < 2e-3, "min {lo} vs {}", m.min);
    assert!(hi > 0.3, "the contact is active");
}

#[test]
fn the_jenkins_march_traces_the_hysteresis_loop() {
    // d = A cos(tau), A = 1, stiffness 2, slip force 0.4: at the turning point tau = 0 the
    // slider has just been slipping forward (f = +0.4); after the reversal it sticks,
    // f = 0.4 - 2 (1 - d), until d has fallen by 2 * 0.4 / 2 = 0.4, then slips at -0.4.
    let n = 400;
    let d: Vec<f64> = (0..n)
        .map(|j| (2.0 * std::f64::consts::PI * j as f64 / n as f64).cos())
        .collect();
    let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
    element::jenkins_march(&d, 2.0, 0.4, &mut f, &mut g, None);
    assert!((f[0] - 0.4).abs() < 1e-12);
    for j in 1..n / 2 {
        let stick = 0.4 - 2.0 * (1.0 - d[j]);
        if stick > -0.4 {
            assert!((f[j] - stick).abs() < 1e-12 && g[j] == 2.0, "sample {j}");
        } else {
            assert!((f[j] + 0.4).abs() < 1e-12 && g[j] == 0.0, "sample {j}");
        }
    }
    // The loop is odd: half a period later the force is the negative.
    for j in 0..n / 2 {
        assert!((f[j] + f[j + n / 2]).abs() < 1e-12);
    }
}

#[test]
fn the_builder_refuses_bad_structures() {
    let base = || {
        MechanicalSystem::builder("bad")
            .dofs(["a", "b"])
            .parameter("Omega", 1.0)
            .forced_by("Omega")
            .mass(Matrix::identity(2))
    };
    let e = base().stiffness(rows(&[&[1.0, 0.0]])).build().unwrap_err();
    assert!(
        matches!(e, MechanicalError::Shape { matrix: "K", .. }),
        "{e}"
    );
    let e = base()
        .stiffness(Matrix::dense(vec![
            vec![1.0.into(), 0.0.into()],
            vec![1.0.into()],
        ]))
        .build()
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "matrix K: row 2 has 1 entries, expected 2 (one per dof)"
    );
    let e = base()
        .mass(rows(&[&[1.0, 2.0], &[2.0, 1.0]]))
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("not positive definite"), "{e}");
    let e = base()
        .mass(rows(&[&[1.0, 0.5], &[0.0, 1.0]]))
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("not symmetric"), "{e}");
    let e = base()
        .element(Element::cubic_spring(["c"], 1.0))
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("there is no dof `c`"), "{e}");
    let e = base()
        .element(Element::unilateral_spring(["a"], -0.1, 1.0))
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("gap must be at least 0"), "{e}");
    let e = base()
        .element(Element::jenkins(["a", "b"], 1.0, "nope"))
        .build()
        .unwrap_err();
    assert!(matches!(e, MechanicalError::UnknownParameter { .. }), "{e}");
    let e = base().forcing("z", "cos(t)").build().unwrap_err();
    assert!(matches!(e, MechanicalError::UnknownDof { .. }));
    let e = base().forcing("a", "cos(Omega*t) + a").build().unwrap_err();
    assert!(e.to_string().starts_with("forcing of a"), "{e}");
    let e = base()
        .element(Element::force(["a"], "k*d"))
        .build()
        .unwrap_err();
    assert!(
        matches!(
            &e,
            MechanicalError::Expression {
                offset: Some(0),
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn parameter_expressions_in_matrices_and_force_laws_are_exact() {
    // K = [[1 + kc, -kc], [-kc, 1 + kc]] at kc, a force law d^3 + 0.1 dv: the Jacobian of the
    // balance equals differences of its residual (hb-core's check on this structure).
    let s = MechanicalSystem::builder("expr")
        .dofs(["a", "b"])
        .parameter("kc", 0.4)
        .parameter("Omega", 0.9)
        .mass(Matrix::identity(2))
        .stiffness(Matrix::dense(vec![
            vec!["1 + kc".into(), "-kc".into()],
            vec!["-kc".into(), "1 + kc".into()],
        ]))
        .element(Element::force(["a", "b"], "d^3 + 0.1*dv"))
        .forcing("a", "0.2*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap();
    let mut m = vec![0.0; 2];
    let mut d = vec![];
    let mut k = vec![0.0; 4];
    s.matrix_values(&[0.4, 0.9], &mut m, &mut d, &mut k);
    let mut dense = [[0.0; 2]; 2];
    for (&(i, j), &v) in s.matrix_patterns().stiffness.iter().zip(&k) {
        dense[i][j] += v;
    }
    assert_eq!(dense, [[1.4, -0.4], [-0.4, 1.4]]);
    let basis =
        hb_core::SpectralBasis::new(3, &[Default::default(), Default::default()], Some(3), None)
            .unwrap();
    let mut b = hb_core::MechanicalBalance::new(&s, basis).unwrap();
    let n = b.len();
    let x: Vec<f64> = (0..n).map(|i| 0.2 * (1.0 + i as f64).cos()).collect();
    let p = [0.4, 0.9];
    let mut vals = vec![0.0; b.pattern().nnz()];
    b.jacobian(&x, 0.9, &p, &mut vals).unwrap();
    let jd = b.pattern().to_dense(&vals);
    let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..n {
        let mut y = x.clone();
        y[c] += 1e-6;
        b.residual(&y, 0.9, &p, &mut rp).unwrap();
        y[c] -= 2e-6;
        b.residual(&y, 0.9, &p, &mut rm).unwrap();
        for r in 0..n {
            assert!(((rp[r] - rm[r]) / 2e-6 - jd[r * n + c]).abs() < 1e-7);
        }
    }
}

fn jenkins_structure(relative: bool) -> MechanicalSystem {
    let b = MechanicalSystem::builder("jenkins")
        .parameter("Omega", 1.1)
        .parameter("mu", 0.2)
        .rayleigh(0.0, 0.02)
        .forced_by("Omega");
    let b = if relative {
        b.dofs(["x", "y"])
            .mass(Matrix::identity(2))
            .stiffness(rows(&[&[2.0, -1.0], &[-1.0, 2.0]]))
            .element(Element::jenkins(["x", "y"], 2.0, "mu"))
            .forcing("x", "0.3*cos(Omega*t)")
    } else {
        b.dofs(["x"])
            .mass(Matrix::identity(1))
            .stiffness(rows(&[&[1.0]]))
            .element(Element::jenkins(["x"], 2.0, "mu"))
            .forcing("x", "0.3*cos(Omega*t)")
    };
    b.build().unwrap()
}

#[test]
fn the_jenkins_jacobian_is_the_derivative_of_the_marched_residual() {
    for relative in [false, true] {
        let s = jenkins_structure(relative);
        let dofs = s.info().dim();
        let sel = vec![hb_core::HarmonicSelection::All; dofs];
        let basis = hb_core::SpectralBasis::new(5, &sel, Some(KINK_DEGREE), None).unwrap();
        let mut b = hb_core::MechanicalBalance::new(&s, basis).unwrap();
        let n = b.len();
        let x: Vec<f64> = (0..n).map(|i| 0.3 * (1.3 * i as f64 + 0.4).sin()).collect();
        let p = [1.1, 0.2];
        let mut vals = vec![0.0; b.pattern().nnz()];
        b.jacobian(&x, 1.1, &p, &mut vals).unwrap();
        let jd = b.pattern().to_dense(&vals);
        let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for c in 0..n {
            let mut y = x.clone();
            y[c] += 1e-7;
            b.residual(&y, 1.1, &p, &mut rp).unwrap();
            y[c] -= 2e-7;
            b.residual(&y, 1.1, &p, &mut rm).unwrap();
            for r in 0..n {
                worst = worst.max(((rp[r] - rm[r]) / 2e-7 - jd[r * n + c]).abs());
            }
        }
        assert!(worst < 1e-5, "relative {relative}: worst {worst}");
    }
}
