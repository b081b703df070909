//! The tutorial's Rust side (docs/tutorial.md): a new periodic system, the Rayleigh oscillator
//! `x'' - mu (x' - x'^3 / 3) + x = 0`, implemented as a `Dynamics`, solved and continued in
//! `mu`.
//!
//! Differentiating the equation shows that `v = x'` obeys Van der Pol's equation with the same
//! `mu`: the Rayleigh period at `mu = 1` is Van der Pol's, 6.6632868593, and the amplitude of
//! `v` is 2.0086198609. Run with `cargo run --release --example rayleigh`.

use std::sync::LazyLock;

use hb::{
    continuation, ContinuationOptions, Dynamics, FrequencyKind, HarmonicSelection, HbError,
    HbProblem, JacobianEntry, Parameter, SystemInfo,
};

/// x' = v, v' = mu (v - v^3 / 3) - x.
struct Rayleigh;

/// Names, parameters and hints, built once.
static INFO: LazyLock<SystemInfo> = LazyLock::new(|| {
    SystemInfo::new(
        "rayleigh",
        ["x", "v"],
        vec![Parameter::new("mu", 1.0, "nonlinear damping")],
        // Self-excited: the frequency is an unknown.
        FrequencyKind::Autonomous,
    )
    // x(t + T/2) = -x(t): odd harmonics only; f is cubic in the states.
    .with_harmonics(vec![HarmonicSelection::Odd, HarmonicSelection::Odd])
    .with_polynomial_degree(Some(3))
});

impl Dynamics for Rayleigh {
    fn info(&self) -> &SystemInfo {
        &INFO
    }

    fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = p[0] * (x[1] - x[1].powi(3) / 3.0) - x[0];
    }

    fn jacobian_pattern(&self) -> Vec<JacobianEntry> {
        vec![
            JacobianEntry::constant(0, 1), // dx'/dv = 1
            JacobianEntry::constant(1, 0), // dv'/dx = -1
            JacobianEntry::varying(1, 1),  // dv'/dv = mu (1 - v^2)
        ]
    }

    fn jacobian(&self, _t: f64, x: &[f64], p: &[f64], values: &mut [f64]) {
        values[0] = 1.0;
        values[1] = -1.0;
        values[2] = p[0] * (1.0 - x[1] * x[1]);
    }
}

fn main() -> Result<(), HbError> {
    // Check the exact Jacobian and the odd selection against the equations first.
    hb::check::check_dynamics(&Rayleigh, &[1.0], 2.0, 20).map_err(HbError::InvalidInput)?;

    let problem = HbProblem::new(&Rayleigh, 25)?;
    let sol = problem.solve(None)?; // no guess: a short time integration starts it
    let (_, vmax) = sol.orbit.extremes(1);
    println!(
        "mu = 1: period {:.10} (Van der Pol 6.6632868593), max v {:.10} (2.0086198609), {} iterations",
        sol.orbit.period(),
        vmax,
        sol.report.iterations
    );

    let branch = continuation(
        &problem,
        &ContinuationOptions::new(problem.parameter_index("mu")?, 1.0, 4.0),
        None,
        &mut |_, _| true,
    )?;
    for p in branch.points.iter().step_by(4) {
        println!(
            "mu = {:.4}  period = {:.6}  stable = {}",
            p.parameter,
            p.orbit.period(),
            p.stability.as_ref().is_some_and(|s| s.stable)
        );
    }
    Ok(())
}
