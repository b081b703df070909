//! # `continuation`: a Duffing frequency-response curve
//!
//! The builtin Duffing (defaults: `zeta = 0.05`, `gamma = 0.1`, `F = 0.5`, `alpha = 1`) at
//! `H = 7`, continued in `Omega` from 0.5 to 2.5 with `ContinuationOptions::new("Omega", 0.5,
//! 2.5)` (initial step 0.02, adaptive), the starting solve at `Omega = 0.5` included:
//!
//! - `duffing_frc/stability`: with Hill stability and stability events at every point (the
//!   default).
//! - `duffing_frc/stability_unchecked`: Hill stability without the monodromy check of each
//!   verdict (`options.check_stability = Some(false)`), what the check costs.
//! - `duffing_frc/no_stability`: `options.stability = false`.
//!
//! - `duffing_frc_h15/stability`, `duffing_frc_h15/no_stability`: the same at `H = 15`, the
//!   library side of the `hb continue examples/duffing.toml --harmonics 15` process
//!   (docs/performance.md compares the two).
//!
//! The number of points (printed to stderr) over the time gives points per second.
//!
//! Run: `cargo bench --bench continuation`.

mod common;

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hb::systems::Duffing;
use hb::{continuation, ContinuationOptions, HbProblem};

fn frc(c: &mut Criterion) {
    let mut group = c.benchmark_group("continuation");
    for (harmonics, name, stability, check) in [
        (7, "duffing_frc/stability", true, None),
        (7, "duffing_frc/stability_unchecked", true, Some(false)),
        (7, "duffing_frc/no_stability", false, None),
        (15, "duffing_frc_h15/stability", true, None),
        (15, "duffing_frc_h15/no_stability", false, None),
    ] {
        let problem = HbProblem::new(&Duffing, harmonics).expect("problem");
        let mut options =
            ContinuationOptions::new(problem.parameter_index("Omega").expect("Omega"), 0.5, 2.5);
        options.stability = stability;
        options.check_stability = check;
        let branch = continuation(&problem, &options, None, &mut |_, _| true).expect("branch");
        eprintln!(
            "{name}: {} points, {} events, end {:?}",
            branch.points.len(),
            branch.events.len(),
            branch.end
        );
        group.bench_function(name, |b| {
            b.iter(|| continuation(&problem, &options, None, &mut |_, _| true).expect("branch"))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick().measurement_time(Duration::from_secs(2)).sample_size(10);
    targets = frc
}
criterion_main!(benches);
