//! # `continuation`: a Duffing frequency-response curve
//!
//! The builtin Duffing (defaults: `zeta = 0.05`, `gamma = 0.1`, `F = 0.5`, `alpha = 1`) at
//! `H = 7`, continued in `Omega` from 0.5 to 2.5 with `ContinuationOptions::new("Omega", 0.5,
//! 2.5)` (initial step 0.02, adaptive), the starting solve at `Omega = 0.5` included:
//!
//! - `duffing_frc/stability`: with stability and stability events at every point (the
//!   default: the monodromy of each orbit's linearisation, `StabilityMethod::Auto`).
//! - `duffing_frc/stability_hill`: Hill's method with the monodromy check of each verdict
//!   (`StabilityMethod::Hill`, the default before issue 15).
//! - `duffing_frc/stability_hill_unchecked`: Hill's method without the check
//!   (`options.check_stability = Some(false)`).
//! - `duffing_frc/no_stability`: `options.stability = false`.
//!
//! Each at `H = 7` and, as `duffing_frc_h15/...`, at `H = 15`: the library side of the
//! `hb continue examples/duffing.toml --harmonics 15` process (docs/performance.md compares
//! the two).
//!
//! The number of points (printed to stderr) over the time gives points per second.
//!
//! Run: `cargo bench --bench continuation`.

mod common;

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hb::systems::Duffing;
use hb::{continuation, ContinuationOptions, HbProblem, StabilityMethod};

fn frc(c: &mut Criterion) {
    let mut group = c.benchmark_group("continuation");
    for h in [7, 15] {
        let problem = HbProblem::new(&Duffing, h).expect("problem");
        for (name, stability, method, check) in [
            ("duffing_frc/stability", true, StabilityMethod::Auto, None),
            (
                "duffing_frc/stability_hill",
                true,
                StabilityMethod::Hill,
                None,
            ),
            (
                "duffing_frc/stability_hill_unchecked",
                true,
                StabilityMethod::Hill,
                Some(false),
            ),
            (
                "duffing_frc/no_stability",
                false,
                StabilityMethod::Auto,
                None,
            ),
        ] {
            let mut options = ContinuationOptions::new(
                problem.parameter_index("Omega").expect("Omega"),
                0.5,
                2.5,
            );
            options.stability = stability;
            options.stability_method = method;
            options.check_stability = check;
            let name = if h == 7 {
                name.to_string()
            } else {
                name.replace("duffing_frc/", &format!("duffing_frc_h{h}/"))
            };
            let branch = continuation(&problem, &options, None, &mut |_, _| true).expect("branch");
            eprintln!(
                "{name}: {} points, {} events, end {:?}",
                branch.points.len(),
                branch.events.len(),
                branch.end
            );
            group.bench_function(&name, |b| {
                b.iter(|| continuation(&problem, &options, None, &mut |_, _| true).expect("branch"))
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick().measurement_time(Duration::from_secs(2)).sample_size(10);
    targets = frc
}
criterion_main!(benches);
