//! The largest Duffing chain: `N` masses (default 100 000, `2 N` states, `22 N` = 2.2 million
//! unknowns at `H = 5`), Newton from zero with the sparse LU, every iteration timed, hb's own
//! memory estimate printed first and the process's peak resident set (`VmHWM`) last.
//!
//! Arguments: `N` (default 100000) and the most Newton iterations (default 6; the chain
//! converges in 4 at every `N` measured, docs/performance.md "`scaling`").
//!
//! Run it bounded, so that a size beyond the machine fails with an allocation error instead
//! of taking the machine down (20 GB of address space here; the peak is printed by both the
//! program and `time`):
//!
//! ```text
//! cargo build --release --example chain_large
//! /usr/bin/time -v prlimit --as=20000000000 target/release/examples/chain_large 100000
//! ```

// The benches' shared pieces: the sparse problem and `/proc/self/status`.
#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;

use hb::resources::Workload;
use hb::solver::linear::symbolic_analyses;
use hb::systems::DuffingChain;
use hb::{ForcedBalance, Newton, NewtonSystem};

use common::{sparse_problem, status_kb};

/// A `/proc/self/status` field in GB (0 where there is none).
fn gb(field: &str) -> f64 {
    status_kb(field).unwrap_or(0) as f64 / 1e6
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .map(|a| a.parse())
        .transpose()?
        .unwrap_or(100_000);
    let max_iterations: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(6);
    if n == 0 {
        return Err("the chain needs at least one mass".into());
    }
    let h = 5;
    let chain = DuffingChain::new(n);
    let problem = sparse_problem(&chain, h);
    let workload = Workload {
        stability: false,
        ..Workload::solve()
    };
    let estimate = problem.memory_estimate(&workload)?;
    println!(
        "chain N = {n}, H = {h}: {} unknowns, Jacobian nnz {}, estimated {:.2} GB ({} factor entries)",
        estimate.unknowns,
        estimate.jacobian_nnz,
        estimate.total as f64 / 1e9,
        estimate.factor_entries
    );
    for c in &estimate.components {
        println!("   {}: {:.2} GB", c.what, c.bytes as f64 / 1e9);
    }

    let t = Instant::now();
    let mut sys = ForcedBalance::new(&problem)?;
    println!(
        "balance set-up (FFT plans, Jacobian layout, pattern): {:.2} s, VmRSS {:.2} GB",
        t.elapsed().as_secs_f64(),
        gb("VmRSS")
    );
    let t = Instant::now();
    let analyses = symbolic_analyses();
    let mut newton = Newton::for_system(&sys, problem.newton.clone())?;
    println!(
        "symbolic analysis: {:.2} s ({} run), VmRSS {:.2} GB",
        t.elapsed().as_secs_f64(),
        symbolic_analyses() - analyses,
        gb("VmRSS")
    );
    let mut x = vec![0.0; sys.len()];
    let mut r = vec![0.0; sys.len()];
    sys.residual(&x, &mut r)?;
    let tolerance = problem.newton.tolerance;
    let mut times = Vec::new();
    for k in 1..=max_iterations {
        let t = Instant::now();
        let step = newton.step(&mut sys, &mut x, &mut r)?;
        let dt = t.elapsed().as_secs_f64();
        times.push(dt);
        println!(
            "iteration {k}: {dt:.2} s, residual {:.3e} -> {:.3e}, damping {}, VmRSS {:.2} GB",
            step.residual_before,
            step.residual_after,
            step.damping,
            gb("VmRSS")
        );
        if step.residual_after <= tolerance {
            break;
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{} iterations, median {:.2} s per iteration; peak resident set (VmHWM) {:.2} GB",
        times.len(),
        times[times.len() / 2],
        gb("VmHWM")
    );
    Ok(())
}
