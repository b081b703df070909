//! End-to-end tests of `hb continue --switch K`: the doubled-period branch at the period
//! doubling of the two-well Duffing example, whose own period doubling (the next of the
//! cascade) is checked against shooting computed here: over two forcing periods, the
//! period-2 orbit's multiplier crosses -1 there. (tests/switch.rs checks the doubled
//! branch's orbits themselves against shooting.) The Rossler example's doubled-period limit
//! cycle (autonomous: omega halved, the phase condition on the doubled basis) is checked
//! against shooting over two old periods.

mod common;

use common::{assert_bad_input, example, f, hb, ok_json, tmp};
use hb_core::time::shooting::{shoot_autonomous, shoot_forced, ShootingOptions};
use hb_core::{simulate, SimulationOptions};
use hb_systems::equations::EquationSystem;
use hb_systems::Duffing;

/// The builtin Duffing's parameters (zeta, gamma, F, Omega, alpha) of the example at `f`.
fn params(f: f64) -> Vec<f64> {
    vec![0.15, 1.0, f, 1.2, -1.0]
}

/// The smallest real part among the multipliers over two forcing periods of the period-2
/// orbit at `f`: seeded by 400 forcing periods of integration from the right well, then
/// shooting over two periods.
fn period_two_multiplier(f: f64) -> f64 {
    let t = 2.0 * std::f64::consts::PI / 1.2;
    let p = params(f);
    let traj = simulate(
        &Duffing,
        &p,
        &[1.0, 0.0],
        &[],
        0.0,
        400.0 * t,
        t,
        &SimulationOptions::default(),
    )
    .unwrap();
    let seed = traj.values.last().unwrap()[..2].to_vec();
    let r = shoot_forced(&Duffing, &p, &seed, 2.0 * t, &ShootingOptions::default()).unwrap();
    r.monodromy
        .multipliers
        .iter()
        .map(|m| m.re)
        .fold(f64::INFINITY, f64::min)
}

/// The parameter of the first period doubling of the branch `j` (JSON), if any.
fn period_doubling(j: &serde_json::Value) -> Option<f64> {
    j["events"]
        .as_array()?
        .iter()
        .find(|e| e["kind"] == "period_doubling")
        .map(|e| f(&e["parameter"]))
}

#[test]
fn switch_follows_the_doubled_period_branch_to_its_own_period_doubling() {
    let spec = example("two-well-duffing.toml");
    let first = ok_json(&["continue", &spec, "--json"]);
    let pd1 = period_doubling(&first).expect("the spec's branch period-doubles");

    let j = ok_json(&["continue", &spec, "--switch", "1", "--json"]);
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 5);
    // Half the forcing frequency, twice the harmonics, starting next to the event and going
    // up in F (where the doubled branch exists).
    assert!(points
        .iter()
        .all(|p| (f(&p["frequency"]) - 0.6).abs() < 1e-12));
    assert_eq!(j["harmonics"], 30);
    let from = f(&points[0]["parameter"]);
    assert!(
        from > pd1 && from - pd1 < 0.05,
        "starts at {from}, event at {pd1}"
    );

    let pd2 = period_doubling(&j).expect("the doubled branch period-doubles again");
    let below = period_two_multiplier(pd2 - 2e-3);
    let above = period_two_multiplier(pd2 + 2e-3);
    assert!(
        below > -1.0 && above < -1.0,
        "at F = {pd2} -+ 2e-3 shooting's multipliers are {below} and {above}"
    );
}

#[test]
fn switch_refuses_a_missing_event_and_resume() {
    let spec = example("two-well-duffing.toml");
    let o = hb(&["continue", &spec, "--switch", "5"]);
    assert_bad_input(
        &o,
        "--switch 5: the branch has 1 event (1 period_doubling at",
    );
    let out = tmp("switch.csv").display().to_string();
    let o = hb(&[
        "continue", &spec, "--switch", "1", "--resume", "--out", &out,
    ]);
    assert_bad_input(&o, "--switch cannot be combined with --resume");
    // A fold cannot be switched at.
    let o = hb(&["continue", &example("duffing-frc.toml"), "--switch", "1"]);
    assert_bad_input(&o, "not at a fold");
}

