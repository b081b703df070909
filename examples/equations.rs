//! A system from equation strings, without a spec file: the forced Duffing oscillator
//! `x'' + 2 zeta x' + alpha x + gamma x^3 = F cos(Omega t)` of examples/duffing-user.toml,
//! built with `hb::systems::equations::EquationSystem::builder`, solved at `H = 7` and
//! compared with the builtin `Duffing` (they agree to 1e-10); then an equation with a typo,
//! whose error says which equation and which byte of it is at fault.
//!
//! Run with `cargo run --release --example equations`.

use hb::systems::equations::{EquationSystem, Location};
use hb::systems::Duffing;
use hb::{Dynamics, HbProblem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duffing = EquationSystem::builder("duffing-user")
        .state("x", "v")
        .state("v", "-2*zeta*v - alpha*x - gamma*x^3 + F*cos(Omega*t)")
        .parameter("zeta", 0.05)
        .parameter("gamma", 0.1)
        .parameter("F", 0.5)
        .parameter("Omega", 1.0)
        .parameter("alpha", 1.0)
        .forced_by("Omega")
        .build()?;
    // The Jacobian is symbolic: its pattern comes out as the builtin's hand-written one.
    assert_eq!(duffing.jacobian_pattern(), Duffing.jacobian_pattern());
    println!(
        "{}: states {:?}, polynomial degree {:?}, Jacobian {:?}",
        duffing.info().name(),
        duffing.info().state_names(),
        duffing.info().hints().polynomial_degree,
        duffing.jacobian_expressions()
    );

    let user = HbProblem::new(&duffing, 7)?.solve(None)?;
    let builtin = HbProblem::new(&Duffing, 7)?.solve(None)?;
    let difference = user
        .orbit
        .coefficients()
        .iter()
        .zip(builtin.orbit.coefficients())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let (xmin, xmax) = user.orbit.extremes(0);
    println!(
        "H = 7: converged {} in {} iterations, x in [{xmin:.6}, {xmax:.6}], \
         largest coefficient difference to the builtin {difference:.1e}",
        user.converged(),
        user.report.iterations
    );
    assert!(user.converged() && difference <= 1e-10);

    // `k` is not a parameter: the error names the equation and the offset of `k` in it.
    let err = EquationSystem::builder("typo")
        .state("x", "v")
        .state("v", "-x - k*x^3")
        .autonomous()
        .build()
        .unwrap_err();
    println!("error: {err}");
    if let Location::Equation {
        state,
        offset: Some(at),
    } = err.location()
    {
        println!("  in the equation of `{state}`, at byte {at}");
    }
    Ok(())
}
