//! # `outputs`: the cost of the output functionals a table or a goal reads
//!
//! `extremes`: one [`hb::Orbit::extremes`] (min and max of a state over a period) of the
//! converged Duffing orbit (defaults) at H = 7 and 15. The CLI calls it for every state of
//! every point it prints, so it is part of the `hb continue` process cost (issue 15: "no CLI
//! overhead").
//!
//! Run: `cargo bench --bench outputs`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hb::systems::Duffing;
use hb::HbProblem;

fn extremes(c: &mut Criterion) {
    let mut group = c.benchmark_group("outputs/extremes");
    for h in [7usize, 15] {
        let Ok(sol) = HbProblem::new(&Duffing, h).and_then(|p| p.solve(None)) else {
            eprintln!("the Duffing orbit at H = {h} did not converge; skipped");
            continue;
        };
        group.bench_with_input(BenchmarkId::from_parameter(h), &sol, |b, sol| {
            b.iter(|| black_box(sol.orbit.extremes(black_box(0))))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    targets = extremes
}
criterion_main!(benches);
