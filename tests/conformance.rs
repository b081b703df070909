//! The conformance harness over every system the project ships or builds: every builtin of
//! hb-systems' registry (iterated, not listed), equation-defined systems and the shared test
//! models. Each must have an exact `df/dx` with a tight pattern and selections the equations
//! respect ([`check_dynamics`]), and an HB Jacobian equal to central differences of the HB
//! residual ([`check_balance_jacobian`]).

use hb::check::{check_balance_jacobian, check_dynamics, SplitMix};
use hb::systems::equations::EquationSystem;
use hb::systems::mechanical::{Element, Matrix};
use hb::systems::{builtin, BUILTINS};
use hb::{test_models, Dynamics, HbProblem};

fn builtins() -> Vec<Box<dyn Dynamics>> {
    BUILTINS
        .iter()
        .map(|name| builtin(name).unwrap_or_else(|| panic!("`{name}` is listed but not built")))
        .collect()
}

/// Equation-defined systems: Duffing and Van der Pol as a spec would write them, and a
/// forced system with transcendental terms and a parameter-dependent constant entry.
fn equation_systems() -> Vec<Box<dyn Dynamics>> {
    let duffing = EquationSystem::builder("user_duffing")
        .state("x", "v")
        .state("v", "-2*zeta*v - x - gamma*x^3 + F*cos(Omega*t)")
        .parameter("zeta", 0.05)
        .parameter("gamma", 0.1)
        .parameter("F", 0.5)
        .parameter("Omega", 1.0)
        .forced_by("Omega")
        .build();
    let van_der_pol = EquationSystem::builder("user_van_der_pol")
        .state("x", "v")
        .state("v", "mu*(1 - x^2)*v - x")
        .parameter("mu", 1.0)
        .autonomous()
        .build();
    let pendulum = EquationSystem::builder("user_pendulum")
        .state("theta", "w")
        .state(
            "w",
            "-c*w - g*sin(theta) + A*exp(0.2*cos(Omega*t))*sin(Omega*t)",
        )
        .parameter("c", 0.2)
        .parameter("g", 1.0)
        .parameter("A", 0.4)
        .parameter("Omega", 0.8)
        .forced_by("Omega")
        .build();
    [duffing, van_der_pol, pendulum]
        .into_iter()
        .map(|s| Box::new(s.unwrap_or_else(|e| panic!("{e}"))) as Box<dyn Dynamics>)
        .collect()
}

fn every_system() -> Vec<Box<dyn Dynamics>> {
    let mut all = builtins();
    all.extend(equation_systems());
    all.extend(test_models::all());
    // Structures through their first-order view (balanced in second-order form): a builder
    // structure with every smooth element kind and the shared test model.
    all.push(Box::new(hb::FirstOrder::new(test_models::CubicPair::new())));
    let structure = hb::systems::MechanicalSystem::builder("structure")
        .dofs(["a", "b"])
        .parameter("kc", 0.4)
        .parameter("Omega", 0.9)
        .mass(Matrix::identity(2))
        .stiffness(Matrix::dense(vec![
            vec!["1 + kc".into(), "-kc".into()],
            vec!["-kc".into(), "1 + kc".into()],
        ]))
        .rayleigh(0.01, 0.02)
        .element(Element::cubic_spring(["a"], 0.5))
        .element(Element::force(["a", "b"], "0.3*d^2*dv + 0.1*sin(d)"))
        .forcing("a", "0.2*cos(Omega*t)")
        .forced_by("Omega")
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    all.push(Box::new(hb::FirstOrder::new(structure)));
    all
}

#[test]
fn the_registry_builds_every_listed_builtin_under_its_name() {
    for (name, system) in BUILTINS.iter().zip(builtins()) {
        assert_eq!(system.info().name(), *name);
    }
}

#[test]
fn df_dx_is_exact_for_every_system() {
    for s in every_system() {
        let p = s.info().defaults();
        // Moderate states, then larger ones with more trials.
        for (scale, trials) in [(2.0, 50), (3.0, 200)] {
            check_dynamics(s.as_ref(), &p, scale, trials)
                .unwrap_or_else(|e| panic!("{} at scale {scale}: {e}", s.info().name()));
        }
    }
}

#[test]
fn hb_jacobian_matches_finite_differences_for_every_system() {
    // One generator across the systems, in this order: the builtins see the states they saw
    // when this test covered only the sleigh and Duffing.
    let mut rng = SplitMix::new(42);
    for s in every_system() {
        for h in [1, 2, 3, 5, 8] {
            let problem = HbProblem::new(s.as_ref(), h).unwrap();
            for _ in 0..3 {
                let x: Vec<f64> = (0..problem.basis().len())
                    .map(|_| rng.uniform(-1.0, 1.0))
                    .collect();
                let worst = check_balance_jacobian(&problem, &x).unwrap();
                assert!(worst < 1e-7, "{} H = {h}: {worst:e}", s.info().name());
            }
        }
    }
}
