//! Solve the Chaplygin sleigh's limit cycle through the library API, at the paper's ansatz
//! (H = 2) and at a converged H, and print the coefficients and the net velocity.
//!
//! Run with `cargo run --release --example solve_sleigh`.

use hb::systems::Sleigh;
use hb::{HbError, HbProblem};

fn main() -> Result<(), HbError> {
    for h in [2, 10] {
        let sol = HbProblem::new(&Sleigh, h)?
            .with_parameter("A", 2.0)?
            .solve(None)?;
        let o = &sol.orbit;
        let (b_u, a_u) = o.harmonic(0, 2).unwrap_or_default();
        let (b_w, a_w) = o.harmonic(1, 1).unwrap_or_default();
        println!(
            "H = {h:2}: u_c = {:.6}, A_u = {a_u:.6}, B_u = {b_u:.6}, A_w = {a_w:.6}, B_w = {b_w:.6}, \
             v_net = {:.10} ({} Newton iterations)",
            o.mean(0),
            sol.output("v_net").unwrap_or(f64::NAN),
            sol.report.iterations
        );
    }
    Ok(())
}
