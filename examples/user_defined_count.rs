//! Repeats one piece of the `user_defined` bench a given number of times, for an instruction
//! count under callgrind (repeatable on a loaded machine, where wall times are not):
//!
//! ```text
//! cargo build --release --example user_defined_count
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/user_defined_count residual user 7 1000
//! ```
//!
//! Arguments: `residual`, `jacobian` or `solve`; `builtin` or `user` (the Duffing oscillator
//! written as equations, `benches/common/user_duffing.rs`); `H`; the repeat count. The cost of
//! one repetition is the difference of two runs with different counts divided by the
//! difference of the counts (the set-up cancels).

use std::hint::black_box;
use std::process::ExitCode;

use hb::systems::Duffing;
use hb::{Balance, Dynamics, HbProblem};

#[path = "../benches/common/user_duffing.rs"]
mod user_duffing;
use user_duffing::user_duffing;

fn run(args: &[String]) -> Result<f64, Box<dyn std::error::Error>> {
    let [what, which, h, count] = args else {
        return Err(
            "usage: user_defined_count residual|jacobian|solve builtin|user H COUNT".into(),
        );
    };
    let user = user_duffing()?;
    let system: &dyn Dynamics = match which.as_str() {
        "builtin" => &Duffing,
        "user" => &user,
        other => return Err(format!("expected `builtin` or `user`, got `{other}`").into()),
    };
    let h: usize = h.parse()?;
    let count: usize = count.parse()?;
    let problem = HbProblem::new(system, h)?;
    let sol = problem.solve(None)?;
    let x = sol.orbit.coefficients().to_vec();
    let omega = sol.orbit.omega();
    let p: Vec<f64> = system
        .info()
        .parameters()
        .iter()
        .map(|q| q.default)
        .collect();
    let mut bal = Balance::new(system, problem.basis().clone())?;
    let mut r = vec![0.0; bal.len()];
    let mut values = vec![0.0; bal.pattern().nnz()];
    let mut acc = 0.0;
    for _ in 0..count {
        match what.as_str() {
            "residual" => {
                bal.residual(black_box(&x), omega, &p, &mut r)?;
                acc += r[0];
            }
            "jacobian" => {
                bal.jacobian(black_box(&x), omega, &p, &mut values)?;
                acc += values[0];
            }
            "solve" => acc += problem.solve(None)?.orbit.coefficients()[0],
            other => {
                return Err(format!("expected residual, jacobian or solve, got `{other}`").into())
            }
        }
    }
    Ok(acc)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(acc) => {
            println!("{acc}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("user_defined_count: {e}");
            ExitCode::from(2)
        }
    }
}