#[test]
fn switch_at_a_branch_point_follows_the_asymmetric_branch() {
    // The two-mass example's branch points are symmetry-breaking pitchforks (shown by
    // shooting in tests/continuation.rs): its own branch is symmetric, x(t + T/2) = -x(t), so
    // min = -max for every dof; the branch switched to at the first one is not.
    let spec = example("two-dof-cubic.toml");
    let asymmetry = |p: &serde_json::Value| {
        let q = &p["states"]["q1"];
        (f(&q["max"]) + f(&q["min"])).abs()
    };
    let own = ok_json(&["continue", &spec, "--json"]);
    assert!(own["points"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| asymmetry(p) < 1e-9));
    let bp = own["events"]
        .as_array()
        .unwrap()
        .iter()
        .position(|e| e["kind"] == "branch_point")
        .expect("a branch point");
    let k = (bp + 1).to_string();
    let j = ok_json(&["continue", &spec, "--switch", &k, "--json"]);
    let points = j["points"].as_array().unwrap();
    let start = f(&points[0]["parameter"]);
    let at = f(&own["events"][bp]["parameter"]);
    assert!(
        (start - at).abs() < 0.01,
        "starts at {start}, event at {at}"
    );
    // Off the symmetric branch from its first points on.
    assert!(
        points.iter().take(5).all(|p| asymmetry(p) > 1e-3),
        "{:?}",
        points.iter().take(5).map(asymmetry).collect::<Vec<_>>()
    );
}

#[test]
fn switch_follows_the_rossler_doubled_cycle_as_shooting_finds_it() {
    let spec = example("rossler.toml");
    let first = ok_json(&["continue", &spec, "--json"]);
    let pd = period_doubling(&first).expect("the Rossler cycle period-doubles");

    let j = ok_json(&["continue", &spec, "--switch", "1", "--json"]);
    assert_eq!(j["autonomous"], true);
    assert_eq!(j["harmonics"], 80);
    let points = j["points"].as_array().unwrap();
    assert!(points.len() > 5);
    let from = f(&points[0]["parameter"]);
    assert!(
        from > pd && from - pd < 0.1,
        "starts at {from}, event at {pd}"
    );
    // The end, c = 3.2, where the doubled cycle attracts: a long integration lands on it;
    // shooting with phase state x from the state at the last maximum of x converges to the
    // cycle's global maximum of x, with the period HB found.
    let last = points.last().unwrap();
    let c = f(&last["parameter"]);
    assert!((c - 3.2).abs() < 1e-12, "ends at {c}");
    let rossler = EquationSystem::builder("rossler")
        .state("x", "-y - z")
        .state("y", "x + a*y")
        .state("z", "b + z*(x - c)")
        .parameter("a", 0.2)
        .parameter("b", 0.2)
        .parameter("c", c)
        .autonomous()
        .build()
        .unwrap();
    let p = [0.2, 0.2, c];
    let period = 2.0 * std::f64::consts::PI / f(&last["frequency"]);
    let traj = simulate(
        &rossler,
        &p,
        &[1.0, 1.0, 0.0],
        &[],
        0.0,
        600.0,
        1e-3,
        &SimulationOptions::default(),
    )
    .unwrap();
    let recent = traj.values.len() - (1.05 * period / 1e-3) as usize;
    let seed = traj.values[recent..]
        .iter()
        .max_by(|a, b| a[0].total_cmp(&b[0]))
        .unwrap()[..3]
        .to_vec();
    let shot =
        shoot_autonomous(&rossler, &p, &seed, period, 0, &ShootingOptions::default()).unwrap();
    assert!(
        (shot.period / period - 1.0).abs() < 1e-8,
        "shooting's period {}, HB's {period}",
        shot.period
    );
    let max_x = f(&last["states"]["x"]["max"]);
    assert!(
        (shot.x0[0] - max_x).abs() < 1e-7,
        "shooting's max x {}, HB's {max_x}",
        shot.x0[0]
    );
}
