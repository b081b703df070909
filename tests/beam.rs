//! The clamped beam of `examples/beam.toml` (Euler-Bernoulli, Hermite cubic elements, a cubic
//! spring and a force at the tip) against independent references: the analytic first
//! natural frequency of a cantilever, `(beta_1 L)^2 sqrt(EI / (rho A L^4))` with
//! `beta_1 L = 1.8751...`, and a shooting solution of the same model (time integration of
//! its first-order form, computed here); and condensation against the full solve.

#[path = "../examples/beam/cantilever.rs"]
mod cantilever;

use cantilever::{Cantilever, BETA1_L};
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{
    continuation, Condense, ContinuationOptions, Dynamics, FirstOrder, HbProblem, NewtonOptions,
};

/// The dense `n x n` matrix of `entries`.
fn dense(n: usize, entries: &[(usize, usize, f64)]) -> Vec<Vec<f64>> {
    let mut a = vec![vec![0.0; n]; n];
    for &(i, j, v) in entries {
        a[i][j] += v;
    }
    a
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting (small systems only).
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c].clone();
        for r in c + 1..n {
            let f = a[r][c] / pivot[c];
            for (x, p) in a[r][c..].iter_mut().zip(&pivot[c..]) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| a[c][k] * b[k]).sum();
        b[c] = (b[c] - s) / a[c][c];
    }
    b
}

/// The smallest natural frequency of the finite-element cantilever, by inverse iteration
/// on `K x = lambda M x` with the Rayleigh quotient.
fn first_frequency(elements: usize) -> f64 {
    let beam = Cantilever::new(elements);
    let n = beam.dofs();
    let (m, k) = (dense(n, &beam.mass), dense(n, &beam.stiffness));
    let times = |a: &Vec<Vec<f64>>, x: &[f64]| -> Vec<f64> {
        a.iter()
            .map(|row| row.iter().zip(x).map(|(a, x)| a * x).sum())
            .collect()
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    let mut x = vec![1.0; n];
    let mut lambda = 0.0;
    for _ in 0..60 {
        x = solve(k.clone(), times(&m, &x));
        let norm = dot(&x, &x).sqrt();
        x.iter_mut().for_each(|v| *v /= norm);
        lambda = dot(&x, &times(&k, &x)) / dot(&x, &times(&m, &x));
    }
    lambda.sqrt()
}

#[test]
fn the_first_natural_frequency_converges_to_the_cantilevers() {
    let exact = BETA1_L * BETA1_L; // EI = rho A = L = 1
    let errors: Vec<f64> = [2, 4, 8, 20]
        .iter()
        .map(|&e| (first_frequency(e) - exact) / exact)
        .collect();
    println!("relative errors of omega_1 for 2, 4, 8, 20 elements: {errors:?}");
    // Hermite cubics converge in the eigenvalue like h^4 (from above: the FE model is
    // stiffer than the continuum).
    assert!(errors.iter().all(|&e| e > 0.0));
    assert!(errors[0] / errors[1] > 12.0 && errors[1] / errors[2] > 12.0);
    assert!(errors[3] < 1e-6, "{}", errors[3]);
}

/// The forced HB solution of a small beam (4 elements, 8 dofs) with the tip spring.
fn small_beam(k3: f64, h: usize) -> (hb::HbSolution, FirstOrder<hb::systems::MechanicalSystem>) {
    let beam = Cantilever::new(4);
    let view = FirstOrder::new(beam.structure(k3, 0.05, 3.3).unwrap());
    let sol = HbProblem::new(&view, h).unwrap().solve(None).unwrap();
    assert!(sol.converged());
    (sol, view)
}

#[test]
fn the_hb_answer_is_the_shooting_answer_on_a_small_beam() {
    let (sol, view) = small_beam(20.0, 9);
    // Shooting starts from the orbit without the spring, so that it must find the nonlinear
    // orbit itself.
    let (linear, _) = small_beam(0.0, 9);
    let n = view.info().dim() / 2;
    let state = |s: &hb::HbSolution| -> Vec<f64> {
        (0..n)
            .map(|i| s.orbit.eval(i, 0.0, 0))
            .chain((0..n).map(|i| s.orbit.eval(i, 0.0, 1)))
            .collect()
    };
    let (hb_state, guess) = (state(&sol), state(&linear));
    let period = 2.0 * std::f64::consts::PI / 3.3;
    let shot = shoot_forced(
        &view,
        &sol.parameters,
        &guess,
        period,
        &ShootingOptions::default(),
    )
    .unwrap();
    let error = hb_state
        .iter()
        .zip(&shot.x0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let effect = hb_state
        .iter()
        .zip(&guess)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let tip = Cantilever::new(4).tip_index();
    let (lo, hi) = sol.orbit.extremes(tip);
    println!(
        "tip amplitude {:.6}, HB - shooting {error:.2e} over (q, q') at t = 0 (shooting: {} \
         iterations, residual {:.1e}), cubic effect {effect:.2e}",
        0.5 * (hi - lo),
        shot.iterations,
        shot.residual
    );
    assert!(shot.iterations > 0);
    assert!(error < 1e-8, "HB differs from shooting by {error:e}");
    assert!(
        effect > 1e3 * error,
        "the cubic changes the state by only {effect:e}"
    );
}

/// The 20-element beam of the shipped example at `Omega`, H = 5, with the given condensing.
fn example_problem(
    view: &FirstOrder<hb::systems::MechanicalSystem>,
    condense: Condense,
) -> HbProblem<'_> {
    HbProblem::new(view, 5).unwrap().with_newton(NewtonOptions {
        condense,
        ..NewtonOptions::default()
    })
}

#[test]
fn condensed_solves_and_branches_are_the_full_ones() {
    let view = FirstOrder::new(Cantilever::new(20).structure(20.0, 0.01, 3.45).unwrap());
    let full = example_problem(&view, Condense::Never).solve(None).unwrap();
    let condensed = example_problem(&view, Condense::Always)
        .solve(None)
        .unwrap();
    assert!(full.converged() && condensed.converged());
    assert!(!full.report.condensed && condensed.report.condensed);
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let d = max_diff(full.orbit.coefficients(), condensed.orbit.coefficients());
    println!(
        "solve: condensed - full {d:.1e} over {} coefficients",
        full.orbit.coefficients().len()
    );
    assert!(d < 1e-10, "{d:e}");
    // A short branch towards the resonance: the bordered systems condense too, and each point
    // of the condensed branch is the full solve at its frequency. (Branch against branch would
    // compare where the arclength steps land, which moves with the tangents' round-off.)
    let problem = example_problem(&view, Condense::Always);
    let options = ContinuationOptions {
        max_points: 8,
        stability: false,
        ..ContinuationOptions::new(problem.parameter_index("Omega").unwrap(), 3.3, 3.7)
    };
    let branch = continuation(&problem, &options, None, &mut |_, _| true).unwrap();
    assert_eq!(branch.points.len(), 8);
    for point in &branch.points {
        let at = example_problem(&view, Condense::Never)
            .with_parameter("Omega", point.parameter)
            .unwrap();
        let full = at.solve(Some(point.orbit.coefficients())).unwrap();
        assert!(full.converged() && !full.report.condensed);
        let d = max_diff(full.orbit.coefficients(), point.orbit.coefficients());
        assert!(
            d < 1e-10,
            "branch point at Omega = {}: {d:e}",
            point.parameter
        );
    }
}
