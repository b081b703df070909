//! # `versus_time`: the sleigh's `v_net` to `1e-8`, three ways
//!
//! The sleigh at its defaults (`A = 2`, `Omega = 1`, period `T = 2 pi`). The reference
//! `v_net` is HB at `H = 20`; at set-up (untimed) the bench prints how far each method's
//! answer is from it.
//!
//! - `hb_h10`: `HbProblem::solve(None)` at `H = 10` from zero, set-up and the `v_net` output
//!   (a spectral quadrature of the kinematics) included.
//! - `hb_to_1e-8`: the same at the least `H` whose `v_net` is within `1e-8` of the reference
//!   (found at set-up, as `integrate_to_1e-8` knows when to stop; `--harmonics auto` finds
//!   such an H from the spectral tail).
//! - `integrate_160_periods`: what the paper did: DOP853 from rest (`u = w = 0`, heading and
//!   position 0) over 160 periods at `rtol = atol = 1e-10`, `v_net` from the displacement of
//!   the centre over the last period.
//! - `integrate_to_1e-8`: the same integration stopped at the first period after which every
//!   period's `v_net` stays within `1e-8` of the reference (found at set-up), i.e. the least
//!   integration from rest that gets the answer, knowing when to stop.
//! - `shooting`: `hb_core::time::shooting::shoot_forced` from rest (Newton on the period map with
//!   the monodromy matrix, `rtol = atol = 1e-12`), then one period with the kinematics for
//!   `v_net`.
//!
//! Run: `cargo bench --bench versus_time`.

mod common;

use std::f64::consts::PI;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hb::systems::Sleigh;
use hb::time::shooting::{shoot_forced, ShootingOptions};
use hb::{simulate, HbProblem, SimulationOptions};

use common::defaults;

/// `v_net` of each period of an integration sampled once per period (states `u, w`, then
/// `theta, x, y`).
fn v_net_per_period(values: &[Vec<f64>], period: f64) -> Vec<f64> {
    values
        .windows(2)
        .map(|w| (w[1][3] - w[0][3]).hypot(w[1][4] - w[0][4]) / period)
        .collect()
}

fn integrate(p: &[f64], periods: usize, period: f64) -> f64 {
    let opts = SimulationOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..SimulationOptions::default()
    };
    let t_end = periods as f64 * period;
    let traj = simulate(
        &Sleigh,
        p,
        &[0.0, 0.0],
        &[0.0; 3],
        0.0,
        t_end,
        period,
        &opts,
    )
    .expect("integration");
    let n = traj.values.len();
    v_net_per_period(&traj.values[n - 2..], period)[0]
}

fn shoot(p: &[f64], period: f64) -> f64 {
    let res = shoot_forced(&Sleigh, p, &[0.0, 0.0], period, &ShootingOptions::default())
        .expect("shooting");
    let traj = simulate(
        &Sleigh,
        p,
        &res.x0,
        &[0.0; 3],
        0.0,
        period,
        period,
        &SimulationOptions::default(),
    )
    .expect("one period");
    v_net_per_period(&traj.values, period)[0]
}

fn versus_time(c: &mut Criterion) {
    let p = defaults(&Sleigh);
    let period = 2.0 * PI / p[hb::systems::sleigh::param::OMEGA];
    let reference = HbProblem::new(&Sleigh, 20)
        .expect("problem")
        .solve(None)
        .expect("solve")
        .output("v_net")
        .expect("v_net");
    let hb10 = HbProblem::new(&Sleigh, 10).expect("problem");
    // The least H that gets v_net to 1e-8.
    let least = (1..=20)
        .find(|&h| {
            let v = HbProblem::new(&Sleigh, h)
                .expect("problem")
                .solve(None)
                .expect("solve")
                .output("v_net")
                .expect("v_net");
            (v - reference).abs() <= 1e-8
        })
        .unwrap_or(20);
    let hb_least = HbProblem::new(&Sleigh, least).expect("problem");
    let v_least = hb_least
        .solve(None)
        .expect("solve")
        .output("v_net")
        .expect("v");
    eprintln!(
        "HB H = {least} (the least within 1e-8): v_net = {v_least:.15}, error {:.2e}",
        (v_least - reference).abs()
    );
    let v10 = hb10.solve(None).expect("solve").output("v_net").expect("v");
    eprintln!("v_net reference (HB, H = 20) = {reference:.15}");
    eprintln!(
        "HB H = 10: v_net = {v10:.15}, error {:.2e}",
        (v10 - reference).abs()
    );

    // Where the integration from rest settles to 1e-8.
    let opts = SimulationOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..SimulationOptions::default()
    };
    let traj = simulate(
        &Sleigh,
        &p,
        &[0.0, 0.0],
        &[0.0; 3],
        0.0,
        160.0 * period,
        period,
        &opts,
    )
    .expect("integration");
    let per = v_net_per_period(&traj.values, period);
    let settled = per
        .iter()
        .rposition(|v| (v - reference).abs() > 1e-8)
        .map_or(0, |k| k + 1);
    eprintln!(
        "integration from rest: v_net of period 160 = {:.15}, error {:.2e}; within 1e-8 from \
         period {} on (errors at periods 10, 20, 40, 80: {:.1e} {:.1e} {:.1e} {:.1e})",
        per[per.len() - 1],
        (per[per.len() - 1] - reference).abs(),
        settled + 1,
        (per[9] - reference).abs(),
        (per[19] - reference).abs(),
        (per[39] - reference).abs(),
        (per[79] - reference).abs(),
    );
    let periods_needed = (settled + 1).min(160);
    let vs = shoot(&p, period);
    eprintln!(
        "shooting from rest: v_net = {vs:.15}, error {:.2e}",
        (vs - reference).abs()
    );

    let mut group = c.benchmark_group("versus_time");
    group.bench_function("hb_h10", |b| {
        b.iter(|| hb10.solve(None).expect("solve").output("v_net"))
    });
    group.bench_function("hb_to_1e-8", |b| {
        b.iter(|| hb_least.solve(None).expect("solve").output("v_net"))
    });
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    group.bench_function("integrate_160_periods", |b| {
        b.iter(|| integrate(&p, 160, period))
    });
    group.bench_function("integrate_to_1e-8", |b| {
        b.iter(|| integrate(&p, periods_needed, period))
    });
    group.bench_function("shooting", |b| b.iter(|| shoot(&p, period)));
    group.finish();
}

criterion_group! {
    name = benches;
    config = common::quick();
    targets = versus_time
}
criterion_main!(benches);
